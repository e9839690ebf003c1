// The improved profile's search behaviours: the alignment looks all around (and turns towards the
// strip once it has seen it), the recovery pan is a full turn, the wander turns away after an
// avoidance and ignores green where approaches keep losing it. A scripted robot turns on the spot
// and drives; scripted landmarks are seen only when the robot faces them.

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include <gtest/gtest.h>

#include "controller_test_support.hpp"
#include "speedy/controller/docking_constants.hpp"
#include "speedy/controller/vision/landmark_detector.hpp"

namespace speedy::controller {
namespace {

using robot::CommandKind;
using testing::commandValue;
using testing::fired;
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
  ASSERT_TRUE(
      h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kSearchYellow; }, 40));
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
    const double asked_deg =
        robot::wrapDeg(commandValue(record.commands, CommandKind::kHeading).value() - heading_deg);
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

TEST(ImprovedSearchTest, AStripSeenOnlyAtTheBandsSidesIsAlignedBetweenThem) {
  // A gap in the tape where the band looks from the rectangle: the band's centre sees floor in the
  // gap, its sides (farther floor) the strip beyond it, so the strip is never seen centred.
  const auto gapped_strip_x = [](double robot_heading_deg, double strip_heading_deg) {
    const int x = stripX(robot_heading_deg, strip_heading_deg);
    return std::abs(x) < 25 ? kNotSeen : x;
  };
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    Harness h(profile);
    reachSearchYellow(h);
    const double strip_heading_deg = robot::wrapDeg(h.robot.pose().heading_deg - 15.0);
    DockingState end = DockingState::kSearchYellow;
    for (int i = 0; i < 400 && end == DockingState::kSearchYellow; ++i) {
      h.vision.seeYellow(gapped_strip_x(h.robot.pose().heading_deg, strip_heading_deg));
      end = h.cycle().state;
    }
    if (profile == Profile::kSeed) {
      EXPECT_EQ(end, DockingState::kWander) << "the listing never sees |x| < 20";
      EXPECT_TRUE(hasEvent(h.last(), DockingEvent::kAlignmentFailed));
      continue;
    }
    ASSERT_EQ(end, DockingState::kStopBeforeKeep);
    EXPECT_TRUE(hasEvent(h.last(), DockingEvent::kAligned));
    EXPECT_LT(h.records.size(), 60u) << "within a few seconds, not after a full turn";
    EXPECT_LT(std::abs(robot::wrapDeg(h.robot.pose().heading_deg - strip_heading_deg)), 5.0);
  }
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
    EXPECT_GT(
        robot::wrapDeg(commandValue(record.commands, CommandKind::kHeading).value() - heading_deg),
        0.0);
  }
}

// Where the rendered camera (robot::CameraModel) sees the floor point `floor_mm` from `pose`; empty
// when it is out of the 320x240 image. The inverse of greenFloorPointMm.
std::optional<cv::Point> imagePointOf(cv::Point2d floor_mm, const robot::Pose2D& pose) {
  const robot::CameraModel camera;
  const double heading_rad = pose.heading_deg * CV_PI / 180.0;
  const cv::Point2d offset = floor_mm - cv::Point2d(pose.x_mm, pose.y_mm);
  const double forward_mm = std::cos(heading_rad) * offset.x + std::sin(heading_rad) * offset.y;
  const double left_mm = -std::sin(heading_rad) * offset.x + std::cos(heading_rad) * offset.y;
  const std::optional<Eigen::Vector2d> pixel = camera.pixelOfFloorPoint({forward_mm, left_mm});
  if (!pixel) return std::nullopt;
  const cv::Point image(static_cast<int>(std::lround(pixel->x())),
                        static_cast<int>(std::lround(pixel->y())));
  if (image.x < 0 || image.x >= 320 || image.y < 0 || image.y >= 240) return std::nullopt;
  return image;
}

TEST(ImprovedSearchTest, ImagePointOfInvertsGreenFloorPointMm) {
  const robot::Pose2D pose{100.0, -50.0, 30.0};
  const cv::Point2d floor(900.0, 400.0);
  const std::optional<cv::Point> image = imagePointOf(floor, pose);
  ASSERT_TRUE(image.has_value());
  Observation green;
  green.x = image->x;
  green.y = image->y;
  const std::optional<cv::Point2d> back = greenFloorPointMm(green, pose, robot::CameraModel());
  ASSERT_TRUE(back.has_value());
  EXPECT_LT(cv::norm(*back - floor), 15.0) << back->x << ", " << back->y;
}

