// The improved profile's guarantees: stale vision stops the robot, "docked" needs evidence, every
// phase is bounded and failed attempts are capped.

#include <cmath>

#include <gtest/gtest.h>

#include "controller_test_support.hpp"
#include "speedy/controller/docking_constants.hpp"
#include "speedy/robot/pioneer1.hpp"

namespace speedy::controller {
namespace {

using robot::CommandKind;
using testing::commandValue;
using testing::Harness;
using testing::hasEvent;

std::optional<double> vel(const CycleRecord& record) {
  return commandValue(record.commands, CommandKind::kVelocity);
}

void reachGoToGreen(Harness& h) {
  h.run(2);
  h.vision.see(Landmark::kGreen, 160, 100);
  h.cycle();
  ASSERT_EQ(h.last().state, DockingState::kGoToGreen);
}

// From GoToGreen's GO: the rectangle at the image bottom, the near cycles, the strip centred.
void reachKeepYellowFromGo(Harness& h) {
  h.vision.see(Landmark::kGreen, 160, 230);
  ASSERT_TRUE(
      h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kSearchYellow; }, 40));
  h.vision.seeYellow(0);
  ASSERT_TRUE(
      h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kKeepYellow; }, 10));
}

void reachKeepYellow(Harness& h) {
  reachGoToGreen(h);
  reachKeepYellowFromGo(h);
}

// Runs after the vision went stale at `stale_since_s` and checks that the commanded speed never
// rises, falls under the ramp's limit, and is 0 from the freshness limit on.
void expectSlowAndStop(Harness& h, double stale_since_s) {
  const ProfileSettings& settings = h.controller.settings();
  double previous_vel = std::abs(vel(h.last()).value_or(0.0));
  bool stopped = false;
  for (int i = 0; i < 30; ++i) {
    const CycleRecord& record = h.cycle();
    const double age_s = record.time_s - stale_since_s;
    const double commanded = std::abs(vel(record).value_or(0.0));
    EXPECT_LE(commanded, previous_vel + 1e-9) << "age " << age_s;
    if (age_s > settings.vision_slowdown_start_s + 1e-6) {
      const double fraction =
          (settings.vision_freshness_limit_s - age_s) /
          (settings.vision_freshness_limit_s - settings.vision_slowdown_start_s);
      EXPECT_LE(commanded, std::max(0.0, settings.stale_reference_vel_mm_s * fraction) + 0.5)
          << "age " << age_s;
    }
    if (age_s >= settings.vision_freshness_limit_s - 1e-6) {
      EXPECT_EQ(commanded, 0.0) << "age " << age_s;
      EXPECT_EQ(commandValue(record.commands, CommandKind::kRotVelocity), 0.0) << "age " << age_s;
      stopped = true;
    }
    previous_vel = commanded;
  }
  EXPECT_TRUE(stopped);
}

TEST(ImprovedBoundsTest, FrozenVisionSlowsAndStopsWithinTheFreshnessLimit) {
  Harness h(Profile::kImproved);
  reachGoToGreen(h);
  h.vision.see(Landmark::kGreen, 150, 120);
  h.cycle();
  h.vision.freeze();
  expectSlowAndStop(h, h.robot.nowS());
  EXPECT_FALSE(h.last().observation_fresh);
}

TEST(ImprovedBoundsTest, VanishedVisionSlowsAndStopsWhileWandering) {
  Harness h(Profile::kImproved);
  h.run(5);
  ASSERT_EQ(vel(h.last()), kImprovedWanderVelocity);
  h.vision.vanish();
  expectSlowAndStop(h, h.robot.nowS());
  EXPECT_EQ(h.last().state, DockingState::kWander);
}

