#include "speedy/hw/fd_stream.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <utility>

namespace speedy::hw {

namespace {

// Milliseconds left until `deadline`, rounded up so poll() never wakes before it; 0 if passed.
int millisecondsUntil(Deadline deadline) {
  const auto left = deadline - Clock::now();
  if (left <= Clock::duration::zero()) return 0;
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(left).count();
  return static_cast<int>(std::min<long long>(ms, 1'000'000));
}

}  // namespace

std::string systemError(const std::string& what, int error_number) {
  return what + ": " + std::strerror(error_number);
}

FdStream::FdStream(int fd, std::string description, bool is_socket)
    : fd_(fd), description_(std::move(description)), is_socket_(is_socket) {
  if (fd_ >= 0) {
    const int flags = ::fcntl(fd_, F_GETFL);
    if (flags >= 0) ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK);
  }
}

FdStream::~FdStream() { FdStream::close(); }

void FdStream::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

IoResult FdStream::read(std::span<std::uint8_t> buffer, Deadline deadline) {
  if (fd_ < 0) return {IoStatus::kClosed, 0, description_ + " is closed"};
  if (buffer.empty()) return {IoStatus::kOk, 0, {}};
  while (true) {
    std::optional<Clock::time_point> stamped;
    const ssize_t got = receive(buffer, stamped);
    if (got > 0) {
      return {IoStatus::kOk, static_cast<std::size_t>(got), {}, stamped.value_or(Clock::now())};
    }
    if (got == 0) return {IoStatus::kClosed, 0, description_ + ": end of stream (peer gone)"};
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      return {IoStatus::kError, 0, systemError("reading " + description_, errno)};
    }
    pollfd waiter{fd_, POLLIN, 0};
    const int ready = ::poll(&waiter, 1, millisecondsUntil(deadline));
    if (ready < 0) {
      if (errno == EINTR) return {IoStatus::kTimeout, 0, {}};
      return {IoStatus::kError, 0, systemError("waiting on " + description_, errno)};
    }
    if (ready == 0) return {IoStatus::kTimeout, 0, {}};
    // POLLIN or POLLHUP/POLLERR: the next read() tells which.
    if ((waiter.revents & POLLNVAL) != 0) {
      return {IoStatus::kError, 0, description_ + ": descriptor no longer valid"};
    }
  }
}

ssize_t FdStream::receive(std::span<std::uint8_t> buffer,
                          std::optional<Clock::time_point>& stamped) {
  if (!is_socket_) return ::read(fd_, buffer.data(), buffer.size());
  iovec data{buffer.data(), buffer.size()};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr message{};
  message.msg_iov = &data;
  message.msg_iovlen = 1;
  message.msg_control = control;
  message.msg_controllen = sizeof control;
  const ssize_t got = ::recvmsg(fd_, &message, 0);
  const auto now = Clock::now();
  const std::optional<Clock::time_point> previous_receive = std::exchange(last_receive_, now);
  if (got <= 0) return got;
  for (cmsghdr* header = CMSG_FIRSTHDR(&message); header != nullptr;
       header = CMSG_NXTHDR(&message, header)) {
    if (header->cmsg_level != SOL_SOCKET || header->cmsg_type != SCM_TIMESTAMPNS) continue;
    timespec at{};
    std::memcpy(&at, CMSG_DATA(header), sizeof at);
    // The kernel stamps on the wall clock; carry its age over to the steady clock.
    const auto at_wall = std::chrono::system_clock::time_point(
        std::chrono::duration_cast<std::chrono::system_clock::duration>(
            std::chrono::seconds(at.tv_sec) + std::chrono::nanoseconds(at.tv_nsec)));
    const auto age = std::chrono::duration_cast<Clock::duration>(std::max(
        std::chrono::system_clock::now() - at_wall, std::chrono::system_clock::duration::zero()));
    // Older than the previous receive, the stamp and this process's wall clock disagree (a clock
    // step, or a clock this process is given, as under libfaketime): not believed.
    if (previous_receive && age > now - *previous_receive) continue;
    stamped = now - age;
  }
  return got;
}

IoResult FdStream::write(std::span<const std::uint8_t> bytes, Deadline deadline) {
  if (fd_ < 0) return {IoStatus::kClosed, 0, description_ + " is closed"};
  std::size_t written = 0;
  while (written < bytes.size()) {
    const std::uint8_t* data = bytes.data() + written;
    const std::size_t left = bytes.size() - written;
    const ssize_t put =
        is_socket_ ? ::send(fd_, data, left, MSG_NOSIGNAL) : ::write(fd_, data, left);
    if (put > 0) {
      written += static_cast<std::size_t>(put);
      continue;
    }
    if (put < 0 && errno == EINTR) continue;
    if (put < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      const int error_number = errno;
      const IoStatus status =
          (error_number == EPIPE || error_number == ECONNRESET || error_number == EIO)
              ? IoStatus::kClosed
              : IoStatus::kError;
      return {status, written, systemError("writing " + description_, error_number)};
    }
    pollfd waiter{fd_, POLLOUT, 0};
    const int ready = ::poll(&waiter, 1, millisecondsUntil(deadline));
    // A signal is no reason to stop halfway: the receiver would see a cut packet.
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) {
      return {IoStatus::kError, written, systemError("waiting on " + description_, errno)};
    }
    if (ready == 0) return {IoStatus::kTimeout, written, {}};
    if ((waiter.revents & (POLLHUP | POLLERR)) != 0 && (waiter.revents & POLLOUT) == 0) {
      return {IoStatus::kClosed, written, description_ + ": hang-up while writing"};
    }
  }
  return {IoStatus::kOk, written, {}};
}

}  // namespace speedy::hw
