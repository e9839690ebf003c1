// The resolved desired motion turned into Pioneer commands, as ARIA's state reflector does.

#include "speedy/controller/command_reflector.hpp"

#include <vector>

#include <gtest/gtest.h>

namespace speedy::controller {
namespace {

using robot::MotionCommand;

robot::RobotStatus facing(double heading_deg) {
  robot::RobotStatus status;
  status.odometry.heading_deg = heading_deg;
  return status;
}

TEST(CommandReflectorTest, FirstCycleSetsTheLimitsThenVelAndHead) {
  CommandReflector reflector(400.0, 20.0);
  DesiredMotion desired;
  desired.setVel(100.0);
  desired.setDeltaHeading(12.4);
  const std::vector<MotionCommand> commands = reflector.reflect(desired, facing(30.0));
  const std::vector<MotionCommand> expected = {
      MotionCommand::maxVelocity(400.0), MotionCommand::velocity(100.0),
      MotionCommand::maxRotVelocity(20.0), MotionCommand::heading(42.0)};
  EXPECT_EQ(commands, expected);
  EXPECT_DOUBLE_EQ(reflector.commandedVelMmS(), 100.0);
  EXPECT_DOUBLE_EQ(reflector.commandedHeadingDeg(), 42.0);

  // Later cycles: VEL and the rotation command only.
  const std::vector<MotionCommand> next = reflector.reflect(desired, facing(35.0));
  const std::vector<MotionCommand> expected_next = {MotionCommand::velocity(100.0),
                                                    MotionCommand::heading(47.0)};
  EXPECT_EQ(next, expected_next);
}

TEST(CommandReflectorTest, ZeroDeltaHeadingStopsRotationWithRvelZero) {
  CommandReflector reflector(400.0, 20.0);
  DesiredMotion desired;
  desired.setVel(120.0);
  desired.setDeltaHeading(0.4);  // rounds to 0
  const std::vector<MotionCommand> commands = reflector.reflect(desired, facing(-75.0));
  EXPECT_EQ(commands.back(), MotionCommand::rotVelocity(0.0));
  EXPECT_DOUBLE_EQ(reflector.commandedHeadingDeg(), -75.0);
}

TEST(CommandReflectorTest, HeadingWrapsAroundTheBackOfTheCircle) {
  CommandReflector reflector(400.0, 20.0);
  DesiredMotion desired;
  desired.setDeltaHeading(10.0);
  const std::vector<MotionCommand> commands = reflector.reflect(desired, facing(175.0));
  EXPECT_EQ(commands.back(), MotionCommand::heading(-175.0));
}

TEST(CommandReflectorTest, UnsetChannelsRepeatTheLastCommands) {
  CommandReflector reflector(400.0, 20.0);
  DesiredMotion desired;
  desired.setVel(-60.0);
  desired.setRotVel(7.0);
  reflector.reflect(desired, facing(0.0));
  const std::vector<MotionCommand> commands = reflector.reflect(DesiredMotion{}, facing(3.0));
  const std::vector<MotionCommand> expected = {MotionCommand::velocity(-60.0),
                                               MotionCommand::rotVelocity(7.0)};
  EXPECT_EQ(commands, expected);
}

TEST(CommandReflectorTest, NothingEverDesiredSendsTheLimitsThenPulses) {
  CommandReflector reflector(400.0, 20.0);
  const std::vector<MotionCommand> first = reflector.reflect(DesiredMotion{}, facing(0.0));
  const std::vector<MotionCommand> expected = {MotionCommand::maxVelocity(400.0),
                                               MotionCommand::maxRotVelocity(20.0)};
  EXPECT_EQ(first, expected);
  EXPECT_EQ(reflector.reflect(DesiredMotion{}, facing(0.0)),
            std::vector<MotionCommand>{MotionCommand::pulse()});
}

TEST(CommandReflectorTest, VelIsClippedToTheLimits) {
  CommandReflector reflector(400.0, 20.0);
  DesiredMotion desired;
  desired.setVel(150.0);
  desired.setMaxVel(60.0);
  EXPECT_EQ(reflector.reflect(desired, facing(0.0))[1], MotionCommand::velocity(60.0));
  DesiredMotion backwards;
  backwards.setVel(-150.0);
  backwards.setMaxNegVel(-30.0);
  EXPECT_EQ(reflector.reflect(backwards, facing(0.0))[0], MotionCommand::velocity(-30.0));
  DesiredMotion too_fast;
  too_fast.setVel(900.0);
  EXPECT_EQ(reflector.reflect(too_fast, facing(0.0))[0], MotionCommand::velocity(400.0));
}

TEST(CommandReflectorTest, MaxRotVelChannelResendsSetrvWhenItChanges) {
  CommandReflector reflector(400.0, 20.0);
  DesiredMotion slow;
  slow.setMaxRotVel(5.0);
  reflector.reflect(slow, facing(0.0));
  EXPECT_EQ(reflector.reflect(DesiredMotion{}, facing(0.0)),
            std::vector<MotionCommand>{MotionCommand::maxRotVelocity(20.0)});
  DesiredMotion faster_than_allowed;
  faster_than_allowed.setMaxRotVel(90.0);
  EXPECT_EQ(reflector.reflect(faster_than_allowed, facing(0.0)),
            std::vector<MotionCommand>{MotionCommand::pulse()})
      << "the absolute maximum (20) caps the channel, and 20 was already sent";
}

}  // namespace
}  // namespace speedy::controller
