#include "speedy/controller/command_reflector.hpp"

#include <algorithm>
#include <cmath>

#include "speedy/robot/firmware_motion_model.hpp"

namespace speedy::controller {

CommandReflector::CommandReflector(double max_vel_mm_s, double max_rot_vel_deg_s)
    : max_vel_mm_s_(max_vel_mm_s), abs_max_rot_vel_deg_s_(max_rot_vel_deg_s) {}

std::vector<robot::MotionCommand> CommandReflector::reflect(const DesiredMotion& resolved,
                                                            const robot::RobotStatus& status) {
  std::vector<robot::MotionCommand> commands;
  if (first_cycle_) commands.push_back(robot::MotionCommand::maxVelocity(max_vel_mm_s_));

  // Translation: this cycle's vel, or the last one, inside this cycle's limits.
  std::optional<double> vel_mm_s = last_vel_mm_s_;
  if (resolved.vel().isSet()) vel_mm_s = std::round(resolved.vel().value());
  if (vel_mm_s) {
    double max_vel = max_vel_mm_s_;
    if (resolved.maxVel().isSet()) max_vel = std::min(resolved.maxVel().value(), max_vel_mm_s_);
    double max_neg_vel = -max_vel_mm_s_;
    if (resolved.maxNegVel().isSet()) {
      max_neg_vel = std::max(-std::abs(resolved.maxNegVel().value()), -max_vel_mm_s_);
    }
    vel_mm_s = std::clamp(*vel_mm_s, std::round(max_neg_vel), std::round(max_vel));
    commands.push_back(robot::MotionCommand::velocity(*vel_mm_s));
    last_vel_mm_s_ = vel_mm_s;
  }

  // Rotational limit.
  double max_rot_vel = abs_max_rot_vel_deg_s_;
  if (resolved.maxRotVel().isSet()) {
    max_rot_vel = std::min(resolved.maxRotVel().value(), abs_max_rot_vel_deg_s_);
  }
  max_rot_vel = std::round(max_rot_vel);
  if (first_cycle_ || std::abs(max_rot_vel - last_sent_max_rot_vel_deg_s_) >= 1.0) {
    commands.push_back(robot::MotionCommand::maxRotVelocity(max_rot_vel));
    last_sent_max_rot_vel_deg_s_ = max_rot_vel;
  }

  // Rotation: delta heading first, then rot vel, else the last command again.
  const double heading_deg = status.odometry.heading_deg;
  if (resolved.deltaHeading().isSet()) {
    const double delta_deg = resolved.deltaHeading().value();
    if (std::lround(delta_deg) == 0) {
      last_rotation_ = robot::MotionCommand::rotVelocity(0.0);
      commanded_heading_deg_ = heading_deg;
    } else {
      const double target_deg = std::round(robot::wrapDeg(heading_deg + delta_deg));
      last_rotation_ = robot::MotionCommand::heading(target_deg);
      commanded_heading_deg_ = target_deg;
    }
  } else if (resolved.rotVel().isSet()) {
    last_rotation_ = robot::MotionCommand::rotVelocity(std::round(resolved.rotVel().value()));
    commanded_heading_deg_ = heading_deg;
  }
  if (last_rotation_) commands.push_back(*last_rotation_);

  if (commands.empty()) commands.push_back(robot::MotionCommand::pulse());
  first_cycle_ = false;
  return commands;
}

}  // namespace speedy::controller
