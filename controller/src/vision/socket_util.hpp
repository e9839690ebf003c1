#pragma once
// Small POSIX socket helpers shared by the vision server and client (private to controller/).

#include <string>

namespace speedy::controller::vision::detail {

// An owned file descriptor, closed on destruction.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  ~UniqueFd() { reset(); }
  UniqueFd(UniqueFd&& other) noexcept : fd_(other.release()) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept {
    if (this != &other) reset(other.release());
    return *this;
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }
  void reset(int fd = -1);

 private:
  int fd_ = -1;
};

// Seconds on the monotonic clock.
double monotonicSeconds();

// "<what>: <strerror(errno_value)>".
std::string errnoMessage(const std::string& what, int errno_value);

void setNonBlocking(int fd);
void setNoDelay(int fd);

// "a.b.c.d:port" of a connected socket's peer, or "?" when unknown.
std::string peerName(int fd);

}  // namespace speedy::controller::vision::detail
