#pragma once
// The simulated lab behind the Pioneer protocol: hw::SimulatedPioneer over world::SimWorld, what
// `speedy emulate` serves. The world's firmware model holds the setpoints, ramps and the 2 s
// watchdog, so a client over the wire drives exactly the robot an in-process trial drives.
//
// Thread-safe: the protocol server's thread steps the world while the rendered camera (on the vision
// server's thread) reads the true pose and the clock.

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "speedy/hw/simulated_pioneer.hpp"
#include "speedy/world/lab_map.hpp"
#include "speedy/world/sim_world.hpp"

namespace speedy::engine {

class EmulatedPioneer : public hw::SimulatedPioneer {
 public:
  // Builds the world (see world::SimWorld's constructor; throws what it throws).
  EmulatedPioneer(const world::LabMap& map, robot::Pose2D start_pose, std::uint64_t seed,
                  world::SimConfig config = {});

  void apply(const robot::MotionCommand& command) override;
  robot::RobotStatus advanceToNextStatus() override;
  robot::Pose2D truePose() const override;
  // The true pose at a recent simulated time (world::SimWorld::truePoseAt): for the camera's
  // latency, motion blur and rolling shutter.
  robot::Pose2D truePoseAt(double time_s) const;
  // Teleports the robot at rest; odometry restarts there (world::SimWorld::setPose).
  void setPose(const robot::Pose2D& pose) override;
  // Back to the start pose given at construction, at rest.
  void reset() override;
  double timeS() const override;

  // Runs `read` on the world under the lock (contact queries, the last status...).
  template <typename Read>
  auto withWorld(Read&& read) const {
    std::lock_guard lock(mutex_);
    return read(static_cast<const world::SimWorld&>(world_));
  }

  const robot::Pose2D& startPose() const { return start_pose_; }

  // The last status cycle: the status it ended with and the commands applied during it, in order
  // (what the viewer of `speedy emulate --view` shows).
  struct Cycle {
    robot::RobotStatus status;
    std::vector<robot::MotionCommand> commands;
  };
  Cycle lastCycle() const;

 private:
  mutable std::mutex mutex_;
  world::SimWorld world_;
  robot::Pose2D start_pose_;
  std::vector<robot::MotionCommand> commands_this_cycle_;
  Cycle last_cycle_;
};

}  // namespace speedy::engine
