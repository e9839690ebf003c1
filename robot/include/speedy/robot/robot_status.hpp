#pragma once
// What the robot reports each status cycle, in the units the controller works in. The simulator and
// the serial backend fill the same structure, so the controller cannot tell them apart.

#include <array>
#include <cstdint>
#include <limits>

#include "speedy/robot/pioneer1.hpp"

namespace speedy::robot {

// A planar pose: millimetres and degrees, heading positive counter-clockwise.
struct Pose2D {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double heading_deg = 0.0;
};

// A sonar range of +infinity means "no echo within range".
inline constexpr double kNoEcho = std::numeric_limits<double>::infinity();

struct RobotStatus {
  std::uint64_t cycle = 0;  // status packets received since the connection opened
  double time_s = 0.0;      // robot-side clock at this status cycle
  Pose2D odometry;          // dead-reckoned pose, as the firmware integrates it
  double left_wheel_mm_s = 0.0;
  double right_wheel_mm_s = 0.0;
  double vel_mm_s = 0.0;       // (left + right) / 2
  double rot_vel_deg_s = 0.0;  // from the wheel difference and the wheel track
  bool left_stalled = false;
  bool right_stalled = false;
  bool motors_enabled = true;
  bool moving = false;  // the SIP type: 0x33 moving, 0x32 stopped
  double battery_v = 12.0;
  double heading_setpoint_deg = 0.0;
  std::array<double, kSonarCount> sonar_range_mm = {kNoEcho, kNoEcho, kNoEcho, kNoEcho,
                                                    kNoEcho, kNoEcho, kNoEcho};
};

}  // namespace speedy::robot
