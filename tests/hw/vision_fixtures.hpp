#pragma once
// Shared helpers of the vision socket tests: a scripted robot::VisionSource, raw loopback TCP
// sockets (the tests speak the protocol byte for byte, as the original client did) and a scripted
// stand-in server for the client tests.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "speedy/robot/vision_source.hpp"
#include "support/loopback.hpp"

namespace speedy::hw::testing {

// A vision source that sees fixed landmarks, or fails, or throws, or sleeps, as the test sets it.
class ScriptedSource : public robot::VisionSource {
 public:
  ScriptedSource() {
    green_.x = 120;
    green_.y = 150;
    yellow_.x = -7;
    yellow_.y = robot::kYellowReportedY;
  }

  robot::Observation latest(robot::Landmark landmark) override {
    return landmark == robot::Landmark::kGreen ? latestBoth().green : latestBoth().yellow;
  }
  robot::ObservationPair latestBoth() override {
    double delay_s = 0.0;
    {
      std::lock_guard lock(mutex_);
      ++samples_;
      delay_s = delay_s_;
    }
    if (delay_s > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
    std::lock_guard lock(mutex_);
    if (throw_message_) throw std::runtime_error(*throw_message_);
    if (failure_) return {robot::Observation::notSeen(0.0), robot::Observation::notSeen(0.0)};
    return {green_, yellow_};
  }
  std::string lastError() const override {
    std::lock_guard lock(mutex_);
    return failure_.value_or("");
  }
  std::string name() const override { return "scripted"; }

  void fail(std::optional<std::string> why) {
    std::lock_guard lock(mutex_);
    failure_ = std::move(why);
  }
  void throwOnSample(std::optional<std::string> message) {
    std::lock_guard lock(mutex_);
    throw_message_ = std::move(message);
  }
  void setDelay(double seconds) {
    std::lock_guard lock(mutex_);
    delay_s_ = seconds;
  }
  int samples() const {
    std::lock_guard lock(mutex_);
    return samples_;
  }

 private:
  mutable std::mutex mutex_;
  robot::Observation green_, yellow_;
  std::optional<std::string> failure_;
  std::optional<std::string> throw_message_;
  double delay_s_ = 0.0;
  int samples_ = 0;
};

// ---- raw sockets ----

inline void writeBytes(int fd, const std::string& bytes) {
  std::size_t offset = 0;
  while (offset < bytes.size()) {
    const ssize_t sent = ::send(fd, bytes.data() + offset, bytes.size() - offset, MSG_NOSIGNAL);
    if (sent <= 0) throw std::runtime_error("test socket: send failed");
    offset += static_cast<std::size_t>(sent);
  }
}

// Reads until `lines` complete "\n"-terminated lines arrived, the peer closed, or the timeout.
inline std::string readLines(int fd, int lines, double timeout_s = 2.0) {
  std::string text;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  auto count = [&text] { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); };
  while (count() < lines) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd polled{fd, POLLIN, 0};
    if (::poll(&polled, 1, static_cast<int>(left.count())) <= 0) break;
    char buffer[4096];
    const ssize_t received = ::recv(fd, buffer, sizeof buffer, 0);
    if (received <= 0) break;
    text.append(buffer, static_cast<std::size_t>(received));
  }
  return text;
}

// True when the peer has closed the connection within the timeout (reads give 0 / reset).
inline bool closedByPeer(int fd, double timeout_s = 2.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd polled{fd, POLLIN, 0};
    if (::poll(&polled, 1, 50) <= 0) continue;
    char buffer[256];
    const ssize_t received = ::recv(fd, buffer, sizeof buffer, 0);
    if (received <= 0) return true;
  }
  return false;
}

// A stand-in server for client tests: accepts connections on 127.0.0.1 and answers each request
// byte it receives with whatever `reply` returns, after `delay_s`.
class ScriptedServer {
 public:
  using ReplyFn = std::function<std::string(char request)>;
  explicit ScriptedServer(ReplyFn reply, double delay_s = 0.0, int backlog = 8)
      : reply_(std::move(reply)), delay_s_(delay_s) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    const int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
        ::listen(listen_fd_, backlog) != 0) {
      throw std::runtime_error("ScriptedServer: bind/listen failed");
    }
    socklen_t length = sizeof address;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length);
    port_ = ntohs(address.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~ScriptedServer() {
    stopping_ = true;
    thread_.join();
    ::close(listen_fd_);
  }
  int port() const { return port_; }
  int accepted() const { return accepted_.load(); }
  std::string received() const {
    std::lock_guard lock(mutex_);
    return received_;
  }

 private:
  void serve() {
    int client = -1;
    while (!stopping_.load()) {
      pollfd polled[2] = {{listen_fd_, POLLIN, 0}, {client, POLLIN, 0}};
      if (::poll(polled, client >= 0 ? 2 : 1, 20) <= 0) continue;
      if (polled[0].revents & POLLIN) {
        if (client >= 0) ::close(client);
        client = ::accept(listen_fd_, nullptr, nullptr);
        ++accepted_;
        continue;
      }
      if (client >= 0 && (polled[1].revents & (POLLIN | POLLHUP))) {
        char buffer[256];
        const ssize_t received = ::recv(client, buffer, sizeof buffer, 0);
        if (received <= 0) {
          ::close(client);
          client = -1;
          continue;
        }
        for (ssize_t k = 0; k < received; ++k) {
          {
            std::lock_guard lock(mutex_);
            received_ += buffer[k];
          }
          const std::string answer = reply_(buffer[k]);
          if (answer.empty()) continue;
          if (delay_s_ > 0.0) {
            std::this_thread::sleep_for(std::chrono::duration<double>(delay_s_));
          }
          ::send(client, answer.data(), answer.size(), MSG_NOSIGNAL);
        }
      }
    }
    if (client >= 0) ::close(client);
  }

  ReplyFn reply_;
  double delay_s_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stopping_{false};
  std::atomic<int> accepted_{0};
  mutable std::mutex mutex_;
  std::string received_;
  std::thread thread_;
};

}  // namespace speedy::hw::testing
