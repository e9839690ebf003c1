#include "speedy/engine/run_pace.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace speedy::engine {

namespace {

// How long a paused or pacing run waits before asking `leave` again.
constexpr auto kLeavePoll = std::chrono::milliseconds(100);

}  // namespace

RunPace::RunPace(double speed, bool paused) : speed_(speed), paused_(paused) {}

bool RunPace::paused() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return paused_;
}

double RunPace::speed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return speed_;
}

void RunPace::restartPace() {
  std::lock_guard<std::mutex> lock(mutex_);
  repace_ = true;
}

void RunPace::wake() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++wakes_;
  }
  changed_.notify_all();
}

void RunPace::afterCycle(double time_s, const std::function<bool()>& leave) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (steps_ > 0) --steps_;
  while (paused_ && steps_ == 0) {
    const std::uint64_t wakes = wakes_;
    changed_.wait_for(lock, kLeavePoll, [&] { return wakes_ != wakes; });
    repace_ = true;
    lock.unlock();
    const bool leaving = leave();
    lock.lock();
    if (leaving) return;
  }
  if (repace_ || speed_ == 0.0) {
    repace_ = false;
    pace_wall_ = std::chrono::steady_clock::now();
    pace_sim_s_ = time_s;
    return;
  }
  const auto due = pace_wall_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>((time_s - pace_sim_s_) / speed_));
  while (std::chrono::steady_clock::now() < due) {
    const std::uint64_t wakes = wakes_;
    const auto until = std::min(due, std::chrono::steady_clock::now() + kLeavePoll);
    if (changed_.wait_until(lock, until, [&] { return wakes_ != wakes || repace_ || paused_; })) {
      if (repace_ || paused_) return;
    }
    lock.unlock();
    const bool leaving = leave();
    lock.lock();
    if (leaving) return;
  }
}

std::optional<ControlReply> RunPace::control(const std::string& command,
                                             const std::map<std::string, std::string>& params) {
  ControlReply reply;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (command == "pause" || command == "resume") {
      expectOnlyParams(params, {}, command);
      paused_ = command == "pause";
      steps_ = 0;
      repace_ = true;
      reply = {200, paused_ ? "paused" : "running"};
    } else if (command == "step") {
      expectOnlyParams(params, {}, command);
      if (!paused_) throw std::invalid_argument("step: pause first");
      ++steps_;
      reply = {200, "one cycle"};
    } else if (command == "speed") {
      expectOnlyParams(params, {"x"}, command);
      const std::string& text = requiredParam(params, "x");
      const double speed = text == "max" ? 0.0 : numberParam(params, "x");
      if (text != "max" && !(speed > 0.0 && speed <= kMaxSpeed)) {
        throw std::invalid_argument(
            fmt::format("speed x '{}': give a factor in (0, {:g}] or 'max'", text, kMaxSpeed));
      }
      speed_ = speed;
      repace_ = true;
      reply = {200, speed == 0.0 ? "as fast as possible" : fmt::format("{:g}x real time", speed)};
    } else {
      return std::nullopt;
    }
    ++wakes_;
  }
  changed_.notify_all();
  return reply;
}

}  // namespace speedy::engine
