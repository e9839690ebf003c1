#pragma once
// The robot's RS-232 line: a termios serial port in raw mode, 8 data bits, no parity, 1 stop bit, no
// flow control, 9600 baud by default (the Pioneer 1's rate). Works on USB adapters (/dev/ttyUSB0),
// on-board ports (/dev/ttyS0) and the slave side of a pseudo-terminal (the emulator's --pty link).

#include <memory>
#include <string>

#include "speedy/hw/fd_stream.hpp"

namespace speedy::hw {

class SerialStream : public FdStream {
 public:
  // Opens `device_path` at `baud` (one of 1200..230400, the termios standard rates) and discards
  // whatever was waiting in its buffers. Throws std::runtime_error naming the device on failure
  // (missing device, no permission: see the "dialout" group, unsupported baud).
  static std::unique_ptr<SerialStream> open(const std::string& device_path, int baud = 9600);

 private:
  SerialStream(int fd, std::string description) : FdStream(fd, std::move(description), false) {}
};

// True when `baud` is a rate SerialStream::open accepts.
bool isSupportedBaud(int baud);

}  // namespace speedy::hw
