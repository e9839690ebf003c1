#include "speedy/engine/emulated_pioneer.hpp"

namespace speedy::engine {

EmulatedPioneer::EmulatedPioneer(const world::LabMap& map, robot::Pose2D start_pose,
                                 std::uint64_t seed, world::SimConfig config)
    : world_(map, start_pose, seed, std::move(config)), start_pose_(start_pose) {}

void EmulatedPioneer::apply(const robot::MotionCommand& command) {
  std::lock_guard lock(mutex_);
  world_.apply(command);
  commands_this_cycle_.push_back(command);
}

robot::RobotStatus EmulatedPioneer::advanceToNextStatus() {
  std::lock_guard lock(mutex_);
  last_cycle_.status = world_.advanceToNextStatus();
  last_cycle_.commands = std::move(commands_this_cycle_);
  commands_this_cycle_.clear();
  return last_cycle_.status;
}

EmulatedPioneer::Cycle EmulatedPioneer::lastCycle() const {
  std::lock_guard lock(mutex_);
  return last_cycle_;
}

robot::Pose2D EmulatedPioneer::truePose() const {
  std::lock_guard lock(mutex_);
  return world_.truePose();
}

robot::Pose2D EmulatedPioneer::truePoseAt(double time_s) const {
  std::lock_guard lock(mutex_);
  return world_.truePoseAt(time_s);
}

void EmulatedPioneer::setPose(const robot::Pose2D& pose) {
  std::lock_guard lock(mutex_);
  world_.setPose(pose);
}

void EmulatedPioneer::reset() {
  std::lock_guard lock(mutex_);
  world_.setPose(start_pose_);
}

double EmulatedPioneer::timeS() const {
  std::lock_guard lock(mutex_);
  return world_.timeS();
}

}  // namespace speedy::engine
