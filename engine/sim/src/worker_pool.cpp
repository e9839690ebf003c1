#include "speedy/engine/worker_pool.hpp"

#include "speedy/engine/trial_record.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <optional>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

namespace speedy::engine {

namespace {

using Clock = std::chrono::steady_clock;

// How often the parent looks at deadlines and the stop request while waiting for results.
constexpr int kPollPeriodMs = 100;

// Writes all of `size` bytes; false when the other end is gone.
bool writeAll(int fd, const void* data, std::size_t size) {
  const char* bytes = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t written = ::write(fd, bytes, size);
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) return false;
    bytes += written;
    size -= static_cast<std::size_t>(written);
  }
  return true;
}

// Reads exactly `size` bytes; false on end of file or error.
bool readAll(int fd, void* data, std::size_t size) {
  char* bytes = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t got = ::read(fd, bytes, size);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    bytes += got;
    size -= static_cast<std::size_t>(got);
  }
  return true;
}

// The worker side: read an index, run it, write back a length-prefixed JSON text. Never returns.
[[noreturn]] void workerMain(int task_fd, int result_fd, const WorkerInitFn& init,
                             const WorkerTaskFn& task) {
  std::string init_error;
  try {
    if (init) init();
  } catch (const std::exception& error) {
    init_error = std::string("worker start-up failed: ") + error.what();
  }
  std::uint64_t index = 0;
  while (readAll(task_fd, &index, sizeof index)) {
    nlohmann::json record;
    if (!init_error.empty()) {
      record = errorRecord(index, init_error);
    } else {
      try {
        record = task(index);
      } catch (const std::exception& error) {
        record = errorRecord(index, error.what());
      }
    }
    const std::string text = record.dump();
    const std::uint64_t length = text.size();
    if (!writeAll(result_fd, &length, sizeof length) ||
        !writeAll(result_fd, text.data(), text.size())) {
      break;
    }
  }
  ::_exit(0);
}

struct Worker {
  pid_t pid = -1;
  int task_fd = -1;    // parent writes indices here
  int result_fd = -1;  // parent reads records here
  std::optional<std::uint64_t> in_flight;
  Clock::time_point started;  // of the task in flight
};

Worker spawnWorker(const WorkerInitFn& init, const WorkerTaskFn& task,
                   const std::vector<Worker>& others) {
  int to_worker[2];
  int from_worker[2];
  // Close-on-exec: nothing the parent or a worker runs later inherits a worker's pipe.
  if (::pipe2(to_worker, O_CLOEXEC) != 0 || ::pipe2(from_worker, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("cannot create worker pipes: ") + std::strerror(errno));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("cannot fork worker: ") + std::strerror(errno));
  if (pid == 0) {
    // Die with the parent, even when it is killed outright; it may have died before this line.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
    ::signal(SIGINT, SIG_IGN);
    ::signal(SIGTERM, SIG_DFL);
    ::close(to_worker[1]);
    ::close(from_worker[0]);
    for (const Worker& other : others) {
      if (other.task_fd >= 0) ::close(other.task_fd);
      if (other.result_fd >= 0) ::close(other.result_fd);
    }
    workerMain(to_worker[0], from_worker[1], init, task);
  }
  ::close(to_worker[0]);
  ::close(from_worker[1]);
  return Worker{pid, to_worker[1], from_worker[0], std::nullopt, {}};
}

void killWorker(Worker& worker) {
  if (worker.pid > 0) ::kill(worker.pid, SIGKILL);
}

