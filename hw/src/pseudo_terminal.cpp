#include "speedy/hw/pseudo_terminal.hpp"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <stdexcept>

namespace speedy::hw {

std::unique_ptr<PseudoTerminal> PseudoTerminal::open(const std::string& link_path) {
  const int master_fd = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master_fd < 0) throw std::runtime_error(systemError("posix_openpt", errno));
  char name[128];
  if (::grantpt(master_fd) != 0 || ::unlockpt(master_fd) != 0 ||
      ::ptsname_r(master_fd, name, sizeof name) != 0) {
    const int error_number = errno;
    ::close(master_fd);
    throw std::runtime_error(systemError("cannot set up pseudo-terminal", error_number));
  }
  const std::string slave_path = name;
  const int slave_fd = ::open(slave_path.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave_fd < 0) {
    const int error_number = errno;
    ::close(master_fd);
    throw std::runtime_error(systemError("cannot open " + slave_path, error_number));
  }
  termios settings{};
  ::tcgetattr(slave_fd, &settings);
  ::cfmakeraw(&settings);
  ::cfsetispeed(&settings, B9600);
  ::cfsetospeed(&settings, B9600);
  ::tcsetattr(slave_fd, TCSANOW, &settings);

  if (!link_path.empty()) {
    struct stat existing {};
    if (::lstat(link_path.c_str(), &existing) == 0) {
      if (!S_ISLNK(existing.st_mode)) {
        ::close(slave_fd);
        ::close(master_fd);
        throw std::runtime_error("--pty " + link_path +
                                 ": exists and is not a symlink; refusing to replace it");
      }
      ::unlink(link_path.c_str());
    }
    if (::symlink(slave_path.c_str(), link_path.c_str()) != 0) {
      const int error_number = errno;
      ::close(slave_fd);
      ::close(master_fd);
      throw std::runtime_error(
          systemError("cannot create symlink " + link_path + " -> " + slave_path, error_number));
    }
  }
  return std::unique_ptr<PseudoTerminal>(
      new PseudoTerminal(master_fd, slave_fd, slave_path, link_path));
}

PseudoTerminal::PseudoTerminal(int master_fd, int slave_fd, std::string slave_path,
                               std::string link_path)
    : FdStream(master_fd, "pty:" + slave_path, false),
      slave_fd_(slave_fd),
      slave_path_(std::move(slave_path)),
      link_path_(std::move(link_path)) {}

PseudoTerminal::~PseudoTerminal() {
  if (!link_path_.empty()) {
    // Only remove the link if it still points at our slave (another emulator may have replaced it).
    char target[256];
    const ssize_t length = ::readlink(link_path_.c_str(), target, sizeof target - 1);
    if (length > 0 && std::string(target, static_cast<std::size_t>(length)) == slave_path_) {
      ::unlink(link_path_.c_str());
    }
  }
  close();
  ::close(slave_fd_);
}

}  // namespace speedy::hw
