// Each quirk of the original listing shows in the `seed` profile and is absent in `improved`
// (profiles.hpp has the table).

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "controller_test_support.hpp"
#include "speedy/controller/docking_constants.hpp"

namespace speedy::controller {
namespace {

using robot::CommandKind;
using testing::commandValue;
using testing::Harness;
using testing::hasEvent;

void reachGoToGreen(Harness& h) {
  h.run(2);
  h.vision.see(Landmark::kGreen, 160, 100);
  h.cycle();
  ASSERT_EQ(h.last().state, DockingState::kGoToGreen);
}

void reachSearchYellow(Harness& h) {
  reachGoToGreen(h);
  h.vision.see(Landmark::kGreen, 160, 230);
  ASSERT_TRUE(
      h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kSearchYellow; }, 40));
}

void reachKeepYellow(Harness& h) {
  reachSearchYellow(h);
  h.vision.seeYellow(0);
  ASSERT_TRUE(
      h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kKeepYellow; }, 10));
}

std::optional<double> vel(const CycleRecord& record) {
  return commandValue(record.commands, CommandKind::kVelocity);
}

// Quirk 1: (lost_counter / 20) * 100 in integers is 0 at once.
TEST(ProfileQuirksTest, LostGreenSpeedDropsToZeroAtOnceInSeedGraduallyInImproved) {
  Harness seed(Profile::kSeed);
  Harness improved(Profile::kImproved);
  reachGoToGreen(seed);
  reachGoToGreen(improved);
  seed.vision.hide(Landmark::kGreen);
  improved.vision.hide(Landmark::kGreen);
  for (int lost_cycle = 1; lost_cycle < kGreenLost; ++lost_cycle) {
    EXPECT_EQ(vel(seed.cycle()), 0.0) << "seed, lost cycle " << lost_cycle;
    EXPECT_EQ(vel(improved.cycle()), std::round((kGreenLost - lost_cycle) * 100.0 / kGreenLost))
        << "improved, lost cycle " << lost_cycle;
  }
}

TEST(ProfileQuirksTest, LostYellowSpeedDropsToZeroAtOnceInSeedGraduallyInImproved) {
  Harness seed(Profile::kSeed);
  // The slowing down from the first lost cycle on (the gap bridge is improved_bounds_test's).
  ProfileSettings no_gap_bridge = settingsFor(Profile::kImproved);
  no_gap_bridge.strip_gap_bridge_mm = 0.0;
  Harness improved(Profile::kImproved, no_gap_bridge);
  reachKeepYellow(seed);
  reachKeepYellow(improved);
  seed.vision.hide(Landmark::kYellow);
  improved.vision.hide(Landmark::kYellow);
  EXPECT_EQ(vel(seed.cycle()), 0.0);
  EXPECT_EQ(vel(improved.cycle()), 76.0);  // 19 * 80 / 20
  EXPECT_EQ(vel(seed.cycle()), 0.0);
  EXPECT_EQ(vel(improved.cycle()), 72.0);
}

// Quirk 2: LOST_TEMP falls through into NEAR: 30 re-acquisitions start the alignment far away.
TEST(ProfileQuirksTest, ReacquisitionsFallThroughIntoNearOnlyInSeed) {
  Harness seed(Profile::kSeed);
  Harness improved(Profile::kImproved);
  reachGoToGreen(seed);
  reachGoToGreen(improved);
  for (int flicker = 1; flicker <= kNearStop; ++flicker) {
    for (Harness* h : {&seed, &improved}) {
      h->vision.hide(Landmark::kGreen);
      h->cycle();
      h->vision.see(Landmark::kGreen, 160, 100);  // far away: y well below 220
      h->cycle();
    }
    if (flicker == 1) {
      EXPECT_TRUE(hasEvent(seed.last(), DockingEvent::kNearFallThrough));
      EXPECT_EQ(vel(seed.last()), kNearVelocity) << "NEAR overrides the GO command";
      EXPECT_FALSE(hasEvent(improved.last(), DockingEvent::kNearFallThrough));
      EXPECT_EQ(vel(improved.last()), kGoVelocity);
    }
  }
  EXPECT_EQ(seed.last().state, DockingState::kSearchYellow)
      << "seed aligns although the green centroid never came near the image bottom";
  EXPECT_EQ(improved.last().state, DockingState::kGoToGreen);
  EXPECT_EQ(improved.last().green_reacquisitions, kNearStop);
}

