// A `speedy` child process for the CLI tests that talk to it while it runs (a server, a dock with
// its viewer): started with posix_spawn, since the test may have threads and nothing may run
// between a fork and the exec; its output in a log file; killed and reaped if the test leaves early.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "support/test_files.hpp"

namespace speedy::test {

inline const std::string kSpeedyBinary = std::string(SPEEDY_BINARY_DIR) + "/speedy";

class ChildProcess {
 public:
  // `speedy ARGS...`, its stdout and stderr in `log` (truncated first).
  ChildProcess(std::vector<std::string> args, const std::filesystem::path& log) : log_(log) {
    args.insert(args.begin(), kSpeedyBinary);
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    ::posix_spawn_file_actions_init(&actions);
    ::posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    if (::posix_spawn(&pid_, kSpeedyBinary.c_str(), &actions, nullptr, argv.data(), environ) != 0)
      pid_ = -1;
    ::posix_spawn_file_actions_destroy(&actions);
  }
  ~ChildProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  // What it has said so far.
  std::string output() const { return readFile(log_); }

  // Waits up to `timeout` for the child to exit; its wait status, or nothing if it still runs.
  std::optional<int> waitFor(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() >= until) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    pid_ = -1;
    return status;
  }

  // Waits up to `timeout` for its output to match `pattern`; the first group, or "" when it never
  // did.
  std::string waitForOutput(const std::regex& pattern, std::chrono::milliseconds timeout) const {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (true) {
      std::smatch match;
      const std::string said = output();
      if (std::regex_search(said, match, pattern)) return match.size() > 1 ? match[1].str() : "";
      if (std::chrono::steady_clock::now() >= until) return "";
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

 private:
  pid_t pid_ = -1;
  std::filesystem::path log_;
};

}  // namespace speedy::test
