#pragma once
// A pseudo-terminal that stands in for the robot's serial port: the emulator reads and writes the
// master side (this stream), a client opens the slave path (or the symlink) exactly as it would open
// /dev/ttyUSB0.
//
// The slave is kept open here and set to raw mode, so the line keeps its settings and never echoes
// while no client is attached, and the master never sees a hang-up when a client closes and reopens,
// just as a robot's serial port does not notice a cable being unplugged.

#include <memory>
#include <string>

#include "speedy/hw/fd_stream.hpp"

namespace speedy::hw {

class PseudoTerminal : public FdStream {
 public:
  // Opens a new pty pair. With a non-empty `link_path`, also creates a symlink there pointing at the
  // slave (replacing an existing symlink; refusing to replace anything else), removed on destruction.
  // Throws std::runtime_error saying what failed.
  static std::unique_ptr<PseudoTerminal> open(const std::string& link_path = "");
  ~PseudoTerminal() override;

  // The slave device, e.g. "/dev/pts/3".
  const std::string& slavePath() const { return slave_path_; }
  // The symlink, or "" when none was asked for.
  const std::string& linkPath() const { return link_path_; }

 private:
  PseudoTerminal(int master_fd, int slave_fd, std::string slave_path, std::string link_path);
  int slave_fd_;
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace speedy::hw