// Quirk 3: the text's recovery pan after losing the green landmark is missing from the code.
TEST(ProfileQuirksTest, PanAfterLosingGreenOnlyInImproved) {
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    Harness h(profile);
    reachGoToGreen(h);
    h.vision.hide(Landmark::kGreen);
    h.run(kGreenLost);
    ASSERT_TRUE(hasEvent(h.last(), DockingEvent::kGreenLostForGood));
    const CycleRecord& next = h.cycle();
    if (profile == Profile::kSeed) {
      EXPECT_EQ(next.state, DockingState::kWander);
      EXPECT_EQ(vel(next), kWanderVelocity);
    } else {
      EXPECT_EQ(next.state, DockingState::kPanRotation);
      EXPECT_EQ(vel(next), 0.0);
    }
  }
}

// Quirk 4: a stall against anything while following the strip is taken for the dock.
TEST(ProfileQuirksTest, StallAgainstAWallWhileFollowingIsDockedOnlyInSeed) {
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    Harness h(profile);
    reachKeepYellow(h);
    // The strip drifts off-centre (the robot is leaving it) and the robot runs into a wall.
    h.vision.seeYellow(35);
    h.run(25);
    h.robot.left_stalled = h.robot.right_stalled = true;
    const CycleRecord& stalled = h.cycle();
    if (profile == Profile::kSeed) {
      EXPECT_TRUE(stalled.docked_declared);
      EXPECT_EQ(h.controller.outcome(), ControllerOutcome::kDocked);
      continue;
    }
    EXPECT_FALSE(stalled.docked_declared);
    EXPECT_TRUE(hasEvent(stalled, DockingEvent::kStallNotDocked));
    EXPECT_EQ(stalled.state, DockingState::kWander);
    EXPECT_EQ(stalled.retries, 1);
    EXPECT_FALSE(h.controller.finished());
    // The search switches StallRecover back on, which backs the robot off the wall.
    h.cycle();
    const CycleRecord& recovering = h.cycle();
    EXPECT_EQ(recovering.recoveries, 1);
    EXPECT_EQ(vel(recovering), -150.0);
  }
}

// Quirk 5: observations carry no age: a frozen vision looks like a landmark that stays put.
TEST(ProfileQuirksTest, FrozenVisionKeepsTheSeedDrivingAndStopsTheImproved) {
  Harness seed(Profile::kSeed);
  Harness improved(Profile::kImproved);
  reachGoToGreen(seed);
  reachGoToGreen(improved);
  seed.vision.see(Landmark::kGreen, 100, 150);
  improved.vision.see(Landmark::kGreen, 100, 150);
  seed.vision.freeze();
  improved.vision.freeze();
  for (int i = 0; i < 50; ++i) {
    seed.cycle();
    improved.cycle();
  }
  EXPECT_GT(seed.last().observation_age_s, 4.9);
  EXPECT_EQ(seed.last().state, DockingState::kGoToGreen);
  EXPECT_EQ(vel(seed.last()), kGoVelocity) << "seed still steers at a landmark 5 s old";
  EXPECT_NE(improved.last().state, DockingState::kGoToGreen);
  EXPECT_EQ(vel(improved.last()), 0.0);
}