TEST(ImprovedBoundsTest, VisionNeverAnsweringKeepsTheRobotStill) {
  struct SilentVision : VisionSource {
    Observation latest(Landmark) override { return Observation{}; }  // never a time stamp
    std::string name() const override { return "silent"; }
  } silent;
  DockingController controller;
  testing::ScriptedRobot robot;
  for (int i = 0; i < 20; ++i) {
    const robot::StatusUpdate update = robot.nextStatus();
    const CycleRecord record = controller.step(update.status, silent);
    EXPECT_EQ(commandValue(record.commands, CommandKind::kVelocity), 0.0);
    for (const robot::MotionCommand& command : record.commands) robot.send(command);
  }
}

TEST(ImprovedBoundsTest, FreshVisionAgainLetsTheRobotGoOn) {
  Harness h(Profile::kImproved);
  h.run(3);
  h.vision.vanish();
  h.run(10);
  ASSERT_EQ(vel(h.last()), 0.0);
  h.vision.reappear();
  EXPECT_EQ(vel(h.cycle()), kImprovedWanderVelocity);
  EXPECT_TRUE(h.last().observation_fresh);
}

TEST(ImprovedBoundsTest, DockedWhenTheStripLeftTheViewJustBeforeTheEndStops) {
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    Harness h(profile);
    reachKeepYellow(h);
    h.run(5);
    // The strip ends under the station: the bottom band loses it a few cycles before arrival.
    h.vision.hide(Landmark::kYellow);
    h.run(6);
    ASSERT_EQ(h.last().state, DockingState::kYellowLost);
    h.robot.left_stalled = h.robot.right_stalled = true;
    const CycleRecord& arrival = h.cycle();
    if (profile == Profile::kImproved) {
      EXPECT_TRUE(arrival.docked_declared);
      EXPECT_GT(vel(h.records[h.records.size() - 2]).value(), 0.0)
          << "still creeping forward while the strip is out of view";
    } else {
      EXPECT_FALSE(arrival.docked_declared) << "the listing checks the stall only in GO";
      EXPECT_EQ(vel(h.records[h.records.size() - 2]), 0.0) << "and stopped dead anyway";
    }
  }
}

TEST(ImprovedBoundsTest, StallLongAfterTheStripWasLastCentredIsNotTheDock) {
  ProfileSettings settings = settingsFor(Profile::kImproved);
  settings.dock_evidence_cycles = 5;
  Harness h(Profile::kImproved, settings);
  reachKeepYellow(h);
  h.vision.hide(Landmark::kYellow);
  h.run(8);
  h.robot.left_stalled = h.robot.right_stalled = true;
  const CycleRecord& stalled = h.cycle();
  EXPECT_FALSE(stalled.docked_declared);
  EXPECT_TRUE(hasEvent(stalled, DockingEvent::kStallNotDocked));
}

// Cycles to drive strip_gap_bridge_mm at the follower's speed, and a few for the firmware's ramp.
int bridgeCycles(const Harness& h) {
  const double cycle_s = robot::pioneer1().status_cycle_s;
  return static_cast<int>(
             std::ceil(h.controller.settings().strip_gap_bridge_mm / kKeepVelocity / cycle_s)) +
         5;
}

// The strip lost while following: the improved profile crosses a gap of strip_gap_bridge_mm at the
// follower's speed and heading, then slows to a stop as the listing; the seed profile slows at once.
TEST(ImprovedBoundsTest, AGapInTheStripIsCrossedAtTheFollowersSpeed) {
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    SCOPED_TRACE(toString(profile));
    Harness h(profile);
    reachKeepYellow(h);
    h.run(10);
    const double heading_deg = h.robot.pose().heading_deg;
    const robot::Pose2D lost_at = h.robot.pose();
    h.vision.hide(Landmark::kYellow);
    const double bridge_mm = h.controller.settings().strip_gap_bridge_mm;
    EXPECT_EQ(bridge_mm > 0.0, profile == Profile::kImproved);
    const double cycle_mm = kKeepVelocity * robot::pioneer1().status_cycle_s;
    double blind_mm = 0.0;
    for (int cycle = 0; cycle <= bridgeCycles(h); ++cycle) {
      const CycleRecord& record = h.cycle();
      ASSERT_EQ(record.state, DockingState::kYellowLost);
      if (vel(record) != kKeepVelocity) {
        // Past the bridge (at once for the seed profile): the listing's slowing down to a stop.
        EXPECT_LT(vel(record).value(), kKeepVelocity);
        break;
      }
      blind_mm = std::hypot(h.robot.pose().x_mm - lost_at.x_mm, h.robot.pose().y_mm - lost_at.y_mm);
    }
    EXPECT_NEAR(blind_mm, bridge_mm, 2 * cycle_mm);
    EXPECT_NEAR(h.robot.pose().heading_deg, heading_deg, 0.5);
    EXPECT_TRUE(h.runUntil(
        [](const CycleRecord& r) { return hasEvent(r, DockingEvent::kYellowLostForGood); },
        kYellowLost + 1));
  }
}

