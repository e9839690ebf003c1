#pragma once
// The kidnapped robot: at a given time the robot is picked up and put down somewhere else, its
// odometry unaware (`speedy batch|dock --kidnap-at S`). The event is drawn before the trial from its
// seed, so a record says where the robot went and a rerun does the same.

#include <cstdint>

#include "speedy/robot/robot_status.hpp"
#include "speedy/world/lab_map.hpp"
#include "speedy/world/reachable_floor.hpp"

namespace speedy::world {

struct KidnapEvent {
  double at_s = 0.0;   // simulated time of the jump
  robot::Pose2D pose;  // where the robot is put down, map frame
};

// The event of trial `index` of a run with `seed` at `at_s` (> 0, else std::invalid_argument): a
// pose drawn as a start pose is (sampleFreePose over `floor` with kStartMarginMm), from its own random
// stream ("kidnap-pose", index), so that it draws nothing from the trial's other streams.
KidnapEvent drawKidnap(const LabMap& map, const ReachableFloor& floor, double at_s,
                       std::uint64_t seed, std::uint64_t index);

}  // namespace speedy::world
