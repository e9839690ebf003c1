#pragma once
// Runs independent tasks in forked worker processes. Processes, not threads: two OSMesa (llvmpipe)
// contexts in two threads of one process render no faster together than one alone, while separate
// processes scale (measured on this machine, issue 6). Each worker calls `init` once (create its
// render context there, never in the parent) and then runs tasks one at a time.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace speedy::engine {

struct WorkerPoolOptions {
  WorkerPoolOptions() = default;
  WorkerPoolOptions(int worker_count) : jobs(worker_count) {}  // NOLINT: `{jobs}` reads well

  int jobs = 1;  // worker processes; 1 still forks one, so a crash cannot take the parent down
  // Wall-clock seconds one task may take; a worker still on it then (an endless loop, a stopped
  // process) is killed, the task recorded as an error saying so, and a new worker started.
  // 0: no deadline.
  double task_deadline_s = 0.0;
  // Asked between results (may be empty): once true, no task is started any more, the workers are
  // killed and the tasks in flight are dropped (not recorded), and runInWorkers returns.
  std::function<bool()> stop_requested;
};

struct WorkerPoolReport {
  double peak_worker_rss_mb = 0.0;  // the peak resident set size over all workers
  bool stopped = false;             // stop_requested ended the run before every task was done
};

// Workers die with the parent (PR_SET_PDEATHSIG), hold none of its other pipes (close-on-exec), and
// ignore SIGINT: a Ctrl-C is the parent's to handle.

// Called in the worker, once, before its first task.
using WorkerInitFn = std::function<void()>;
// Runs task `index` in the worker and returns its record. An exception becomes a record
// {"index": i, "outcome": "ERROR", "error": what()} made by the pool; so does a worker that dies
// (crash, signal) with the task in flight, and the pool starts a new worker.
using WorkerTaskFn = std::function<nlohmann::json(std::uint64_t index)>;
// Called in the parent, in completion order, for every finished task, before the next result is
// read: the place to append the record to disk.
using ResultFn = std::function<void(const nlohmann::json& record)>;

WorkerPoolReport runInWorkers(const std::vector<std::uint64_t>& indices,
                              const WorkerPoolOptions& options, const WorkerInitFn& init,
                              const WorkerTaskFn& task, const ResultFn& on_result);

// The record the pool makes for a task that failed with `message`.
nlohmann::json errorRecord(std::uint64_t index, const std::string& message);

}  // namespace speedy::engine