// A green thing at `place_mm`, shown whenever the camera has it in view except for
// `vanish_cycles` after each approach begins (as the green storage box vanishes: up close it is
// larger than the rectangle), cycled until `done` or for `cycles`. Returns how many approaches began.
int approachesOfAVanishingGreen(Harness& h, cv::Point2d place_mm, int cycles,
                                const std::function<bool(const CycleRecord&)>& done = nullptr) {
  constexpr int kVanishCycles = kGreenLost + 5;
  int approaches = 0;
  int hidden_for = 0;
  for (int i = 0; i < cycles; ++i) {
    const std::optional<cv::Point> image = imagePointOf(place_mm, h.robot.pose());
    if (image && hidden_for == 0) {
      h.vision.see(Landmark::kGreen, image->x, image->y);
    } else {
      h.vision.hide(Landmark::kGreen);
    }
    hidden_for = std::max(0, hidden_for - 1);
    const CycleRecord& record = h.cycle();
    if (hasEvent(record, DockingEvent::kGreenFound)) {
      ++approaches;
      hidden_for = kVanishCycles;
    }
    if (done && done(record)) break;
  }
  return approaches;
}

constexpr int kThreeMinutesCycles = 1800;

TEST(ImprovedSearchTest, AGreenThatVanishesTwiceAtOnePlaceIsIgnoredThere) {
  const cv::Point2d box_mm(1500.0, 0.0);  // ahead of the robot's start, at the edge of the view
  Harness h(Profile::kImproved);
  EXPECT_EQ(approachesOfAVanishingGreen(h, box_mm, kThreeMinutesCycles),
            kImprovedFalseGreenStrikes);
  int ignored = 0;
  for (const CycleRecord& record : h.records) {
    ignored += hasEvent(record, DockingEvent::kFalseGreenIgnored);
  }
  EXPECT_GT(ignored, 0);

  // The seed robot, given the improved pan after a loss so that it looks back the same way,
  // goes back to it again and again.
  ProfileSettings with_pan = settingsFor(Profile::kSeed);
  with_pan.pan_after_green_lost = true;
  Harness seed(Profile::kSeed, with_pan);
  EXPECT_GT(approachesOfAVanishingGreen(seed, box_mm, kThreeMinutesCycles),
            kImprovedFalseGreenStrikes);
}

TEST(ImprovedSearchTest, GreenElsewhereIsStillApproached) {
  const cv::Point2d box_mm(1500.0, 0.0);
  Harness h(Profile::kImproved);
  approachesOfAVanishingGreen(h, box_mm, kThreeMinutesCycles, [](const CycleRecord& r) {
    return hasEvent(r, DockingEvent::kFalseGreenIgnored);
  });
  ASSERT_TRUE(hasEvent(h.last(), DockingEvent::kFalseGreenIgnored));
  // Turn with the pan until the box is well behind, then show a green 1.2 m ahead: 2 m or more
  // from the box.
  auto facing_away = [&] {
    const robot::Pose2D& pose = h.robot.pose();
    const double to_box_deg =
        std::atan2(box_mm.y - pose.y_mm, box_mm.x - pose.x_mm) * 180.0 / CV_PI;
    return std::abs(robot::wrapDeg(to_box_deg - pose.heading_deg)) > 150.0;
  };
  for (int i = 0; i < 400 && !facing_away(); ++i) {
    h.vision.hide(Landmark::kGreen);
    h.cycle();
  }
  ASSERT_TRUE(facing_away());
  const robot::Pose2D pose = h.robot.pose();
  const double heading_rad = pose.heading_deg * CV_PI / 180.0;
  const cv::Point2d elsewhere(pose.x_mm + 1200.0 * std::cos(heading_rad),
                              pose.y_mm + 1200.0 * std::sin(heading_rad));
  ASSERT_GT(cv::norm(elsewhere - box_mm), kImprovedFalseGreenRadiusMm + 1000.0);
  EXPECT_EQ(approachesOfAVanishingGreen(h, elsewhere, 20), 1);
}

TEST(ImprovedSearchTest, AfterAnAvoidanceTheWanderTurnsOnTheSameWay) {
  for (const Profile profile : {Profile::kSeed, Profile::kImproved}) {
    Harness h(profile);
    h.run(3);
    h.robot.sonar_range_mm.fill(350.0);  // a wall ahead and on both sides
    ASSERT_TRUE(h.runUntil([](const CycleRecord& r) { return fired(r, "AvoidFront"); }, 20));
    const double before_deg = h.robot.pose().heading_deg;
    h.run(5);
    const double avoid_sign = robot::wrapDeg(h.robot.pose().heading_deg - before_deg) > 0 ? 1 : -1;
    h.robot.sonar_range_mm.fill(robot::kNoEcho);
    bool turned_away = false;
    for (int i = 0; i < 30 && !turned_away; ++i) {
      turned_away = hasEvent(h.cycle(), DockingEvent::kTurnAwayStarted);
    }
    if (profile == Profile::kSeed) {
      EXPECT_FALSE(turned_away) << "the listing drives straight on";
      continue;
    }
    ASSERT_TRUE(turned_away);
    const double from_deg = h.robot.pose().heading_deg;
    h.run(20);
    const double turned_deg = robot::wrapDeg(h.robot.pose().heading_deg - from_deg);
    EXPECT_GE(turned_deg * avoid_sign, 0.0) << "never back towards the obstacle";
    EXPECT_LE(std::abs(turned_deg), kImprovedTurnAwayMaxDeg + kTurnAwayDoneDeg);
  }
}

}  // namespace
}  // namespace speedy::controller
