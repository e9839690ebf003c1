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
// The navigate profile's path following (not one of the report's).
inline constexpr int kFollowPathPriority = 70;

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
// Wandering at 350 mm/s (the Pioneer 1's limit is 400): in 100 ms cycles the robot moves 35 mm
// while the camera sees 1.1 m of floor ahead.
inline constexpr double kImprovedWanderVelocity = 350.0;
// After an avoidance, turn on by 0..90 degrees more.
inline constexpr double kImprovedTurnAwayMinDeg = 0.0;
inline constexpr double kImprovedTurnAwayMaxDeg = 90.0;
// A turn-away ends within this many degrees of its heading, or after this many cycles (held back
// by a higher priority).
inline constexpr double kTurnAwayDoneDeg = 3.0;
// A green that two approaches lost at about the same place is a distractor (the green storage box:
// seen far off, rejected as too large up close) for 3 minutes. The radius covers where a box face,
// taken for floor, appears from different directions (up to half a metre beyond the box).
inline constexpr int kImprovedFalseGreenStrikes = 2;
inline constexpr double kImprovedFalseGreenRadiusMm = 800.0;
inline constexpr double kImprovedFalseGreenMemoryS = 180.0;
// Seeking unseen floor: the course is reviewed every metre of wander and changed when another
// course would bring at least 4 more unseen cells (of 0.5 m) into view. A new course must be clear
// by sonar: no echo within 25 degrees of it closer than 800 mm (twice AvoidFront's distance)
// beyond the robot's radius.
inline constexpr double kCourseReviewEveryMm = 1000.0;
inline constexpr int kCourseReviewMarginCells = 4;
inline constexpr double kCourseClearMm = 800.0;
inline constexpr double kCourseClearHalfAngleDeg = 25.0;
inline constexpr int kTurnAwayMaxCycles = 100;

}  // namespace speedy::controller