// One docking attempt that fails: reach the rectangle, align, follow, lose the strip for good.
void failOneAttempt(Harness& h) {
  h.vision.hide(Landmark::kYellow);
  h.vision.see(Landmark::kGreen, 160, 100);
  ASSERT_TRUE(
      h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kGoToGreen; }, 400));
  reachKeepYellowFromGo(h);
  h.vision.hide(Landmark::kYellow);
  h.vision.hide(Landmark::kGreen);
  ASSERT_TRUE(
      h.runUntil([](const CycleRecord& r) { return hasEvent(r, DockingEvent::kYellowLostForGood); },
                 kYellowLost + 1 + bridgeCycles(h)));
}

TEST(ImprovedBoundsTest, GivesUpAfterTheMaximumNumberOfFailedAttempts) {
  Harness h(Profile::kImproved);
  h.run(2);
  for (int attempt = 1; attempt <= kImprovedMaxRetries + 1; ++attempt) {
    failOneAttempt(h);
    if (attempt <= kImprovedMaxRetries) {
      ASSERT_EQ(h.last().retries, attempt);
      ASSERT_FALSE(h.controller.finished());
    }
  }
  const CycleRecord& last = h.last();
  EXPECT_TRUE(last.gave_up);
  EXPECT_TRUE(hasEvent(last, DockingEvent::kGaveUp));
  EXPECT_EQ(last.retries, kImprovedMaxRetries);
  EXPECT_EQ(last.state, DockingState::kGaveUp);
  EXPECT_EQ(last.outcome, ControllerOutcome::kGaveUp);
  EXPECT_TRUE(last.vision_finish);
  EXPECT_FALSE(last.detail.empty());
  const std::vector<robot::MotionCommand> stop = {robot::MotionCommand::velocity(0.0),
                                                  robot::MotionCommand::rotVelocity(0.0)};
  EXPECT_EQ(last.commands, stop);
  EXPECT_TRUE(h.controller.finished());
  EXPECT_TRUE(h.cycle().commands.empty());
}

TEST(ImprovedBoundsTest, LosingTheGreenWhileApproachingIsNotARetry) {
  Harness h(Profile::kImproved);
  h.run(2);
  for (int approach = 1; approach <= kImprovedMaxRetries + 5; ++approach) {
    h.vision.see(Landmark::kGreen, 160, 100);
    ASSERT_TRUE(
        h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kGoToGreen; }, 400))
        << "approach " << approach;
    h.vision.hide(Landmark::kGreen);
    ASSERT_TRUE(h.runUntil(
        [](const CycleRecord& r) { return hasEvent(r, DockingEvent::kGreenLostForGood); },
        kGreenLost + 1));
  }
  EXPECT_EQ(h.last().retries, 0);
  EXPECT_FALSE(h.controller.finished());
  EXPECT_EQ(h.last().green_reacquisitions, 0);
}

TEST(ImprovedBoundsTest, SeedNeverGivesUp) {
  Harness h(Profile::kSeed);
  h.run(2);
  for (int attempt = 1; attempt <= 8; ++attempt) {
    h.vision.see(Landmark::kGreen, 160, 100);
    h.cycle();
    h.vision.hide(Landmark::kGreen);
    h.run(kGreenLost);
  }
  EXPECT_EQ(h.last().retries, 8);
  EXPECT_FALSE(h.controller.finished());
}

