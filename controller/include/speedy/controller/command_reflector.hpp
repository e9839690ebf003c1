#pragma once
// Turns the resolved desired motion into Pioneer commands, as ARIA's ArRobot state reflector does
// for actions:
//   - translation: a set vel channel gives VEL round(vel), clipped to the max vel / max negative
//     vel limits and the robot's maximum; an unset one repeats the last VEL (ARIA keeps the last
//     action value);
//   - rotation: a set delta heading gives HEAD round(heading + delta) (absolute, +ccw), or RVEL 0
//     when the delta rounds to 0; else a set rot vel gives RVEL round(rot vel) (RVEL 0 when it
//     rounds to 0); else the last rotation command is repeated;
//   - limits: SETV with the robot's maximum speed and SETRV with the absolute maximum rotational
//     speed (the report's setAbsoluteMaxRotVel(20)) on the first cycle, and SETRV again whenever a
//     max rot vel channel changes what that limit is.
// Departure from ARIA: ARIA re-sends an unchanged VEL or rotation command only every 500 ms (and a
// PULSE when nothing was sent); we send VEL and the rotation command every cycle. The firmware
// setpoints are the same either way, and the command watchdog is fed every cycle.

#include <optional>
#include <vector>

#include "speedy/controller/desired_motion.hpp"
#include "speedy/robot/motion_command.hpp"
#include "speedy/robot/robot_status.hpp"

namespace speedy::controller {

class CommandReflector {
 public:
  // `max_vel_mm_s`: the robot's translational maximum (sent with SETV); `max_rot_vel_deg_s`: the
  // absolute maximum rotational velocity (sent with SETRV, no action may exceed it).
  CommandReflector(double max_vel_mm_s, double max_rot_vel_deg_s);

  // The commands for this cycle (never empty: a PULSE when no action has ever asked for motion).
  std::vector<robot::MotionCommand> reflect(const DesiredMotion& resolved,
                                            const robot::RobotStatus& status);

  // The translational velocity (mm/s) last commanded.
  double commandedVelMmS() const { return last_vel_mm_s_.value_or(0.0); }
  // The heading (deg) last commanded with HEAD, or the robot's heading when rotation was last
  // stopped (RVEL 0) or commanded as a rot vel.
  double commandedHeadingDeg() const { return commanded_heading_deg_; }

 private:
  double max_vel_mm_s_;
  double abs_max_rot_vel_deg_s_;
  bool first_cycle_ = true;
  double last_sent_max_rot_vel_deg_s_ = 0.0;
  std::optional<double> last_vel_mm_s_;
  std::optional<robot::MotionCommand> last_rotation_;
  double commanded_heading_deg_ = 0.0;
};

}  // namespace speedy::controller
