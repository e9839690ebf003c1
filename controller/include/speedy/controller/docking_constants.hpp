#pragma once
// The constants of the original navigation program (the report's appendix A), under the listing's
// own names. Velocities in mm/s, angles in degrees, counts in controller cycles (100 ms each, the
// cycle being chained to the robot's status packets).

namespace speedy::controller {

// Action priorities (Robotica.cpp, figure 9).
inline constexpr int kStallRecoverPriority = 100;
inline constexpr int kAvoidFrontPriority = 80;
inline constexpr int kWanderForGreenLandmarkPriority = 60;
inline constexpr int kGoToGreenLandmarkPriority = 59;
inline constexpr int kSearchYellowLandmarkPriority = 58;
inline constexpr int kKeepYellowLandmarkPriority = 57;

// Robotica.cpp.
inline constexpr double kAbsoluteMaxRotVelDegS = 20.0;  // setAbsoluteMaxRotVel(20)
inline constexpr int kReportCycleTimeMs = 300;          // setCycleTime(300): no effect when chained

// WanderForGreenLandmark.cpp.
inline constexpr int kWanderVelocity = 120;
inline constexpr int kStopRotation = 80;  // cycles of the recovery pan
inline constexpr int kWanderAngle = 10;   // delta heading per pan cycle

// GoToGreenLandmark.cpp.
inline constexpr int kYThreshold = 220;  // green centroid row: "near"
inline constexpr int kNearStop = 30;     // cycles of the final approach
inline constexpr int kGoFactor = 10;     // delta heading = (kXOffset - x) / kGoFactor
inline constexpr int kGoVelocity = 100;
inline constexpr int kNearVelocity = 80;
inline constexpr int kGreenLost = 20;  // cycles before the green landmark counts as lost for good
inline constexpr int kXOffset = 160;   // image centre column

// SearchYellowLandmark.cpp.
inline constexpr int kAlignmentTolerance = 20;  // |x| below this: aligned
inline constexpr int kSearchAngle = -10;        // delta heading per search cycle
inline constexpr int kSearchLimit = 100;        // cycles before the alignment fails
inline constexpr int kYellowMax = 50;           // x assumed when the strip is not seen
inline constexpr int kStopDuration = 5;         // still cycles before following

// KeepYellowLandmark.cpp.
inline constexpr int kKeepFactor = 5;  // delta heading = -x / kKeepFactor
inline constexpr int kYellowLost = 20;
inline constexpr int kKeepVelocity = 80;

// The improved profile's own constants (profiles.hpp, the difference table, says why).
inline constexpr int kCyclesPerSecond = 10;  // the cycle is chained to 100 ms status packets
// Cycles of a full turn on the spot at the absolute rotational limit: 360 / 20 * 10 = 180 (18 s).
inline constexpr int kFullTurnCycles =
    static_cast<int>(360.0 / kAbsoluteMaxRotVelDegS) * kCyclesPerSecond;
// The alignment rotates a full turn and 40 cycles more (the turn starts from rest, and the strip
// must cross the centre of the band, not just enter it) before it fails.
inline constexpr int kImprovedSearchLimit = kFullTurnCycles + 40;
// The recovery pan and the look-around pan: a full turn and 20 cycles of overlap.
inline constexpr int kImprovedPanCycles = kFullTurnCycles + 20;
// The search gives up after 20 minutes without reaching the rectangle: twice a batch trial's
// 10-minute cap, so that in trials the robot keeps looking to the end.
inline constexpr double kImprovedSearchTimeoutS = 1200.0;
// Failed attempts (alignment failed, strip lost for good, a stall that is not the dock, following
// timed out) before giving up: in 10 minutes of trial about a dozen attempts fit.
inline constexpr int kImprovedMaxRetries = 10;

}  // namespace speedy::controller
