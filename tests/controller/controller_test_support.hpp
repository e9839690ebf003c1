#pragma once
// Test doubles for the controller tests (no simulator): a scripted robot base whose motion is the
// real firmware model (robot::FirmwareMotionModel) with ideal kinematics and scripted stall flags
// and sonar, and a scripted vision source that can go blank, freeze or vanish.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "speedy/controller/docking_controller.hpp"
#include "speedy/controller/vision_types.hpp"
#include "speedy/robot/firmware_motion_model.hpp"
#include "speedy/robot/robot_base.hpp"

namespace speedy::controller {

// Readable gtest messages.
inline void PrintTo(DockingState state, std::ostream* out) { *out << toString(state); }
inline void PrintTo(Profile profile, std::ostream* out) { *out << toString(profile); }
inline void PrintTo(ControllerOutcome outcome, std::ostream* out) { *out << toString(outcome); }
inline void PrintTo(Landmark landmark, std::ostream* out) {
  *out << (landmark == Landmark::kGreen ? "green" : "yellow");
}

}  // namespace speedy::controller

namespace speedy::controller::testing {

// A robot base on a 100 ms status clock. Commands go through the firmware model; the pose is
// integrated from its wheel setpoints, except while both motors are stalled.
class ScriptedRobot : public robot::RobotBase {
 public:
  explicit ScriptedRobot(robot::Pose2D start = {}) : pose_(start) {
    firmware_.reset(0.0, start.heading_deg);
  }

  robot::StatusUpdate nextStatus() override {
    robot::StatusUpdate update;
    if (link_lost_after && cycle_ >= *link_lost_after) {
      update.error = "scripted link loss";
      return update;
    }
    if (cycle_ > 0) advance(params_.status_cycle_s);
    robot::RobotStatus& status = update.status;
    status.cycle = cycle_++;
    status.time_s = now_s_;
    status.odometry = pose_;
    status.vel_mm_s = last_.vel_mm_s;
    status.rot_vel_deg_s = last_.rot_vel_deg_s;
    status.left_wheel_mm_s = last_.left_mm_s;
    status.right_wheel_mm_s = last_.right_mm_s;
    status.left_stalled = left_stalled;
    status.right_stalled = right_stalled;
    status.sonar_range_mm = sonar_range_mm;
    status.heading_setpoint_deg = firmware_.headingSetpointDeg();
    status.moving = std::abs(last_.vel_mm_s) > 0.5 || std::abs(last_.rot_vel_deg_s) > 0.5;
    update.ok = true;
    return update;
  }

  void send(const robot::MotionCommand& command) override {
    sent.push_back(command);
    firmware_.apply(command, now_s_, pose_.heading_deg);
  }

  std::string name() const override { return "scripted"; }

  double nowS() const { return now_s_; }
  const robot::Pose2D& pose() const { return pose_; }
  const robot::FirmwareMotionModel& firmware() const { return firmware_; }

  // Scripted sensors, applied to every status from now on.
  bool left_stalled = false;
  bool right_stalled = false;
  // Wedged: the body turns but does not translate, and the motors report no stall.
  bool wedged = false;
  std::array<double, robot::kSonarCount> sonar_range_mm = {
      robot::kNoEcho, robot::kNoEcho, robot::kNoEcho, robot::kNoEcho,
      robot::kNoEcho, robot::kNoEcho, robot::kNoEcho};
  std::optional<std::uint64_t> link_lost_after;  // nextStatus fails from this status cycle on
  std::vector<robot::MotionCommand> sent;

 private:
  void advance(double dt_s) {
    // Ten firmware steps per status cycle.
    const int steps = 10;
    for (int i = 0; i < steps; ++i) {
      const double step_s = dt_s / steps;
      now_s_ += step_s;
      last_ = firmware_.update(now_s_, step_s, pose_.heading_deg);
      if (left_stalled && right_stalled) continue;
      const double heading_rad = pose_.heading_deg * std::numbers::pi / 180.0;
      if (!wedged) {
        pose_.x_mm += last_.vel_mm_s * std::cos(heading_rad) * step_s;
        pose_.y_mm += last_.vel_mm_s * std::sin(heading_rad) * step_s;
      }
      pose_.heading_deg = robot::wrapDeg(pose_.heading_deg + last_.rot_vel_deg_s * step_s);
    }
  }

