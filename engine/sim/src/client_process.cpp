#include "speedy/engine/client_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <wordexp.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

extern char** environ;

namespace speedy::engine {

namespace {

constexpr auto kReapPoll = std::chrono::milliseconds(10);

// The program's path as execvp would find it; empty when there is none that can be run.
std::string findProgram(const std::string& name) {
  if (name.find('/') != std::string::npos) {
    return ::access(name.c_str(), X_OK) == 0 ? name : "";
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t from = 0;
  while (from <= dirs.size()) {
    const std::size_t to = std::min(dirs.find(':', from), dirs.size());
    const std::string dir = to > from ? dirs.substr(from, to - from) : ".";
    const std::string candidate = dir + "/" + name;
    struct stat info {};
    if (::stat(candidate.c_str(), &info) == 0 && S_ISREG(info.st_mode) &&
        ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
    from = to + 1;
  }
  return "";
}

std::string missingProgram(const std::string& name) {
  const char* path = std::getenv("PATH");
  return "the client program '" + name +
         "' was not found or cannot be run (PATH: " + (path != nullptr ? path : "unset") + ")";
}

ClientExit exitOf(int status) {
  ClientExit exit;
  if (WIFSIGNALED(status)) {
    exit.signaled = true;
    exit.code = WTERMSIG(status);
  } else {
    exit.code = WEXITSTATUS(status);
  }
  return exit;
}

// The environment of the parent with `name` set to `value` (replacing an inherited one).
void setVariable(std::vector<std::string>& environment, const std::string& name,
                 const std::string& value) {
  const std::string prefix = name + "=";
  std::erase_if(environment, [&](const std::string& entry) { return entry.starts_with(prefix); });
  environment.push_back(prefix + value);
}

}  // namespace

std::string toString(ClientClock clock) {
  return clock == ClientClock::kFaketime ? "faketime" : "host";
}

ClientClock parseClientClock(const std::string& text) {
  if (text == "host") return ClientClock::kHost;
  if (text == "faketime") return ClientClock::kFaketime;
  throw std::invalid_argument("unknown client clock '" + text + "' (host or faketime)");
}

std::vector<std::string> clientArguments(const std::string& command, int robot_port,
                                         int vision_port) {
  std::string substituted = command;
  for (const auto& [placeholder, port] :
       {std::pair<std::string, int>{"{robot_port}", robot_port}, {"{vision_port}", vision_port}}) {
    for (std::size_t at = substituted.find(placeholder); at != std::string::npos;
         at = substituted.find(placeholder, at)) {
      substituted.replace(at, placeholder.size(), std::to_string(port));
    }
  }
  std::smatch unknown;
  if (std::regex_search(substituted, unknown, std::regex(R"(\{[A-Za-z_]*\})"))) {
    throw std::invalid_argument("the client command has an unknown placeholder " + unknown.str() +
                                " (there are {robot_port} and {vision_port})");
  }
  wordexp_t words{};
  const int status = ::wordexp(substituted.c_str(), &words, WRDE_NOCMD);
  if (status != 0) {
    if (status == WRDE_NOSPACE) ::wordfree(&words);
    const char* why = status == WRDE_BADCHAR  ? "a pipe, redirection, ; & ( ) { } or a newline"
                      : status == WRDE_CMDSUB ? "a command substitution"
                      : status == WRDE_SYNTAX ? "unbalanced quotes"
                                              : "something it cannot expand";
    throw std::invalid_argument("the client command '" + command + "' has " + why +
                                ": give one program and its arguments (wrap anything more in a "
                                "script)");
  }
  std::vector<std::string> arguments(words.we_wordv, words.we_wordv + words.we_wordc);
  ::wordfree(&words);
  if (arguments.empty()) throw std::invalid_argument("the client command is empty");
  return arguments;
}

void checkClientCommand(const std::string& command) {
  const std::vector<std::string> arguments = clientArguments(command, 0, 0);
  if (findProgram(arguments.front()).empty()) {
    throw std::runtime_error(missingProgram(arguments.front()));
  }
}

std::string ClientExit::describe() const {
  if (!signaled) return fmt::format("exit status {}", code);
  const char* name = ::strsignal(code);
  return fmt::format("killed by signal {} ({})", code, name != nullptr ? name : "unknown");
}

ClientProcess::ClientProcess(const ClientLaunch& launch) {
  if (launch.arguments.empty()) throw std::invalid_argument("the client command is empty");
  if (findProgram(launch.arguments.front()).empty()) {
    throw std::runtime_error(missingProgram(launch.arguments.front()));
  }
  std::vector<std::string> arguments;
  if (launch.clock == ClientClock::kFaketime) {
    if (findProgram("faketime").empty()) {
      throw std::runtime_error(
          "--client-clock faketime needs Debian's faketime on the PATH (apt-get install faketime), "
          "or give --client-clock host");
    }
    // -m: the multi-threaded libfaketime, as ARIA clients run several threads.
    arguments = {"faketime", "-m", "-f", fmt::format("+0 x{}", launch.speed)};
  }
  arguments.insert(arguments.end(), launch.arguments.begin(), launch.arguments.end());

  std::vector<std::string> environment;
  for (char** entry = environ; *entry != nullptr; ++entry) environment.emplace_back(*entry);
  setVariable(environment, "SPEEDY_ROBOT_PORT", std::to_string(launch.robot_port));
  if (launch.vision_port > 0) {
    setVariable(environment, "SPEEDY_VISION_PORT", std::to_string(launch.vision_port));
  }

  const int log_fd =
      ::open(launch.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    throw std::runtime_error("cannot create the client log " + launch.log_path.string() + ": " +
                             std::strerror(errno));
  }
  posix_spawn_file_actions_t actions;
  ::posix_spawn_file_actions_init(&actions);
  ::posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  ::posix_spawn_file_actions_adddup2(&actions, log_fd, STDOUT_FILENO);
  ::posix_spawn_file_actions_adddup2(&actions, log_fd, STDERR_FILENO);
  // Its own process group (stopped as a whole), no signal blocked, every signal at its default:
  // a batch worker ignores SIGINT, its client must not inherit that.
  posix_spawnattr_t attributes;
  ::posix_spawnattr_init(&attributes);
  ::posix_spawnattr_setflags(
      &attributes, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  ::posix_spawnattr_setpgroup(&attributes, 0);
  sigset_t none;
  sigemptyset(&none);
  ::posix_spawnattr_setsigmask(&attributes, &none);
  sigset_t all;
  sigfillset(&all);
  ::posix_spawnattr_setsigdefault(&attributes, &all);

  std::vector<char*> argv;
  for (std::string& argument : arguments) argv.push_back(argument.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (std::string& entry : environment) envp.push_back(entry.data());
  envp.push_back(nullptr);
  const int error =
      ::posix_spawnp(&pid_, argv.front(), &actions, &attributes, argv.data(), envp.data());
  ::posix_spawn_file_actions_destroy(&actions);
  ::posix_spawnattr_destroy(&attributes);
  ::close(log_fd);
  if (error != 0) {
    pid_ = -1;
    throw std::runtime_error("cannot start the client '" + launch.arguments.front() +
                             "': " + std::strerror(error));
  }
}

ClientProcess::~ClientProcess() { stop(0.2); }

std::optional<ClientExit> ClientProcess::poll() {
  if (exit_ || pid_ < 0) return exit_;
  int status = 0;
  const pid_t got = ::waitpid(pid_, &status, WNOHANG);
  if (got == pid_) exit_ = exitOf(status);
  return exit_;
}

ClientExit ClientProcess::stop(double grace_s) {
  if (pid_ < 0) return exit_.value_or(ClientExit{});
  if (group_stopped_) return *exit_;
  if (!poll()) {
    ::kill(-pid_, SIGTERM);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
    while (!poll() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(kReapPoll);
  }
  // What the client started goes with it, whether it ended on its own or not.
  ::kill(-pid_, SIGKILL);
  group_stopped_ = true;
  if (!exit_) {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    exit_ = exitOf(status);
  }
  return *exit_;
}

std::string fileTail(const std::filesystem::path& path, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff from = size > static_cast<std::streamoff>(max_bytes)
                                  ? size - static_cast<std::streamoff>(max_bytes)
                                  : 0;
  in.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (from > 0) {
    const std::size_t line = tail.find('\n');
    if (line != std::string::npos && line + 1 < tail.size()) tail.erase(0, line + 1);
  }
  return tail;
}

}  // namespace speedy::engine
