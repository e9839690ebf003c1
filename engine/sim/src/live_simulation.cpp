#include "speedy/engine/live_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "speedy/engine/sim_trial.hpp"
#include "speedy/engine/view_state.hpp"

namespace speedy::engine {

namespace {

// How long a waiting trial loop sleeps before looking at `stop` again.
constexpr auto kStopPoll = std::chrono::milliseconds(100);

nlohmann::json poseJson(const std::optional<robot::Pose2D>& pose) {
  if (!pose) return nullptr;
  return {{"x", pose->x_mm}, {"y", pose->y_mm}, {"h", pose->heading_deg}};
}

}  // namespace

LiveSimulation::LiveSimulation(const world::LabMap& map, LiveSimulationSettings settings,
                               const ListenAddress& address)
    : map_(map), settings_(std::move(settings)), pace_(settings_.speed, settings_.paused) {
  if (!map_.dock) throw std::invalid_argument(map_.source + ": the map has no docking station");
  if (!settings_.start && !map_.home) {
    throw std::invalid_argument(map_.source + ": no start pose given and the map has no RobotHome");
  }
  const nlohmann::json shown = {
      {"map", settings_.map_path},
      {"profile", controller::toString(settings_.profile)},
      {"detector", controller::vision::detectorKindName(settings_.detector)},
      {"max_time_s", settings_.max_time_s}};
  server_ = std::make_unique<ViewServer>(
      address,
      viewScene(ViewMode::kSimulation, "speedy view: " + settings_.map_path, &map_,
                settings_.config, shown),
      [this](const std::string& command, const std::map<std::string, std::string>& params) {
        return control(command, params);
      });
}

LiveSimulation::~LiveSimulation() = default;

std::string LiveSimulation::url() const { return server_->url(); }

nlohmann::json LiveSimulation::controlJson() const {
  return {{"trial", trial_},
          {"running", running_},
          {"paused", pace_.paused()},
          {"speed", pace_.speed()},
          {"seed", settings_.seed},
          {"lighting", toString(settings_.lighting)},
          {"realism", toString(settings_.realism)},
          {"start", poseJson(settings_.start)},
          {"t", sim_time_s_},
          {"outcome", last_outcome_}};
}

void LiveSimulation::publishControl() {
  nlohmann::json json;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    json = controlJson();
  }
  server_->publish("control", json);
}

ControlReply LiveSimulation::restartWith(std::unique_lock<std::mutex>& lock,
                                         const std::string& why) {
  restart_ = true;
  lock.unlock();
  changed_.notify_all();
  pace_.wake();
  return {200, why};
}

ControlReply LiveSimulation::control(const std::string& command,
                                     const std::map<std::string, std::string>& params) {
  if (std::optional<ControlReply> paced = pace_.control(command, params)) {
    publishControl();
    return *paced;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  ControlReply reply;
  if (command == "restart") {
    expectOnlyParams(params, {"seed"}, command);
    if (params.count("seed")) {
      const double seed = numberParam(params, "seed");
      if (seed < 0 || seed != std::floor(seed) || seed > 9.0e15) {
        throw std::invalid_argument("seed '" + params.at("seed") + "' is not a whole number >= 0");
      }
      settings_.seed = static_cast<std::uint64_t>(seed);
    } else {
      ++settings_.seed;
    }
    reply = restartWith(lock, fmt::format("restarted with seed {}", settings_.seed));
  } else if (command == "drop") {
    const robot::Pose2D pose = dropPoseParam(map_, params);
    settings_.start = pose;
    reply = restartWith(lock, fmt::format("dropped at ({:.0f} mm, {:.0f} mm, {:.0f} deg)",
                                          pose.x_mm, pose.y_mm, pose.heading_deg));
  } else if (command == "lighting") {
    expectOnlyParams(params, {"mode"}, command);
    settings_.lighting = parseLightingMode(requiredParam(params, "mode"));
    reply = restartWith(lock, "lighting " + toString(settings_.lighting));
  } else if (command == "realism") {
    expectOnlyParams(params, {"mode"}, command);
    settings_.realism = parseRealismMode(requiredParam(params, "mode"));
    reply = restartWith(lock, "realism " + toString(settings_.realism));
  } else {
    return {404, "unknown control '" + command +
                     "' (pause, resume, step, speed, restart, drop, lighting, realism)"};
  }
  if (lock.owns_lock()) lock.unlock();
  changed_.notify_all();
  publishControl();
  return reply;
}

void LiveSimulation::afterCycle(const controller::CycleRecord& record, const TraceRow& row,
                                const robot::RobotStatus& status) {
  std::unique_lock<std::mutex> lock(mutex_);
  sim_time_s_ = row.time_s;
  const int trial = trial_;
  lock.unlock();
  server_->publish("cycle", cycleJson(trial, record, row, status));
  pace_.afterCycle(row.time_s, [this] {
    std::lock_guard<std::mutex> guard(mutex_);
    return restart_ || stop_();
  });
}

void LiveSimulation::run(const std::function<bool()>& stop, int max_trials) {
  stop_ = stop;
  int ended = 0;
  while (!stop()) {
    LiveSimulationSettings settings;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      settings = settings_;
      restart_ = false;
      running_ = true;
      sim_time_s_ = 0.0;
      last_outcome_.clear();
      ++trial_;
    }
    pace_.restartPace();
    TrialSetup setup;
    setup.map = &map_;
    setup.start = settings.start;
    setup.seed = settings.seed;
    setup.lighting = settings.lighting;
    RealismPlan plan;
    plan.mode = settings.realism;
    setup.realism = drawTrialRealism(plan, settings.config.realism, settings.seed);
    setup.detector = settings.detector;
    setup.config = settings.config;
    setup.on_frame = [this](const robot::CameraFrame& frame) {
      if (frame.ok) server_->publishFrame(frame.image_bgr);
    };
    const std::unique_ptr<TrialBackend> backend = openSimulatedBackend(setup);
    ObservedBackend observed(*backend, [this, &stop] {
      std::lock_guard<std::mutex> lock(mutex_);
      return restart_ || stop();
    });

    TrialSettings trial;
    trial.controller = controllerConfig(settings.config, settings.profile);
    trial.controller.map = &map_;
    if (settings.start_known) {
      trial.controller.known_start = settings.start ? settings.start : map_.home;
    }
    trial.seed = settings.seed;
    trial.limits.max_time_s = settings.max_time_s;
    trial.on_cycle = [this, &observed](const controller::CycleRecord& record, const TraceRow& row) {
      afterCycle(record, row, observed.lastStatus());
    };
    server_->clearHistory();
    server_->publish("trial", {{"trial", trial_},
                               {"seed", settings.seed},
                               {"start", poseJson(settings.start ? settings.start : map_.home)},
                               {"lighting", toString(settings.lighting)},
                               {"realism", toString(settings.realism)},
                               {"realism_draw", toJson(setup.realism)}});
    publishControl();
    const TrialResult result = runTrial(observed, trial);
    ++ended;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = false;
      last_outcome_ = toString(result.outcome);
    }
    server_->publish("outcome", {{"trial", trial_},
                                 {"outcome", toString(result.outcome)},
                                 {"detail", result.detail},
                                 {"sim_time_s", result.sim_time_s}});
    publishControl();
    if (max_trials > 0 && ended >= max_trials) return;
    std::unique_lock<std::mutex> lock(mutex_);
    while (!restart_) {
      if (changed_.wait_for(lock, kStopPoll, [this] { return restart_; })) break;
      lock.unlock();
      const bool stopping = stop();
      lock.lock();
      if (stopping) return;
    }
  }
}

}  // namespace speedy::engine