  robot::Pioneer1Params params_ = robot::pioneer1();
  robot::FirmwareMotionModel firmware_{robot::pioneer1()};
  robot::Pose2D pose_;
  robot::WheelSetpoints last_;
  std::uint64_t cycle_ = 0;
  double now_s_ = 0.0;
};

// A vision source with one scripted reply per landmark, stamped with the current time unless the
// source is frozen (replies keep their old stamp) or vanished (not seen, stamped when it vanished).
class ScriptedVision : public VisionSource {
 public:
  void setTime(double now_s) { now_s_ = now_s; }
  void see(Landmark landmark, int x, int y) { replies_[landmark] = {x, y}; }
  void seeYellow(int x) { see(Landmark::kYellow, x, 230); }
  void hide(Landmark landmark) { replies_[landmark] = {kNotSeen, kNotSeen}; }
  void freeze() { frozen_at_s_ = now_s_; }
  void vanish() { vanished_at_s_ = now_s_; }
  void reappear() {
    frozen_at_s_.reset();
    vanished_at_s_.reset();
  }

  Observation latest(Landmark landmark) override {
    requests.push_back(landmark);
    if (vanished_at_s_) return Observation::notSeen(*vanished_at_s_);
    const auto [x, y] = replies_[landmark];
    Observation observation;
    observation.x = x;
    observation.y = y;
    observation.confidence = observation.seen() ? 1.0 : 0.0;
    observation.taken_at_s = frozen_at_s_ ? *frozen_at_s_ : now_s_;
    return observation;
  }
  std::string name() const override { return "scripted"; }

  std::vector<Landmark> requests;

 private:
  std::map<Landmark, std::pair<int, int>> replies_{{Landmark::kGreen, {kNotSeen, kNotSeen}},
                                                   {Landmark::kYellow, {kNotSeen, kNotSeen}}};
  double now_s_ = 0.0;
  std::optional<double> frozen_at_s_;
  std::optional<double> vanished_at_s_;
};

// A scripted robot, a scripted vision and a controller, cycled like runController.
struct Harness {
  explicit Harness(Profile profile, std::optional<ProfileSettings> settings = std::nullopt)
      : controller(makeConfig(profile, settings)) {}

  static ControllerConfig makeConfig(Profile profile, std::optional<ProfileSettings> settings) {
    ControllerConfig config;
    config.profile = profile;
    config.settings = settings;
    return config;
  }

  // One status packet -> step -> commands sent.
  const CycleRecord& cycle() {
    const robot::StatusUpdate update = robot.nextStatus();
    vision.setTime(update.status.time_s);
    records.push_back(controller.step(update.status, vision));
    for (const robot::MotionCommand& command : records.back().commands) robot.send(command);
    return records.back();
  }
  void run(int cycles) {
    for (int i = 0; i < cycles; ++i) cycle();
  }
  // Cycles until `done` holds for the last record (at most max_cycles); returns whether it did.
  bool runUntil(const std::function<bool(const CycleRecord&)>& done, int max_cycles) {
    for (int i = 0; i < max_cycles; ++i) {
      if (done(cycle())) return true;
    }
    return false;
  }
  const CycleRecord& last() const { return records.back(); }

  ScriptedRobot robot;
  ScriptedVision vision;
  DockingController controller;
  std::vector<CycleRecord> records;
};

// The value of the first command of `kind` in `commands`, if any.
inline std::optional<double> commandValue(const std::vector<robot::MotionCommand>& commands,
                                          robot::CommandKind kind) {
  for (const robot::MotionCommand& command : commands) {
    if (command.kind == kind) return command.value;
  }
  return std::nullopt;
}

inline bool hasEvent(const CycleRecord& record, DockingEvent event) {
  for (DockingEvent e : record.events) {
    if (e == event) return true;
  }
  return false;
}

inline bool fired(const CycleRecord& record, const std::string& action) {
  for (const std::string& name : record.active_actions) {
    if (name == action) return true;
  }
  return false;
}

}  // namespace speedy::controller::testing
