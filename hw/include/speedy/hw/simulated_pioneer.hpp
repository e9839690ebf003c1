#pragma once
// What the protocol emulator (PioneerServer) needs from a simulated robot. hw/ does not know the
// simulator: engine/ adapts world::SimWorld to this (engine/sim/src/emulated_pioneer.cpp), and
// tests use small kinematic robots. Implementations drive their base through
// robot::FirmwareMotionModel, so the firmware's setpoints, ramps and 2 s watchdog behave as on the
// real robot.
//
// All calls come from the server's one thread.

#include "speedy/robot/motion_command.hpp"
#include "speedy/robot/robot_status.hpp"

namespace speedy::hw {

class SimulatedPioneer {
 public:
  virtual ~SimulatedPioneer() = default;

  // Executes a client command at the current simulated time (every command, PULSE included, feeds
  // the watchdog).
  virtual void apply(const robot::MotionCommand& command) = 0;

  // Advances simulated time by one status cycle (100 ms) and returns the status at its end.
  virtual robot::RobotStatus advanceToNextStatus() = 0;

  // The true pose in the map frame (what SIMSTAT reports).
  virtual robot::Pose2D truePose() const = 0;

  // Moves the robot to `pose` at rest (SIM_SET_POSE). What odometry does is the implementation's:
  // MobileSim leaves it, world::SimWorld restarts it at the new pose. Clients judge outcomes by the
  // SIMSTAT true pose, never by odometry.
  virtual void setPose(const robot::Pose2D& pose) = 0;

  // Back to the start pose, at rest (SIM_RESET).
  virtual void reset() = 0;

  // Simulated seconds since the start.
  virtual double timeS() const = 0;
};

}  // namespace speedy::hw
