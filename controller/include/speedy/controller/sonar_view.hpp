#pragma once
// ARIA's checkRangeDevicesCurrentPolar for the Pioneer 1 sonar ring: each current sonar range is
// turned into a point in the robot frame (the transducer's mount position plus the range along its
// direction), and the closest point inside an angular sector is reported by its distance from the
// robot's centre and its bearing.

#include "speedy/robot/pioneer1.hpp"
#include "speedy/robot/robot_status.hpp"

namespace speedy::controller {

struct PolarReading {
  // Distance from the robot centre to the closest reading (mm); robot.sonar_max_range_mm when the
  // sector holds none, as ARIA returns the device's maximum range.
  double range_mm = 0.0;
  double bearing_deg = 0.0;  // bearing of that reading (+ccw, 0 ahead); 0 when none was found
  bool found = false;
};

// The closest reading in the sector swept counter-clockwise from `start_deg` to `end_deg`
// (ARIA's convention: (-70, 70) is the front 140 degrees, (120, -120) the rear 120 degrees; bounds
// excluded). Readings that are not finite or at or beyond robot.sonar_max_range_mm are ignored, as
// ARIA ignores them.
PolarReading closestSonarReading(const robot::RobotStatus& status,
                                 const robot::Pioneer1Params& robot, double start_deg,
                                 double end_deg);

// ARIA's ArMath::angleBetween: whether `angle_deg` lies strictly inside the counter-clockwise sweep
// from `start_deg` to `end_deg`.
bool angleBetween(double angle_deg, double start_deg, double end_deg);

}  // namespace speedy::controller
