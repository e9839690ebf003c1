#pragma once
// The ActivMedia Pioneer 1 as ARIA models it (robot parameter file "pion1m"), plus the wheel track that
// ARIA's tables leave out. Units are in the names; angles are degrees, positive counter-clockwise.

#include <array>
#include <cstddef>

namespace speedy::robot {

// One sonar transducer on the robot body: position in the robot frame (x forward, y left) and the
// direction it faces.
struct SonarMount {
  double x_mm;
  double y_mm;
  double heading_deg;
};

inline constexpr std::size_t kSonarCount = 7;

struct Pioneer1Params {
  double radius_mm = 220.0;
  double width_mm = 400.0;
  double length_mm = 500.0;
  // Distance between the two drive wheels' contact points. Not in ARIA's tables: assumed 330 mm
  // (a 400 mm wide body with ~35 mm wheels inset), see SPEC section 5.
  double wheel_track_mm = 330.0;
  double max_vel_mm_s = 400.0;
  double max_rot_vel_deg_s = 100.0;
  // The Pioneer 1 has no acceleration commands; these are the firmware's fixed ramps (assumed, the
  // P2OS defaults).
  double trans_accel_mm_s2 = 300.0;
  double trans_decel_mm_s2 = 300.0;
  double rot_accel_deg_s2 = 100.0;
  double rot_decel_deg_s2 = 100.0;
  // Protocol conversion factors (ARIA pion1m).
  double angle_conv_rad = 0.0061359;  // 2*pi/1024 per angle unit
  double dist_conv_mm = 0.05066;      // per odometry unit
  double vel_conv_mm_s = 2.5332;      // per wheel-velocity unit
  double range_conv_mm = 0.1734;      // per sonar range unit
  double diff_conv = 1.0 / 300.0;
  // ARIA ignores sonar readings at or beyond this range.
  double sonar_max_range_mm = 5000.0;
  double status_cycle_s = 0.1;  // one status packet (SIP) every 100 ms
  double watchdog_s = 2.0;      // motors stop after this long without a client command
  std::array<SonarMount, kSonarCount> sonars = {{
      {100, 100, 90},
      {120, 80, 30},
      {130, 40, 15},
      {130, 0, 0},
      {130, -40, -15},
      {120, -80, -30},
      {100, -100, -90},
  }};
};

// The default Pioneer 1 parameter set.
const Pioneer1Params& pioneer1();

}  // namespace speedy::robot
