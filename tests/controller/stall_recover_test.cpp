// ARIA's StallRecover: when it acts, the step sequence, the turn side, early stops.

#include "speedy/controller/stall_recover.hpp"

#include <cmath>
#include <optional>

#include <gtest/gtest.h>

#include "speedy/controller/sonar_view.hpp"

namespace speedy::controller {
namespace {

class StallRecoverTest : public ::testing::Test {
 protected:
  // Fires once at `time_s`, with the absolute heading accounted for as the resolver does.
  std::optional<DesiredMotion> fire(double time_s, const DesiredMotion& current = {}) {
    status.time_s = time_s;
    std::optional<DesiredMotion> desired = recover.fire(current, CycleContext{status, params, {}});
    if (desired) desired->accountForRobotHeading(status.odometry.heading_deg);
    return desired;
  }
  // Runs the step in progress to its end (stall released); returns how many cycles it desired
  // something.
  int finishStep(double& time_s) {
    status.left_stalled = status.right_stalled = false;
    int active = 0;
    while (recover.recovering()) {
      time_s += 0.1;
      const std::optional<DesiredMotion> desired = fire(time_s);
      if (desired && desired->isAnythingDesired()) ++active;
    }
    return active;
  }

  robot::RobotStatus status;
  robot::Pioneer1Params params = robot::pioneer1();
  StallRecover recover;
};

TEST_F(StallRecoverTest, DoesNothingWithoutAStall) {
  EXPECT_FALSE(fire(1.0).has_value());
  EXPECT_FALSE(recover.recovering());
  EXPECT_EQ(recover.stepsStarted(), 0);
}

TEST_F(StallRecoverTest, FirstStallBacksUpAndTurnsTowardsTheFreerSide) {
  status.left_stalled = status.right_stalled = true;
  status.odometry.heading_deg = 10.0;
  // Something close on the right (the -90 sonar), nothing on the left: turn left.
  status.sonar_range_mm[6] = 300.0;
  const std::optional<DesiredMotion> desired = fire(100.0);
  ASSERT_TRUE(desired.has_value());
  EXPECT_EQ(recover.sequencePosition(), 0);
  EXPECT_EQ(recover.currentMove(), StallRecover::kBack | StallRecover::kTurn);
  EXPECT_DOUBLE_EQ(desired->vel().value(), -150.0);
  EXPECT_NEAR(desired->deltaHeading().value(), 45.0, 1e-9);
  EXPECT_EQ(recover.stepsStarted(), 1);
}

TEST_F(StallRecoverTest, OneSideStalledTurnsAwayAsAriaDoes) {
  status.left_stalled = true;
  status.sonar_range_mm[0] = 300.0;  // the left is closer, but the stalled side decides
  const std::optional<DesiredMotion> left_stall = fire(100.0);
  ASSERT_TRUE(left_stall.has_value());
  EXPECT_NEAR(left_stall->deltaHeading().value(), -45.0, 1e-9);

  StallRecover other;
  robot::RobotStatus right_status;
  right_status.right_stalled = true;
  right_status.time_s = 100.0;
  std::optional<DesiredMotion> right_stall =
      other.fire(DesiredMotion{}, CycleContext{right_status, params, {}});
  ASSERT_TRUE(right_stall.has_value());
  right_stall->accountForRobotHeading(0.0);
  EXPECT_NEAR(right_stall->deltaHeading().value(), 45.0, 1e-9);
}

TEST_F(StallRecoverTest, AStepRunsFiftyCyclesEvenAfterTheStallClears) {
  status.left_stalled = status.right_stalled = true;
  double time_s = 100.0;
  ASSERT_TRUE(fire(time_s).has_value());
  // The robot does not turn in this test, so the turn never completes: the 50 cycles run out.
  const int more_cycles = finishStep(time_s);
  EXPECT_EQ(more_cycles, 49);  // 50 desiring cycles in all, the 51st ends the step
  EXPECT_FALSE(recover.recovering());
  EXPECT_FALSE(fire(time_s + 0.1).has_value()) << "no stall, no new step";
}

TEST_F(StallRecoverTest, QuickRestallsWalkTheTenStepSequenceThenWrap) {
  double time_s = 100.0;
  for (int step = 0; step < 12; ++step) {
    status.left_stalled = status.right_stalled = true;
    ASSERT_TRUE(fire(time_s).has_value());
    EXPECT_EQ(recover.sequencePosition(), step % 10);
    EXPECT_EQ(recover.currentMove(), StallRecover::kSequence[static_cast<std::size_t>(step % 10)]);
    finishStep(time_s);
    time_s += 0.1;
  }
  EXPECT_EQ(recover.stepsStarted(), 12);
}

TEST_F(StallRecoverTest, AStallMoreThanFiveSecondsLaterRestartsTheSequence) {
  double time_s = 100.0;
  status.left_stalled = status.right_stalled = true;
  fire(time_s);
  finishStep(time_s);
  status.left_stalled = status.right_stalled = true;
  time_s += 2.0;
  fire(time_s);
  EXPECT_EQ(recover.sequencePosition(), 1);
  finishStep(time_s);
  status.left_stalled = status.right_stalled = true;
  time_s = std::floor(time_s) + 7.0;  // 6 whole seconds after the last cycle of the step
  fire(time_s);
  EXPECT_EQ(recover.sequencePosition(), 0);
}

TEST_F(StallRecoverTest, SequenceStepsMoveAsNamed) {
  double time_s = 100.0;
  // Step 2 is "back": -150 mm/s and no rotation.
  for (int step = 0; step < 3; ++step) {
    status.left_stalled = status.right_stalled = true;
    fire(time_s);
    if (step < 2) finishStep(time_s);
  }
  ASSERT_EQ(recover.currentMove(), StallRecover::kBack);
  status.left_stalled = status.right_stalled = false;
  std::optional<DesiredMotion> back = fire(time_s + 0.1);
  ASSERT_TRUE(back.has_value());
  EXPECT_DOUBLE_EQ(back->vel().value(), -150.0);
  EXPECT_TRUE(back->rotVel().isSet());
  EXPECT_DOUBLE_EQ(back->rotVel().value(), 0.0);
  finishStep(time_s);
  // Step 3 is "forward": +150 mm/s.
  status.left_stalled = status.right_stalled = true;
  std::optional<DesiredMotion> forward = fire(time_s + 0.1);
  ASSERT_TRUE(forward.has_value());
  EXPECT_EQ(recover.currentMove(), StallRecover::kForward);
  EXPECT_DOUBLE_EQ(forward->vel().value(), 150.0);
  finishStep(time_s);
  // Step 4 is "turn left": vel 0, +45 degrees.
  status.left_stalled = status.right_stalled = true;
  std::optional<DesiredMotion> turn_left = fire(time_s + 0.1);
  ASSERT_TRUE(turn_left.has_value());
  EXPECT_EQ(recover.currentMove(), StallRecover::kTurnLeft);
  EXPECT_DOUBLE_EQ(turn_left->vel().value(), 0.0);
  EXPECT_NEAR(turn_left->deltaHeading().value(), 45.0, 1e-9);
}

TEST_F(StallRecoverTest, TurnEndsWithinThreeDegreesOfItsHeading) {
  status.left_stalled = status.right_stalled = true;
  status.sonar_range_mm[6] = 300.0;  // turn left, to +45
  fire(100.0);
  status.left_stalled = status.right_stalled = false;
  status.odometry.heading_deg = 43.0;
  std::optional<DesiredMotion> desired = fire(100.1);
  ASSERT_TRUE(desired.has_value());
  EXPECT_TRUE(desired->rotVel().isSet()) << "within 3 degrees: rot vel 0 instead of the heading";
  EXPECT_DOUBLE_EQ(desired->vel().value(), -150.0) << "still backing";
}

TEST_F(StallRecoverTest, ForwardMoveStopsEarlyForAnObstacleInTheSecondHalf) {
  double time_s = 100.0;
  for (int step = 0; step < 4; ++step) {  // reach step 3, "forward"
    status.left_stalled = status.right_stalled = true;
    fire(time_s);
    if (step < 3) finishStep(time_s);
  }
  ASSERT_EQ(recover.currentMove(), StallRecover::kForward);
  status.left_stalled = status.right_stalled = false;
  // Front sonar: 130 mm mount + 300 mm range = 430 from the centre, 210 beyond the radius.
  status.sonar_range_mm[3] = 300.0;
  int forward_cycles = 0;
  while (recover.recovering()) {
    time_s += 0.1;
    const std::optional<DesiredMotion> desired = fire(time_s);
    if (desired && desired->vel().isSet() && desired->vel().value() > 0.0) ++forward_cycles;
  }
  EXPECT_EQ(forward_cycles, 24) << "first half (counts 50..26 after the first) only";
}

TEST_F(StallRecoverTest, YieldsToAHigherPriorityAtFullStrength) {
  status.left_stalled = status.right_stalled = true;
  fire(100.0);
  ASSERT_TRUE(recover.recovering());
  DesiredMotion higher;
  higher.setVel(0.0, 1.0);
  EXPECT_FALSE(fire(100.1, higher).has_value());
  EXPECT_FALSE(recover.recovering());
}

TEST(SonarViewTest, ReadingsAreMeasuredFromTheRobotCentreInsideTheSector) {
  robot::RobotStatus status;
  const robot::Pioneer1Params params = robot::pioneer1();
  status.sonar_range_mm[3] = 500.0;  // front: (630, 0)
  status.sonar_range_mm[6] = 150.0;  // right side: (100, -250): bearing -68 degrees
  const PolarReading front = closestSonarReading(status, params, -10.0, 10.0);
  EXPECT_TRUE(front.found);
  EXPECT_NEAR(front.range_mm, 630.0, 1e-9);
  const PolarReading wide = closestSonarReading(status, params, -70.0, 70.0);
  EXPECT_NEAR(wide.range_mm, std::hypot(100.0, 250.0), 1e-9);
  EXPECT_LT(wide.bearing_deg, 0.0);
  const PolarReading rear = closestSonarReading(status, params, 120.0, -120.0);
  EXPECT_FALSE(rear.found);
  EXPECT_DOUBLE_EQ(rear.range_mm, params.sonar_max_range_mm);
  status.sonar_range_mm[3] = 5000.0;  // at the maximum: ignored
  EXPECT_FALSE(closestSonarReading(status, params, -10.0, 10.0).found);
}

TEST(SonarViewTest, AngleBetweenSweepsCounterClockwise) {
  EXPECT_TRUE(angleBetween(0.0, -70.0, 70.0));
  EXPECT_FALSE(angleBetween(90.0, -70.0, 70.0));
  EXPECT_TRUE(angleBetween(180.0, 120.0, -120.0));
  EXPECT_FALSE(angleBetween(0.0, 120.0, -120.0));
  EXPECT_FALSE(angleBetween(70.0, -70.0, 70.0)) << "bounds excluded";
}

}  // namespace
}  // namespace speedy::controller
