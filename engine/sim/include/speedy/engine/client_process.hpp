#pragma once
// An external robot program (an ARIA client, `speedy dock --robot tcp:...`) run for one batch
// trial: its command line with the session's ports put in, its own process group (so whatever it
// starts is stopped with it), its output in a log file, and optionally libfaketime's clock running
// at the emulator's speed, so its timers and sleeps keep simulated time.

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace speedy::engine {

// Where a client's clock comes from. kFaketime runs it under Debian's `faketime` (libfaketime,
// multi-threaded variant) at the emulator's speed: time(), gettimeofday(), clock_gettime() and the
// relative sleeps (sleep, usleep, nanosleep, poll and select timeouts) run that much faster. A client
// that reads time another way (the TSC, a hardware clock, an absolute clock_nanosleep) is not
// covered; see the README's "Testing your own ARIA program".
enum class ClientClock { kHost, kFaketime };
std::string toString(ClientClock clock);
// "host" or "faketime"; throws std::invalid_argument naming the text.
ClientClock parseClientClock(const std::string& text);

// The client's command line as words: shell quoting ('...', "...", \) and $VARIABLES as a shell
// reads them, with "{robot_port}" and "{vision_port}" replaced by the ports first. No pipes, no
// redirections, no command substitution: throws std::invalid_argument saying what it cannot take.
std::vector<std::string> clientArguments(const std::string& command, int robot_port,
                                         int vision_port);

// Throws what clientArguments throws, or std::runtime_error when its program cannot be found or
// run: for refusing a batch's client before its first trial.
void checkClientCommand(const std::string& command);

struct ClientLaunch {
  std::vector<std::string> arguments;  // the program and its arguments (clientArguments)
  int robot_port = 0;                  // SPEEDY_ROBOT_PORT in its environment
  int vision_port = 0;                 // SPEEDY_VISION_PORT (0: not set)
  ClientClock clock = ClientClock::kHost;
  double speed = 1.0;              // simulated seconds per real second, for kFaketime
  std::filesystem::path log_path;  // its stdout and stderr; stdin is /dev/null
};

// How a client process ended.
struct ClientExit {
  bool signaled = false;
  int code = 0;  // the exit status, or the signal number when signaled
  bool ok() const { return !signaled && code == 0; }
  std::string describe() const;  // "exit status 3", "killed by signal 11 (Segmentation fault)"
};

class ClientProcess {
 public:
  // Starts the client. Throws std::runtime_error naming the program when it cannot be started (not
  // found, not executable, no faketime on the PATH for kFaketime) or the log cannot be created.
  explicit ClientProcess(const ClientLaunch& launch);
  // Stops the whole process group if it still runs (stop()).
  ~ClientProcess();
  ClientProcess(const ClientProcess&) = delete;
  ClientProcess& operator=(const ClientProcess&) = delete;

  // The exit once it has ended (without waiting), nullopt while it runs.
  std::optional<ClientExit> poll();
  // SIGTERM to the client's process group, SIGKILL to the group after `grace_s` if the client has
  // not ended, then waits for the client. The group's other members get SIGKILL too, so nothing it
  // started outlives the trial. Returns how the client ended; safe to call after it has ended.
  ClientExit stop(double grace_s = 1.0);

  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  std::optional<ClientExit> exit_;
  bool group_stopped_ = false;  // once only: later the group's id may name another group
};

// The last `max_bytes` of the file, from a line start where there is one; empty when unreadable.
std::string fileTail(const std::filesystem::path& path, std::size_t max_bytes);

}  // namespace speedy::engine
