// The improved profile's search behaviours: the alignment looks all around (and turns towards the
// strip once it has seen it), the recovery pan is a full turn. A scripted robot turns on the spot
// and a scripted strip is seen in the bottom band only when the robot faces it.

#include <cmath>

#include <gtest/gtest.h>

#include "controller_test_support.hpp"
#include "speedy/controller/docking_constants.hpp"

namespace speedy::controller {
namespace {

using robot::CommandKind;
using testing::commandValue;
using testing::Harness;
using testing::hasEvent;

// Half the band's horizontal view: the strip is in the band within this many degrees of straight
// ahead, at x = -50 (left edge) .. 50 (right edge).
constexpr double kBandHalfViewDeg = 25.0;

// The yellow x the band shows when the strip lies along `strip_heading_deg` and the robot faces
// `robot_heading_deg`; kNotSeen outside the band.
int stripX(double robot_heading_deg, double strip_heading_deg) {
  const double strip_left_deg = robot::wrapDeg(strip_heading_deg - robot_heading_deg);
  if (std::abs(strip_left_deg) > kBandHalfViewDeg) return kNotSeen;
  return static_cast<int>(std::lround(-strip_left_deg * 50.0 / kBandHalfViewDeg));
}

void reachSearchYellow(Harness& h) {
  h.run(2);
  h.vision.see(Landmark::kGreen, 160, 100);
  h.cycle();
  h.vision.see(Landmark::kGreen, 160, 230);
  ASSERT_TRUE(h.runUntil(
      [](const CycleRecord& r) { return r.state == DockingState::kSearchYellow; }, 40));
}

// Rotates in SearchYellow with the strip along `strip_heading_deg` until the alignment ends
// (aligned or failed) or `max_cycles` pass; returns the last record's state.
DockingState searchForStrip(Harness& h, double strip_heading_deg, int max_cycles) {
  for (int i = 0; i < max_cycles; ++i) {
    h.vision.seeYellow(stripX(h.robot.pose().heading_deg, strip_heading_deg));
    const CycleRecord& record = h.cycle();
    if (record.state != DockingState::kSearchYellow) return record.state;
  }
  return h.last().state;
}

TEST(ImprovedSearchTest, AStripBehindTheListingsTurnIsFoundOnlyByTheFullTurn) {
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    Harness h(profile);
    reachSearchYellow(h);
    // Just out of view to the left: the clockwise search must turn about 300 degrees to meet it.
    const double strip_heading_deg = robot::wrapDeg(h.robot.pose().heading_deg + 35.0);
    const DockingState end = searchForStrip(h, strip_heading_deg, 400);
    if (profile == Profile::kSeed) {
      EXPECT_EQ(end, DockingState::kWander) << "the listing gives up after about 200 degrees";
      EXPECT_TRUE(hasEvent(h.last(), DockingEvent::kAlignmentFailed));
    } else {
      EXPECT_EQ(end, DockingState::kStopBeforeKeep);
      EXPECT_TRUE(hasEvent(h.last(), DockingEvent::kAligned));
      EXPECT_LT(std::abs(robot::wrapDeg(h.robot.pose().heading_deg - strip_heading_deg)), 12.0);
    }
  }
}

TEST(ImprovedSearchTest, ImprovedGivesUpTheAlignmentOnlyAfterMoreThanAFullTurn) {
  Harness h(Profile::kImproved);
  reachSearchYellow(h);
  h.vision.hide(Landmark::kYellow);
  double turned_deg = 0.0;
  double last_heading_deg = h.robot.pose().heading_deg;
  while (h.cycle().state == DockingState::kSearchYellow) {
    turned_deg += robot::wrapDeg(h.robot.pose().heading_deg - last_heading_deg);
    last_heading_deg = h.robot.pose().heading_deg;
    ASSERT_LT(h.records.size(), 1000u);
  }
  EXPECT_TRUE(hasEvent(h.last(), DockingEvent::kAlignmentFailed));
  EXPECT_LT(turned_deg, -360.0) << "clockwise, all the way round";
  EXPECT_GT(turned_deg, -460.0);
}

TEST(ImprovedSearchTest, ImprovedTurnsTowardsTheSideTheStripWasSeenOn) {
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    Harness h(profile);
    reachSearchYellow(h);
    // At the left edge of the band: the listing turns right (away from it) whatever it sees.
    h.vision.seeYellow(-45);
    const double heading_deg = h.robot.pose().heading_deg;
    const CycleRecord& record = h.cycle();
    const double asked_deg = robot::wrapDeg(commandValue(record.commands, CommandKind::kHeading).value() -
                                            heading_deg);
    if (profile == Profile::kSeed) {
      EXPECT_LT(asked_deg, 0.0);
    } else {
      EXPECT_GT(asked_deg, 0.0);
    }
  }
}

TEST(ImprovedSearchTest, AStripSeenOnTheLeftIsAlignedWithinAFewDegreesOfTurn) {
  Harness h(Profile::kImproved);
  reachSearchYellow(h);
  const double start_heading_deg = h.robot.pose().heading_deg;
  // 20 degrees to the left, in view: turning left meets it in about 2 s; turning right would take
  // most of a turn.
  const double strip_heading_deg = robot::wrapDeg(start_heading_deg + 20.0);
  ASSERT_EQ(searchForStrip(h, strip_heading_deg, 400), DockingState::kStopBeforeKeep);
  EXPECT_LT(h.records.size(), 60u);
  const double turned_deg = robot::wrapDeg(h.robot.pose().heading_deg - start_heading_deg);
  EXPECT_GT(turned_deg, 5.0);
  EXPECT_LT(turned_deg, 25.0);
}

TEST(ImprovedSearchTest, TheStripLostAgainKeepsTheLastDirection) {
  Harness h(Profile::kImproved);
  reachSearchYellow(h);
  h.vision.seeYellow(-45);
  h.cycle();
  h.vision.hide(Landmark::kYellow);  // a shadow: not seen, counts as x = 50, yet keep turning left
  for (int i = 0; i < 5; ++i) {
    const double heading_deg = h.robot.pose().heading_deg;
    const CycleRecord& record = h.cycle();
    ASSERT_EQ(record.state, DockingState::kSearchYellow);
    EXPECT_GT(robot::wrapDeg(commandValue(record.commands, CommandKind::kHeading).value() - heading_deg),
              0.0);
  }
}

}  // namespace
}  // namespace speedy::controller