// Found in the listing: an action's state survives to its next visit.
TEST(ProfileQuirksTest, SecondAlignmentSkipsTheRotationOnlyInSeed) {
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    Harness h(profile);
    reachKeepYellow(h);
    // Lose the strip for good, pan, find the green again and come back to the alignment.
    h.vision.hide(Landmark::kYellow);
    h.vision.hide(Landmark::kGreen);
    // The improved profile first crosses what might be a gap in the strip (80 mm/s for 300 mm).
    ASSERT_TRUE(
        h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kPanRotation; },
                   kYellowLost + 3 + 50));
    h.vision.see(Landmark::kGreen, 160, 230);
    ASSERT_TRUE(h.runUntil(
        [](const CycleRecord& r) {
          return r.state == DockingState::kSearchYellow || r.state == DockingState::kStopBeforeKeep;
        },
        60));
    // The strip is nowhere to be seen this time.
    bool aligned = hasEvent(h.last(), DockingEvent::kAligned);
    bool followed = false;
    for (int i = 0; i < kStopDuration; ++i) {
      aligned = aligned || hasEvent(h.cycle(), DockingEvent::kAligned);
      followed = followed || hasEvent(h.last(), DockingEvent::kFollowStarted);
    }
    EXPECT_FALSE(aligned);
    if (profile == Profile::kSeed) {
      EXPECT_TRUE(followed)
          << "seed follows a strip it never saw: SearchYellow stayed in STOP_BEFORE_KEEP";
    } else {
      EXPECT_FALSE(followed);
      EXPECT_EQ(h.last().state, DockingState::kSearchYellow);
    }
  }
}

TEST(ProfileQuirksTest, ReturnToTheApproachAfterLosingGreenStartsWithANearCycleOnlyInSeed) {
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    Harness h(profile);
    reachGoToGreen(h);
    h.vision.hide(Landmark::kGreen);
    h.run(kGreenLost + 100);  // lost for good, then (improved) the pan and some wandering
    h.vision.see(Landmark::kGreen, 160, 100);
    const CycleRecord& back = h.cycle();
    ASSERT_EQ(back.state, DockingState::kGoToGreen);
    if (profile == Profile::kSeed) {
      EXPECT_TRUE(hasEvent(back, DockingEvent::kNearFallThrough))
          << "GoToGreen was left in LOST_TEMP";
      EXPECT_EQ(vel(back), kNearVelocity);
    } else {
      EXPECT_FALSE(hasEvent(back, DockingEvent::kNearFallThrough));
      EXPECT_EQ(vel(back), kGoVelocity);
    }
  }
}

// Found in the listing: one reply buffer for both landmarks.
TEST(ProfileQuirksTest, AlignmentReadsTheGreenReplyAsYellowOnlyInSeed) {
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    Harness h(profile);
    reachGoToGreen(h);
    // Near the rectangle with its centroid at the left edge of the image: x = 10.
    h.vision.see(Landmark::kGreen, 10, 230);
    ASSERT_TRUE(h.runUntil(
        [](const CycleRecord& r) {
          return r.state == DockingState::kSearchYellow || r.state == DockingState::kStopBeforeKeep;
        },
        40));
    const CycleRecord& handover = h.last();
    ASSERT_FALSE(handover.observations.empty());
    const ObservationUse& search_read = handover.observations.back();
    EXPECT_EQ(search_read.asked_for, Landmark::kYellow);
    if (profile == Profile::kSeed) {
      EXPECT_EQ(search_read.reading_of, Landmark::kGreen);
      EXPECT_EQ(handover.state, DockingState::kStopBeforeKeep)
          << "green x = 10 taken for the strip within the tolerance";
    } else {
      EXPECT_EQ(search_read.reading_of, Landmark::kYellow);
      EXPECT_EQ(handover.state, DockingState::kSearchYellow);
    }
  }
}

// The listing's C arithmetic: truncated steering, and y == 220 commands nothing.
TEST(ProfileQuirksTest, IntegerSteeringAndTheY220GapOnlyInSeed) {
  Harness seed(Profile::kSeed);
  Harness improved(Profile::kImproved);
  reachGoToGreen(seed);
  reachGoToGreen(improved);
  seed.vision.see(Landmark::kGreen, 178, 100);
  improved.vision.see(Landmark::kGreen, 178, 100);
  const double heading_deg = seed.robot.pose().heading_deg;
  ASSERT_DOUBLE_EQ(heading_deg, improved.robot.pose().heading_deg);
  // (160 - 178) / 10: -1 in integers, -1.8 exactly.
  EXPECT_EQ(commandValue(seed.cycle().commands, CommandKind::kHeading),
            std::round(heading_deg - 1.0));
  EXPECT_EQ(commandValue(improved.cycle().commands, CommandKind::kHeading),
            std::round(heading_deg - 1.8));

  seed.vision.see(Landmark::kGreen, 160, kYThreshold);
  improved.vision.see(Landmark::kGreen, 160, kYThreshold);
  const CycleRecord& seed_gap = seed.cycle();
  EXPECT_FALSE(seed_gap.resolved.vel().isSet()) << "neither y > 220 nor y < 220";
  EXPECT_EQ(vel(seed_gap), kGoVelocity) << "ARIA keeps the last command";
  const CycleRecord& improved_go = improved.cycle();
  EXPECT_TRUE(improved_go.resolved.vel().isSet());
  EXPECT_EQ(commandValue(improved_go.commands, CommandKind::kRotVelocity), 0.0);
}

