#pragma once
// A ByteStream over a non-blocking POSIX file descriptor, waiting with poll(). The serial port, the TCP
// socket and the pseudo-terminal master are all this with a different way of opening the descriptor.

#include <sys/types.h>

#include <optional>
#include <string>

#include "speedy/hw/byte_stream.hpp"

namespace speedy::hw {

class FdStream : public ByteStream {
 public:
  // Takes ownership of `fd` (made non-blocking here). `is_socket` selects send(MSG_NOSIGNAL) so a
  // vanished peer gives kClosed instead of SIGPIPE.
  FdStream(int fd, std::string description, bool is_socket);
  ~FdStream() override;
  FdStream(const FdStream&) = delete;
  FdStream& operator=(const FdStream&) = delete;

  IoResult read(std::span<std::uint8_t> buffer, Deadline deadline) override;
  IoResult write(std::span<const std::uint8_t> bytes, Deadline deadline) override;
  void close() override;
  bool isOpen() const override { return fd_ >= 0; }
  std::string describe() const override { return description_; }

  // The descriptor, for poll()-based multiplexing; -1 once closed.
  int fd() const { return fd_; }

 private:
  // One read(), or on a socket one recvmsg() that also takes the kernel's receive stamp when the
  // socket gives one (SO_TIMESTAMPNS, see TcpStream) and it is believable.
  ssize_t receive(std::span<std::uint8_t> buffer, std::optional<Clock::time_point>& stamped);

  int fd_;
  std::string description_;
  bool is_socket_;
  // When the last recvmsg() returned: bytes stamped before it would have been read by it.
  std::optional<Clock::time_point> last_receive_;
};

// "what: strerror(errno)" for error messages.
std::string systemError(const std::string& what, int error_number);

}  // namespace speedy::hw
