#include <cmath>

#include <gtest/gtest.h>

#include "speedy/robot/units.hpp"
#include "world/sim/sim_test_worlds.hpp"

namespace speedy::world {
namespace {

using robot::MotionCommand;
using testing::bigRoom;
using testing::driveFor;
using testing::exactConfig;

// Drives and turns at once, so that position and heading both change every step.
void driveAndTurn(SimWorld& world, int cycles) {
  for (int cycle = 0; cycle < cycles; ++cycle) {
    world.apply(MotionCommand::velocity(300));
    world.apply(MotionCommand::rotVelocity(40));
    world.advanceToNextStatus();
  }
}

TEST(SimPoseHistory, GivesThePoseAtEachStepAndInterpolatesBetween) {
  SimWorld world(bigRoom(), {0, 0, 170}, 1, exactConfig());
  driveAndTurn(world, 10);
  // Step by step, the pose after each step is what truePoseAt answers for its time.
  std::vector<std::pair<double, robot::Pose2D>> steps;
  const double dt_s = world.config().physics_dt_s;
  for (int cycle = 0; cycle < 3; ++cycle) {
    world.apply(MotionCommand::velocity(300));
    world.apply(MotionCommand::rotVelocity(40));
    world.advanceToNextStatus();
    steps.emplace_back(world.timeS(), world.truePose());
  }
  for (const auto& [time_s, pose] : steps) {
    const robot::Pose2D recalled = world.truePoseAt(time_s);
    EXPECT_DOUBLE_EQ(recalled.x_mm, pose.x_mm);
    EXPECT_DOUBLE_EQ(recalled.y_mm, pose.y_mm);
    EXPECT_DOUBLE_EQ(recalled.heading_deg, pose.heading_deg);
  }
  // Half a step before now: half way between the last two steps' poses. The heading crosses 180
  // (the robot started at 170 and turns left at 40 deg/s): interpolated the short way round.
  const double now_s = world.timeS();
  const robot::Pose2D before = world.truePoseAt(now_s - dt_s);
  const robot::Pose2D now = world.truePoseAt(now_s);
  const robot::Pose2D half = world.truePoseAt(now_s - dt_s / 2.0);
  EXPECT_NEAR(half.x_mm, (before.x_mm + now.x_mm) / 2.0, 1e-9);
  EXPECT_NEAR(half.y_mm, (before.y_mm + now.y_mm) / 2.0, 1e-9);
  EXPECT_NEAR(robot::wrapDeg(half.heading_deg - before.heading_deg),
              robot::wrapDeg(now.heading_deg - before.heading_deg) / 2.0, 1e-9);
  EXPECT_GT(std::abs(now.x_mm - before.x_mm), 1.0);

  // 0.4 s ago the robot was elsewhere, and turned about 16 deg less far.
  const robot::Pose2D earlier = world.truePoseAt(now_s - 0.4);
  EXPECT_NEAR(robot::wrapDeg(now.heading_deg - earlier.heading_deg), 16.0, 1.0);
  EXPECT_NEAR(std::hypot(now.x_mm - earlier.x_mm, now.y_mm - earlier.y_mm), 120.0, 5.0);
}

TEST(SimPoseHistory, ClampsToWhatItRecordedAndRestartsAtATeleport) {
  SimWorld world(bigRoom(), {0, 0, 0}, 1, exactConfig());
  driveAndTurn(world, 20);
  const double now_s = world.timeS();
  const robot::Pose2D now = world.truePose();
  // The future is the present.
  EXPECT_DOUBLE_EQ(world.truePoseAt(now_s + 1.0).x_mm, now.x_mm);
  // Beyond the half second kept: the oldest pose kept, which is not the start.
  const robot::Pose2D oldest = world.truePoseAt(now_s - 10.0);
  EXPECT_DOUBLE_EQ(world.truePoseAt(now_s - 0.6).x_mm, oldest.x_mm);
  EXPECT_GT(oldest.x_mm, 100.0);
  EXPECT_GT(world.truePoseAt(now_s - 0.45).x_mm, oldest.x_mm);

  // After a teleport, no looking back across it.
  world.setPose({1000, 500, 90});
  EXPECT_DOUBLE_EQ(world.truePoseAt(world.timeS() - 0.2).x_mm, 1000.0);
  driveFor(world, MotionCommand::velocity(200), 2);
  EXPECT_DOUBLE_EQ(world.truePoseAt(world.timeS() - 0.4).y_mm, 500.0);
}

TEST(SimPoseHistory, AskingDoesNotChangeTheRun) {
  SimWorld asked(bigRoom(), {0, 0, 0}, 7);
  SimWorld left_alone(bigRoom(), {0, 0, 0}, 7);
  for (int cycle = 0; cycle < 30; ++cycle) {
    for (SimWorld* world : {&asked, &left_alone}) {
      world->apply(MotionCommand::velocity(250));
      world->apply(MotionCommand::rotVelocity(cycle < 15 ? 30 : -30));
      world->advanceToNextStatus();
    }
    asked.truePoseAt(asked.timeS() - 0.123);
  }
  EXPECT_EQ(asked.stateHash(), left_alone.stateHash());
}

}  // namespace
}  // namespace speedy::world