void retireWorker(Worker& worker) {
  if (worker.task_fd >= 0) ::close(worker.task_fd);
  if (worker.result_fd >= 0) ::close(worker.result_fd);
  worker.task_fd = worker.result_fd = -1;
  if (worker.pid > 0) {
    int status = 0;
    while (::waitpid(worker.pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  worker.pid = -1;
}

std::string describeDeath(pid_t pid) {
  // The worker's end of the pipe closes as it dies, a moment before its exit status can be
  // collected: wait for it a little (a worker that closed its pipe and lives on is not waited for).
  constexpr int kDeathWaitSteps = 2000;
  constexpr auto kDeathWaitStep = std::chrono::milliseconds(1);
  int status = 0;
  pid_t reaped = 0;
  for (int step = 0; step < kDeathWaitSteps; ++step) {
    reaped = ::waitpid(pid, &status, WNOHANG);
    if (reaped == pid || (reaped < 0 && errno != EINTR)) break;
    std::this_thread::sleep_for(kDeathWaitStep);
  }
  if (reaped == pid) {
    if (WIFSIGNALED(status)) {
      return std::string("worker process died with signal ") + std::to_string(WTERMSIG(status)) +
             " (" + strsignal(WTERMSIG(status)) + ")";
    }
    if (WIFEXITED(status)) {
      return "worker process exited with status " + std::to_string(WEXITSTATUS(status));
    }
  }
  return "worker process closed its pipe";
}

}  // namespace

nlohmann::json errorRecord(std::uint64_t index, const std::string& message) {
  return toJson(failedTrialRecord(index, message));
}

WorkerPoolReport runInWorkers(const std::vector<std::uint64_t>& indices,
                              const WorkerPoolOptions& options, const WorkerInitFn& init,
                              const WorkerTaskFn& task, const ResultFn& on_result) {
  if (options.jobs < 1) throw std::invalid_argument("jobs must be at least 1");
  if (!(options.task_deadline_s >= 0.0)) {
    throw std::invalid_argument("the task deadline must be 0 (none) or a positive number");
  }
  // A worker that dies must not kill the parent with SIGPIPE when it writes the next index.
  struct sigaction ignore_pipe {};
  ignore_pipe.sa_handler = SIG_IGN;
  struct sigaction previous_pipe {};
  ::sigaction(SIGPIPE, &ignore_pipe, &previous_pipe);

  const auto stop_requested = [&options] {
    return options.stop_requested && options.stop_requested();
  };
  const bool has_deadline = options.task_deadline_s > 0.0;
  const auto deadline = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options.task_deadline_s));

  std::deque<std::uint64_t> pending(indices.begin(), indices.end());
  const std::size_t worker_count = std::min<std::size_t>(static_cast<std::size_t>(options.jobs),
                                                         std::max<std::size_t>(1, indices.size()));
  std::vector<Worker> workers;
  auto dispatch = [&](Worker& worker) {
    while (!pending.empty() && !stop_requested()) {
      const std::uint64_t index = pending.front();
      pending.pop_front();
      if (writeAll(worker.task_fd, &index, sizeof index)) {
        worker.in_flight = index;
        worker.started = Clock::now();
        return;
      }
      // The worker is gone before it got the task: hand the task back and replace the worker.
      pending.push_front(index);
      retireWorker(worker);
      worker = spawnWorker(init, task, workers);
    }
    worker.in_flight.reset();
  };
  // Records `index` as failed with `why` and puts a fresh worker in the place of `worker`.
  auto replace = [&](Worker& worker, const std::string& why) {
    on_result(errorRecord(*worker.in_flight, why));
    retireWorker(worker);
    worker = spawnWorker(init, task, workers);
  };

  for (std::size_t i = 0; i < worker_count && !indices.empty(); ++i) {
    workers.push_back(spawnWorker(init, task, workers));
  }
  for (Worker& worker : workers) dispatch(worker);

  WorkerPoolReport report;
  while (true) {
    if (stop_requested()) {
      report.stopped = std::any_of(workers.begin(), workers.end(),
                                   [](const Worker& w) { return w.in_flight.has_value(); }) ||
                       !pending.empty();
      for (Worker& worker : workers) killWorker(worker);
      break;
    }
    std::vector<pollfd> fds;
    std::vector<std::size_t> owners;
    for (std::size_t i = 0; i < workers.size(); ++i) {
      if (workers[i].in_flight) {
        fds.push_back({workers[i].result_fd, POLLIN, 0});
        owners.push_back(i);
      }
    }
    if (fds.empty()) break;
    if (::poll(fds.data(), fds.size(), kPollPeriodMs) < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("poll on workers failed: ") + std::strerror(errno));
    }
    for (std::size_t k = 0; k < fds.size(); ++k) {
      Worker& worker = workers[owners[k]];
      if (fds[k].revents == 0) {
        if (has_deadline && Clock::now() - worker.started > deadline) {
          killWorker(worker);
          replace(worker, fmt::format("the trial passed its wall-clock deadline of {:g} s (hung "
                                      "or stopped); its worker was killed",
                                      options.task_deadline_s));
          dispatch(worker);
        }
        continue;
      }
      std::uint64_t length = 0;
      std::string text;
      bool received = readAll(worker.result_fd, &length, sizeof length);
      if (received) {
        text.resize(length);
        received = readAll(worker.result_fd, text.data(), text.size());
      }
      if (received) {
        on_result(nlohmann::json::parse(text));
      } else if (stop_requested()) {
        continue;  // killed by the same Ctrl-C: not the trial's fault, and not recorded
      } else {
        ::usleep(10000);  // let the kernel finish reaping so the cause can be named
        replace(worker, describeDeath(worker.pid));
      }
      dispatch(worker);
    }
  }
  for (Worker& worker : workers) retireWorker(worker);
  ::sigaction(SIGPIPE, &previous_pipe, nullptr);

  rusage usage{};
  ::getrusage(RUSAGE_CHILDREN, &usage);
  report.peak_worker_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss: KB
  return report;
}

}  // namespace speedy::engine
