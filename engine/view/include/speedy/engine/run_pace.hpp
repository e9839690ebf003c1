#pragma once
// The pace of a run watched in the viewer: pause, single step and speed, shared by `speedy view`'s
// simulated trials and `speedy dock --view`. The run calls afterCycle() after every controller
// cycle; it blocks there while paused (until a step, a resume, or the run's own reason to leave) and
// holds the run to `speed` simulated seconds per wall-clock second (0: as fast as the CPU allows).
// The controls come from the page's server threads; everything here is thread-safe.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "speedy/engine/view_controls.hpp"
#include "speedy/engine/view_server.hpp"

namespace speedy::engine {

class RunPace {
 public:
  // The fastest pace the page may ask for, short of "max" (simulated seconds per wall second).
  static constexpr double kMaxSpeed = 1000.0;

  RunPace(double speed, bool paused);

  // After a cycle that reached simulated time `time_s`: waits while paused, then until the pace's
  // due time. Returns early once `leave` is true (it is asked every 100 ms and on every wake()).
  void afterCycle(double time_s, const std::function<bool()>& leave);
  // The next afterCycle() starts the pace afresh (a new trial, a resumed run).
  void restartPace();
  // A waiting afterCycle() asks `leave` again now.
  void wake();

  // The page's pace controls: "pause", "resume", "step" (while paused), "speed" (x=N or x=max).
  // Returns nothing for any other command; throws std::invalid_argument naming a bad parameter.
  std::optional<ControlReply> control(const std::string& command,
                                      const std::map<std::string, std::string>& params);

  bool paused() const;
  double speed() const;  // 0: as fast as possible

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  double speed_;
  bool paused_;
  int steps_ = 0;  // cycles to run while paused
  bool repace_ = true;
  std::uint64_t wakes_ = 0;
  // The wall time at which simulated time pace_sim_s_ was reached.
  std::chrono::steady_clock::time_point pace_wall_;
  double pace_sim_s_ = 0.0;
};

}  // namespace speedy::engine
