// The simulated base drives as the firmware commands it: distances, headings, ramps, watchdog.

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "sim_test_worlds.hpp"
#include "speedy/world/sim_world.hpp"

namespace speedy::world {
namespace {

using robot::MotionCommand;
using testing::bigRoom;
using testing::distanceMm;
using testing::driveFor;
using testing::exactConfig;

TEST(SimDrive, StraightAt200MmPerSecondCovers400MmIn2Seconds) {
  SimWorld world(bigRoom(), {0, 0, 30}, 1, exactConfig());
  // Reach speed first: the ramp takes 200 / 300 s.
  driveFor(world, MotionCommand::velocity(200), 10);
  ASSERT_NEAR(world.lastStatus().vel_mm_s, 200.0, 0.5);
  const robot::Pose2D start = world.truePose();
  driveFor(world, MotionCommand::velocity(200), 20);
  const robot::Pose2D end = world.truePose();
  EXPECT_NEAR(distanceMm(start, end), 400.0, 8.0);
  // Straight: the heading held and the path along it.
  EXPECT_NEAR(end.heading_deg, 30.0, 0.1);
  EXPECT_NEAR(std::atan2(end.y_mm - start.y_mm, end.x_mm - start.x_mm) * 180.0 / M_PI, 30.0, 0.2);
}

TEST(SimDrive, TurnsToAnAbsoluteHeadingWithinTheRotationalLimit) {
  SimWorld world(bigRoom(), {0, 0, 0}, 1, exactConfig());
  world.apply(MotionCommand::maxRotVelocity(40));
  double previous_deg = world.truePose().heading_deg;
  double fastest_deg_s = 0.0;
  for (int cycle = 0; cycle < 60; ++cycle) {
    world.apply(MotionCommand::heading(135));
    const robot::RobotStatus status = world.advanceToNextStatus();
    const double heading_deg = world.truePose().heading_deg;
    fastest_deg_s = std::max(fastest_deg_s, std::abs(heading_deg - previous_deg) / 0.1);
    fastest_deg_s = std::max(fastest_deg_s, std::abs(status.rot_vel_deg_s));
    previous_deg = heading_deg;
  }
  EXPECT_NEAR(world.truePose().heading_deg, 135.0, 2.0);
  EXPECT_NEAR(world.lastStatus().odometry.heading_deg, 135.0, 2.0);
  EXPECT_LE(fastest_deg_s, 40.0 + 0.05);
  EXPECT_GT(fastest_deg_s, 39.0);  // it did turn at the limit
  // Turning on the spot: the centre stays put.
  EXPECT_LT(distanceMm(world.truePose(), {0, 0, 0}), 1.0);
}

TEST(SimDrive, RespectsTheAccelerationRamps) {
  const robot::Pioneer1Params& params = robot::pioneer1();
  SimWorld world(bigRoom(), {-3000, 0, 0}, 1, exactConfig());
  double previous_mm_s = 0.0;
  double largest_step_mm_s = 0.0;
  for (int cycle = 0; cycle < 25; ++cycle) {
    const robot::RobotStatus status = driveFor(world, MotionCommand::velocity(400), 1);
    largest_step_mm_s = std::max(largest_step_mm_s, status.vel_mm_s - previous_mm_s);
    previous_mm_s = status.vel_mm_s;
  }
  EXPECT_NEAR(previous_mm_s, 400.0, 0.5);
  EXPECT_LE(largest_step_mm_s, params.trans_accel_mm_s2 * 0.1 + 0.5);
  EXPECT_GE(largest_step_mm_s, params.trans_accel_mm_s2 * 0.1 - 0.5);

  double largest_drop_mm_s = 0.0;
  for (int cycle = 0; cycle < 20; ++cycle) {
    const robot::RobotStatus status = driveFor(world, MotionCommand::velocity(0), 1);
    largest_drop_mm_s = std::max(largest_drop_mm_s, previous_mm_s - status.vel_mm_s);
    previous_mm_s = status.vel_mm_s;
  }
  EXPECT_NEAR(previous_mm_s, 0.0, 0.5);
  EXPECT_LE(largest_drop_mm_s, params.trans_decel_mm_s2 * 0.1 + 0.5);

  double previous_deg_s = 0.0;
  double largest_rot_step_deg_s = 0.0;
  for (int cycle = 0; cycle < 15; ++cycle) {
    const robot::RobotStatus status = driveFor(world, MotionCommand::rotVelocity(100), 1);
    largest_rot_step_deg_s =
        std::max(largest_rot_step_deg_s, status.rot_vel_deg_s - previous_deg_s);
    previous_deg_s = status.rot_vel_deg_s;
  }
  EXPECT_NEAR(previous_deg_s, 100.0, 0.1);
  EXPECT_LE(largest_rot_step_deg_s, params.rot_accel_deg_s2 * 0.1 + 0.1);
}

TEST(SimDrive, WatchdogStopsTheRobotAndTheNextCommandResumesTheSetpoint) {
  SimWorld world(bigRoom(), {-3000, 0, 0}, 1, exactConfig());
  world.apply(MotionCommand::velocity(200));
  // No further command: the robot runs 2 s, then the watchdog stops it (ramping down).
  for (int cycle = 0; cycle < 19; ++cycle) world.advanceToNextStatus();
  EXPECT_NEAR(world.lastStatus().vel_mm_s, 200.0, 0.5);
  for (int cycle = 0; cycle < 10; ++cycle) world.advanceToNextStatus();
  EXPECT_TRUE(world.firmware().watchdogTripped());
  EXPECT_NEAR(world.lastStatus().vel_mm_s, 0.0, 0.5);
  const robot::Pose2D stopped = world.truePose();
  for (int cycle = 0; cycle < 10; ++cycle) world.advanceToNextStatus();
  EXPECT_LT(distanceMm(stopped, world.truePose()), 0.5);
  EXPECT_FALSE(world.lastStatus().moving);

  // A keep-alive alone brings the held 200 mm/s back.
  world.apply(MotionCommand::pulse());
  for (int cycle = 0; cycle < 10; ++cycle) world.advanceToNextStatus();
  EXPECT_NEAR(world.lastStatus().vel_mm_s, 200.0, 0.5);
  EXPECT_FALSE(world.firmware().watchdogTripped());
}

TEST(SimDrive, ExactOdometryFollowsTheTruePose) {
  SimWorld world(bigRoom(), {500, -200, 45}, 1, exactConfig());
  for (int leg = 0; leg < 4; ++leg) {
    driveFor(world, MotionCommand::velocity(300), 20);
    driveFor(world, MotionCommand::deltaHeading(60), 1);
    driveFor(world, MotionCommand::pulse(), 30);
  }
  const robot::Pose2D truth = world.truePose();
  const robot::Pose2D odometry = world.lastStatus().odometry;
  EXPECT_LT(distanceMm(truth, odometry), 1.0);
  EXPECT_NEAR(robot::wrapDeg(truth.heading_deg - odometry.heading_deg), 0.0, 0.05);
}

TEST(SimDrive, NoisyOdometryDriftsModestly) {
  SimConfig config;  // noise on
  SimWorld world(bigRoom(), {-3000, 0, 0}, 7, config);
  driveFor(world, MotionCommand::velocity(300), 100);  // about 2.9 m
  const double error_mm = distanceMm(world.truePose(), world.lastStatus().odometry);
  EXPECT_GT(error_mm, 0.01);
  EXPECT_LT(error_mm, 60.0);
}

TEST(SimDrive, OdometryCanStartAtZeroLikeAFreshPioneer) {
  SimConfig config = exactConfig();
  config.odometry_from_start_pose = false;
  SimWorld world(bigRoom(), {1000, 1000, 90}, 1, config);
  driveFor(world, MotionCommand::velocity(200), 20);
  const robot::Pose2D odometry = world.lastStatus().odometry;
  // The robot drove along the map's +y; its odometry says +x.
  EXPECT_GT(odometry.x_mm, 200.0);
  EXPECT_NEAR(odometry.y_mm, 0.0, 0.5);
  EXPECT_NEAR(world.truePose().x_mm, 1000.0, 0.5);
  EXPECT_GT(world.truePose().y_mm, 1200.0);
}

TEST(SimDrive, SetPoseTeleportsAndStops) {
  SimWorld world(bigRoom(), {0, 0, 0}, 1, exactConfig());
  driveFor(world, MotionCommand::velocity(300), 10);
  world.setPose({-1000, 2000, -90});
  EXPECT_NEAR(world.truePose().x_mm, -1000, 1e-3);
  EXPECT_NEAR(world.truePose().heading_deg, -90, 1e-3);
  const robot::RobotStatus status = world.advanceToNextStatus();
  EXPECT_NEAR(status.vel_mm_s, 0.0, 1e-6);
  EXPECT_NEAR(status.odometry.heading_deg, -90.0, 1e-6);
  EXPECT_LT(distanceMm(world.truePose(), {-1000, 2000, 0}), 0.01);
}

TEST(SimDrive, KidnapMovesTheBodyButNotTheOdometry) {
  SimWorld world(bigRoom(), {0, 0, 0}, 1, exactConfig());
  driveFor(world, MotionCommand::velocity(300), 10);
  const robot::Pose2D odometry_before = world.lastStatus().odometry;
  const robot::Pose2D true_before = world.truePose();
  world.kidnap({-1000, 2000, -90});
  EXPECT_NEAR(world.truePose().x_mm, -1000, 1e-3);
  EXPECT_NEAR(world.truePose().y_mm, 2000, 1e-3);
  EXPECT_NEAR(world.truePose().heading_deg, -90, 1e-3);
  EXPECT_NEAR(world.truePoseAt(world.timeS() - 0.2).x_mm, -1000, 1e-3);  // no motion across it
  // Still driving at 300 mm/s on the firmware's setpoint: after one more cycle the odometry has
  // gone on from where it was (about 30 mm further along x), knowing nothing of the jump, while
  // the body drove from the new pose (along -y).
  const robot::RobotStatus status = driveFor(world, MotionCommand::velocity(300), 1);
  EXPECT_NEAR(status.odometry.y_mm, odometry_before.y_mm, 1.0);
  EXPECT_NEAR(status.odometry.heading_deg, odometry_before.heading_deg, 1.0);
  EXPECT_GT(status.odometry.x_mm, odometry_before.x_mm);
  EXPECT_LT(status.odometry.x_mm, odometry_before.x_mm + 60.0);
  EXPECT_GT(distanceMm(true_before, world.truePose()), 2000.0);
  EXPECT_LT(world.truePose().y_mm, 2000.0);
  EXPECT_NEAR(world.truePose().x_mm, -1000, 5.0);
}

TEST(SimDrive, RejectsABadConfiguration) {
  SimConfig config;
  config.physics_dt_s = 0.02;
  EXPECT_THROW(SimWorld(bigRoom(), {}, 1, config), std::invalid_argument);
  config.physics_dt_s = 0.003;  // does not divide 100 ms
  EXPECT_THROW(SimWorld(bigRoom(), {}, 1, config), std::invalid_argument);
  config = SimConfig{};
  config.sonar_rays_per_cone = 0;
  EXPECT_THROW(SimWorld(bigRoom(), {}, 1, config), std::invalid_argument);
  config = SimConfig{};
  config.physics_dt_s = 0.005;  // 200 Hz is fine
  SimWorld world(bigRoom(), {}, 1, config);
  world.advanceToNextStatus();
  EXPECT_NEAR(world.timeS(), 0.1, 1e-12);
}

// The robot realism factors at their largest: wheels 1 % larger than assumed (the body outruns
// the firmware's speed limits), a track 2 % narrower (it outturns them), turn slip and motor lag.
SimRealism strongRobotRealism() {
  SimRealism realism;
  realism.left_wheel_diameter_error = 0.01;
  realism.right_wheel_diameter_error = 0.008;
  realism.wheel_track_error = -0.02;
  realism.turn_slip_full_slide = 0.3;
  realism.motor_lag_s = 0.06;
  return realism;
}

// The free-flight shortcut integrates exactly what Box2D would: the same drive with every step a
// Box2D step ends in the same place, in open space and against a wall, with and without the
// robot realism factors (which change the free motion and the robot's top speed).
TEST(SimDrive, FreeFlightMatchesBox2dStepping) {
  for (const bool realistic : {false, true}) {
    for (const bool into_wall : {false, true}) {
      robot::Pose2D end[2];
      SimStats stats[2];
      for (const bool free_flight : {true, false}) {
        SimConfig config = exactConfig();
        config.free_flight = free_flight;
        if (realistic) config.realism = strongRobotRealism();
        SimWorld world(testing::walledRoom(-3000, -3000, 3000, 3000), {0, 0, 20}, 1, config);
        driveFor(world, MotionCommand::velocity(350), 20);
        driveFor(world, MotionCommand::deltaHeading(into_wall ? -20 : 90), 1);
        driveFor(world, MotionCommand::pulse(), into_wall ? 120 : 30);
        end[free_flight] = world.truePose();
        stats[free_flight] = world.stats();
      }
      EXPECT_LT(distanceMm(end[0], end[1]), into_wall ? 2.0 : 0.05)
          << "into wall " << into_wall << ", realistic " << realistic;
      EXPECT_NEAR(robot::wrapDeg(end[0].heading_deg - end[1].heading_deg), 0.0,
                  into_wall ? 0.5 : 0.01);
      EXPECT_EQ(stats[0].box2d_steps, stats[0].physics_steps);
      EXPECT_LT(stats[1].box2d_steps, stats[1].physics_steps / 2);
      if (into_wall) {
        EXPECT_GT(stats[1].box2d_steps, 0u);
        EXPECT_NEAR(end[1].x_mm, 3000 - 250, 20.0);  // up against the east wall
      }
    }
  }
}

// At the realistic robot's top speed close along a wall, driving and turning as fast as it can,
// the shortcut's path is Box2D stepping's.
TEST(SimDrive, FreeFlightHoldsAtTheRealisticTopSpeed) {
  robot::Pose2D end[2];
  SimStats stats[2];
  double nearest_wall_mm = 1e9;
  for (const bool free_flight : {true, false}) {
    SimConfig config = exactConfig();
    config.free_flight = free_flight;
    config.realism = strongRobotRealism();
    SimWorld world(testing::walledRoom(-3000, -3000, 3000, 3000), {-2000, -2680, 0}, 1, config);
    for (int cycle = 0; cycle < 80; ++cycle) {
      world.apply(MotionCommand::velocity(400));
      world.apply(MotionCommand::rotVelocity(cycle % 20 < 10 ? 100 : -100));
      world.advanceToNextStatus();
      nearest_wall_mm = std::min(nearest_wall_mm, world.truePose().y_mm + 3000.0);
    }
    end[free_flight] = world.truePose();
    stats[free_flight] = world.stats();
  }
  EXPECT_LT(distanceMm(end[0], end[1]), 0.05);
  EXPECT_NEAR(robot::wrapDeg(end[0].heading_deg - end[1].heading_deg), 0.0, 0.01);
  // The centre came within 330 mm of the wall; the body's corners swing out to 320 mm.
  EXPECT_LT(nearest_wall_mm, 330.0);
  EXPECT_LT(stats[1].box2d_steps, stats[1].physics_steps / 2);
}

TEST(SimRobotBase, RefusesAnUnacceptableCommandAndStops) {
  SimWorld world(bigRoom(), {-3000, 0, 0}, 1, exactConfig());
  SimRobotBase base(world);
  EXPECT_EQ(base.name(), "sim");
  for (int cycle = 0; cycle < 10; ++cycle) {
    base.send(MotionCommand::velocity(200));
    ASSERT_TRUE(base.nextStatus().ok);
  }
  EXPECT_NEAR(world.firmware().velocitySetpointMmS(), 200.0, 1e-9);
  base.send(MotionCommand::velocity(std::nan("")));
  EXPECT_EQ(world.firmware().velocitySetpointMmS(), 0.0);
  const robot::StatusUpdate update = base.nextStatus();
  ASSERT_TRUE(update.ok);
  EXPECT_NEAR(update.status.time_s, 1.1, 1e-9);
  EXPECT_EQ(update.status.cycle, 11u);
}

}  // namespace
}  // namespace speedy::world
