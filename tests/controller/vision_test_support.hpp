#pragma once
// Shared helpers of the vision tests: a camera test double, synthetic scenes, and raw loopback TCP
// sockets (the tests speak the protocol byte for byte, as the original client did).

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

#include "speedy/controller/vision/synthetic_scene.hpp"
#include "speedy/robot/camera.hpp"

namespace speedy::controller::vision::testing {

// A camera that serves one image, or fails, or sleeps in grab(), as the test sets it.
class ScriptedCamera : public robot::Camera {
 public:
  explicit ScriptedCamera(cv::Mat image_bgr = {}) : image_(std::move(image_bgr)) {}

  robot::CameraFrame grab() override {
    std::lock_guard lock(mutex_);
    ++grabs_;
    if (grab_delay_s_ > 0.0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(grab_delay_s_));
    }
    if (throw_message_) throw std::runtime_error(*throw_message_);
    robot::CameraFrame frame;
    frame.captured_at_s = time_s_;
    time_s_ += 0.1;
    if (failure_) {
      frame.ok = false;
      frame.error = *failure_;
      return frame;
    }
    frame.ok = true;
    frame.image_bgr = image_.clone();
    return frame;
  }
  std::string name() const override { return "scripted"; }

  void setImage(cv::Mat image_bgr) {
    std::lock_guard lock(mutex_);
    image_ = std::move(image_bgr);
  }
  void fail(std::optional<std::string> why) {
    std::lock_guard lock(mutex_);
    failure_ = std::move(why);
  }
  void throwOnGrab(std::optional<std::string> message) {
    std::lock_guard lock(mutex_);
    throw_message_ = std::move(message);
  }
  void setGrabDelay(double seconds) {
    std::lock_guard lock(mutex_);
    grab_delay_s_ = seconds;
  }
  int grabs() const {
    std::lock_guard lock(mutex_);
    return grabs_;
  }

 private:
  mutable std::mutex mutex_;
  cv::Mat image_;
  std::optional<std::string> failure_;
  std::optional<std::string> throw_message_;
  double grab_delay_s_ = 0.0;
  double time_s_ = 10.0;
  int grabs_ = 0;
};

// The lab's landmarks seen from about 1 m: green rectangle ahead, strip leading to the robot.
inline SyntheticScene landmarksAhead(double forward_cm = 90.0, double left_cm = 0.0,
                                     double yaw_deg = 0.0) {
  SyntheticScene scene;
  FloorRect green;
  green.centre_forward_cm = forward_cm;
  green.centre_left_cm = left_cm;
  green.yaw_deg = yaw_deg;
  scene.green = green;
  scene.yellow = yellowStripTowardsRobot(green);
  return scene;
}

// ---- raw sockets ----

inline int connectTo(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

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

}  // namespace speedy::controller::vision::testing