TEST(ImprovedBoundsTest, SearchGivesUpAfterItsTimeLimit) {
  Harness h(Profile::kImproved);
  const double limit_s = h.controller.settings().search_timeout_s;
  ASSERT_DOUBLE_EQ(limit_s, kImprovedSearchTimeoutS);
  ASSERT_GT(limit_s, 600.0) << "longer than a batch trial: in trials the robot keeps looking";
  ASSERT_TRUE(h.runUntil([](const CycleRecord& r) { return r.gave_up; },
                         static_cast<int>(limit_s * kCyclesPerSecond) + 100));
  EXPECT_GT(h.last().time_s, limit_s);
  EXPECT_LT(h.last().time_s, limit_s + 0.25);
  EXPECT_TRUE(hasEvent(h.last(), DockingEvent::kPhaseTimeout));
}

TEST(ImprovedBoundsTest, TheSearchBoundCountsApproachesThatLostTheGreen) {
  ProfileSettings settings = settingsFor(Profile::kImproved);
  settings.search_timeout_s = 60.0;
  Harness h(Profile::kImproved, settings);
  // Seen for a moment every 10 s, lost each time: one search, not many.
  bool gave_up = false;
  for (int glimpse = 0; glimpse < 20 && !gave_up; ++glimpse) {
    h.vision.see(Landmark::kGreen, 160, 100);
    h.cycle();
    h.vision.hide(Landmark::kGreen);
    gave_up = h.runUntil([](const CycleRecord& r) { return r.gave_up; }, 99);
  }
  ASSERT_TRUE(gave_up);
  EXPECT_GT(h.last().time_s, 60.0);
  EXPECT_LT(h.last().time_s, 70.0);
  EXPECT_EQ(h.last().retries, 0);
}

TEST(ImprovedBoundsTest, AFailedAttemptStartsANewSearch) {
  ProfileSettings settings = settingsFor(Profile::kImproved);
  settings.search_timeout_s = 60.0;
  Harness h(Profile::kImproved, settings);
  h.run(500);  // 50 s of searching
  failOneAttempt(h);
  const double new_search_s = h.last().time_s;
  ASSERT_TRUE(h.runUntil([](const CycleRecord& r) { return r.gave_up; }, 1000));
  EXPECT_NEAR(h.last().time_s - new_search_s, 60.0, 0.5);
}

TEST(ImprovedBoundsTest, ApproachIsBoundedInTime) {
  Harness h(Profile::kImproved);
  reachGoToGreen(h);
  const double entered_s = h.last().time_s;
  // The rectangle stays far away (say the robot is pushing against something).
  ASSERT_TRUE(h.runUntil(
      [](const CycleRecord& r) { return hasEvent(r, DockingEvent::kPhaseTimeout); }, 700));
  EXPECT_NEAR(h.last().time_s - entered_s, h.controller.settings().approach_timeout_s, 0.15);
  EXPECT_EQ(h.last().state, DockingState::kWander);
  EXPECT_EQ(h.last().retries, 0) << "an approach that failed is part of the search";
  h.vision.hide(Landmark::kGreen);
  EXPECT_EQ(h.cycle().state, DockingState::kPanRotation);
}

TEST(ImprovedBoundsTest, FollowingIsBoundedInTime) {
  Harness h(Profile::kImproved);
  reachKeepYellow(h);
  const double entered_s = h.last().time_s;
  h.robot.left_stalled = true;  // rubbing a guide rail: never both stalled
  ASSERT_TRUE(h.runUntil(
      [](const CycleRecord& r) { return hasEvent(r, DockingEvent::kPhaseTimeout); }, 700));
  EXPECT_NEAR(h.last().time_s - entered_s, h.controller.settings().follow_timeout_s, 0.15);
  EXPECT_EQ(h.last().state, DockingState::kWander);
}

}  // namespace
}  // namespace speedy::controller