TEST(ProfileTest, ParsesEveryNameAndRejectsOthersClearly) {
  EXPECT_EQ(parseProfile("seed"), Profile::kSeed);
  EXPECT_EQ(parseProfile("improved"), Profile::kImproved);
  EXPECT_EQ(parseProfile("navigate"), Profile::kNavigate);
  EXPECT_EQ(toString(Profile::kSeed), "seed");
  EXPECT_EQ(toString(Profile::kImproved), "improved");
  try {
    parseProfile("fast");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(),
                 "unknown controller profile 'fast' (expected 'seed', 'improved' or 'navigate')");
  }
  EXPECT_EQ(ControllerConfig{}.profile, Profile::kImproved) << "improved is the default";
}

// Setting 17: the approach and the strip following drive at the settings' speeds, and the
// lost-landmark slowing down starts from them.
TEST(ProfileTest, TheApproachAndTheFollowingDriveAtTheSettingsSpeeds) {
  ProfileSettings faster = settingsFor(Profile::kImproved);
  faster.approach_vel_mm_s = 200;
  faster.follow_vel_mm_s = 160;
  faster.strip_gap_bridge_mm = 0.0;
  Harness h(Profile::kImproved, faster);
  reachGoToGreen(h);
  EXPECT_EQ(vel(h.cycle()), 200.0);
  h.vision.hide(Landmark::kGreen);
  EXPECT_EQ(vel(h.cycle()), 190.0);  // 19 * 200 / 20
  reachKeepYellow(h);                // the green seen again, approached, the strip aligned to
  EXPECT_EQ(vel(h.cycle()), 160.0);
  h.vision.hide(Landmark::kYellow);
  EXPECT_EQ(vel(h.cycle()), 152.0);  // 19 * 160 / 20
  const ProfileSettings improved = settingsFor(Profile::kImproved);
  EXPECT_EQ(improved.approach_vel_mm_s, kGoVelocity);
  EXPECT_EQ(improved.follow_vel_mm_s, kKeepVelocity);
}

TEST(ProfileTest, SeedSettingsAreTheListingsAndImprovedFixesEachQuirk) {
  const ProfileSettings seed = settingsFor(Profile::kSeed);
  const ProfileSettings improved = settingsFor(Profile::kImproved);
  EXPECT_TRUE(seed.integer_lost_speed);
  EXPECT_FALSE(improved.integer_lost_speed);
  EXPECT_TRUE(seed.lost_falls_through_to_near);
  EXPECT_FALSE(improved.lost_falls_through_to_near);
  EXPECT_FALSE(seed.pan_after_green_lost);
  EXPECT_TRUE(improved.pan_after_green_lost);
  EXPECT_FALSE(seed.dock_needs_yellow_evidence);
  EXPECT_TRUE(improved.dock_needs_yellow_evidence);
  EXPECT_FALSE(std::isfinite(seed.vision_freshness_limit_s));
  EXPECT_DOUBLE_EQ(improved.vision_freshness_limit_s, 0.5);
  EXPECT_FALSE(seed.max_retries.has_value());
  EXPECT_EQ(improved.max_retries, kImprovedMaxRetries);
  EXPECT_DOUBLE_EQ(seed.max_rot_vel_deg_s, 20.0);
  EXPECT_DOUBLE_EQ(improved.max_rot_vel_deg_s, 20.0);
}

}  // namespace
}  // namespace speedy::controller
