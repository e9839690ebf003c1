// A plain HTTP/1.1 client on a loopback socket, for the tests of the live viewer's server: the
// exact bytes sent (malformed requests too) and the reply up to the server's close.
#pragma once

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <regex>
#include <string>

#include "support/loopback.hpp"

namespace speedy::test {

// What `fd` receives until the peer closes, `limit` bytes came or `timeout_s` passed.
inline std::string receiveFrom(int fd, double timeout_s, std::size_t limit = 1 << 24) {
  std::string text;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (text.size() < limit && std::chrono::steady_clock::now() < deadline) {
    pollfd ready{fd, POLLIN, 0};
    if (::poll(&ready, 1, 50) <= 0) continue;
    char buffer[65536];
    const ssize_t got = ::recv(fd, buffer, sizeof buffer, 0);
    if (got <= 0) break;
    text.append(buffer, got);
  }
  return text;
}

// Sends `raw` (a whole request, or anything at all) and returns the whole reply.
inline std::string sendRaw(int port, const std::string& raw, double timeout_s = 5.0) {
  const int fd = connectLoopback(port);
  if (fd < 0) return "";
  ::send(fd, raw.data(), raw.size(), MSG_NOSIGNAL);
  std::string reply = receiveFrom(fd, timeout_s);
  ::close(fd);
  return reply;
}

struct HttpReply {
  int status = 0;  // 0: no HTTP answer
  std::string head;
  std::string body;
};

inline HttpReply parseReply(const std::string& reply) {
  HttpReply parsed;
  std::smatch match;
  if (!std::regex_search(reply, match, std::regex(R"(^HTTP/1\.1 (\d{3}))"))) return parsed;
  parsed.status = std::stoi(match[1]);
  const std::size_t at = reply.find("\r\n\r\n");
  parsed.head = reply.substr(0, at);
  if (at != std::string::npos) parsed.body = reply.substr(at + 4);
  return parsed;
}

inline HttpReply httpGet(int port, const std::string& path) {
  return parseReply(
      sendRaw(port, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n"));
}

// A POST with an empty body (as the page's controls send them).
inline HttpReply httpPost(int port, const std::string& path) {
  return parseReply(sendRaw(port, "POST " + path +
                                      " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\n"
                                      "Connection: close\r\n\r\n"));
}

}  // namespace speedy::test
