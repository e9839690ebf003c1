// Scratch folders, whole files and shell commands for the tests that run the real binary or write
// what a batch writes.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace speedy::test {

// A path in the temporary folder that nothing is at: "speedy_test_<pid>_<name>", whatever an
// earlier run left there removed. The pid keeps concurrent test processes apart.
inline std::filesystem::path freshPath(const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("speedy_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(path);
  return path;
}

// freshPath(name), created as an empty folder.
inline std::filesystem::path freshDir(const std::string& name) {
  const auto dir = freshPath(name);
  std::filesystem::create_directories(dir);
  return dir;
}

// The file's bytes; empty when it cannot be read (the caller's expectation then fails on them).
inline std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Writes `text` to `path`, creating its folder.
inline void writeFile(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

struct CommandRun {
  int status = -1;     // the exit status; -1 when it did not exit normally or did not start
  std::string output;  // its standard output (add "2>&1" to the command for stderr too)
};

// Runs `command` through /bin/sh and collects its standard output.
inline CommandRun shell(const std::string& command) {
  CommandRun run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  std::size_t got = 0;
  while ((got = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    run.output.append(buffer.data(), got);
  }
  const int status = ::pclose(pipe);
  run.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

}  // namespace speedy::test
