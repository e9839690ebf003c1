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
  int jobs = 1;  // worker processes; 1 still forks one, so a crash cannot take the parent down
};

// Called in the worker, once, before its first task.
using WorkerInitFn = std::function<void()>;
// Runs task `index` in the worker and returns its record. An exception becomes a record
// {"index": i, "outcome": "ERROR", "error": what()} made by the pool; so does a worker that dies
// (crash, signal) with the task in flight, and the pool starts a new worker.
using WorkerTaskFn = std::function<nlohmann::json(std::uint64_t index)>;
// Called in the parent, in completion order, for every finished task, before the next result is
// read: the place to append the record to disk.
using ResultFn = std::function<void(const nlohmann::json& record)>;

// Returns the peak resident set size over all workers, in megabytes.
double runInWorkers(const std::vector<std::uint64_t>& indices, const WorkerPoolOptions& options,
                    const WorkerInitFn& init, const WorkerTaskFn& task, const ResultFn& on_result);

// The record the pool makes for a task that failed with `message`.
nlohmann::json errorRecord(std::uint64_t index, const std::string& message);

}  // namespace speedy::engine
