// The navigate profile's phase logic (nav/map_navigator.hpp) on the whole controller, in a furnished
// room with the green rectangle and the strip, on a scripted robot (ideal odometry) whose sonar is
// cast against the room (the nearest surface in each cone): it drives the planned path from a known start, ignores green the map says
// cannot be the rectangle and hands over to the approach for green where it is, replans around an
// obstacle the map does not hold, drops an estimate the sonar contradicts, and localizes globally
// (exploring) from an unknown start.

#include "speedy/controller/nav/map_navigator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "controller_test_support.hpp"
#include "speedy/controller/docking_controller.hpp"
#include "speedy/controller/profiles.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::controller::nav {
namespace {

using testing::hasEvent;
using world::Point2;

world::OrientedBox box(double x_mm, double y_mm, double length_mm, double width_mm,
                       double heading_deg = 0.0) {
  world::OrientedBox result;
  result.center = {x_mm, y_mm};
  result.length_mm = length_mm;
  result.width_mm = width_mm;
  result.heading_deg = heading_deg;
  return result;
}

// A 7 m x 5 m room, furniture placed so that no two places sound alike, the green rectangle at
// (2300, 0) and the strip from it to the east wall: the staging pose is west of the rectangle,
// facing east.
world::LabMap room(const std::vector<world::OrientedBox>& more_furniture = {}) {
  world::LabMap map;
  map.source = "test room";
  map.min_pos = {-3500, -2500};
  map.max_pos = {3500, 2500};
  const Point2 corners[] = {{-3500, -2500}, {3500, -2500}, {3500, 2500}, {-3500, 2500}};
  for (int k = 0; k < 4; ++k) map.walls.push_back({corners[k], corners[(k + 1) % 4]});
  for (const world::OrientedBox& footprint :
       {box(2300, 1700, 1600, 800), box(-2600, -1700, 700, 1400, 0), box(-800, 1900, 600, 600),
        box(1200, -1600, 500, 900, 30)}) {
    world::BoxObstacle obstacle;
    obstacle.footprint = footprint;
    map.obstacles.push_back(obstacle);
  }
  for (const world::OrientedBox& footprint : more_furniture) {
    world::BoxObstacle obstacle;
    obstacle.footprint = footprint;
    map.obstacles.push_back(obstacle);
  }
  world::GreenTape green;
  green.area = box(2300, 0, 300, 600, 0);
  map.green = green;
  world::YellowStrip yellow;
  yellow.start = {2300, 0};
  yellow.end = {3300, 0};
  map.yellow = yellow;
  map.home = robot::Pose2D{0, 0, 0};
  return map;
}

std::vector<world::Segment> surfacesOf(const world::LabMap& map,
                                       const std::vector<world::OrientedBox>& unmapped) {
  std::vector<world::Segment> surfaces = map.walls;
  std::vector<world::OrientedBox> boxes = unmapped;
  for (const world::BoxObstacle& obstacle : map.obstacles) boxes.push_back(obstacle.footprint);
  for (const world::OrientedBox& b : boxes) {
    const auto c = b.corners();
    for (int k = 0; k < 4; ++k) surfaces.push_back({c[k], c[(k + 1) % 4]});
  }
  return surfaces;
}

double castRay(const std::vector<world::Segment>& surfaces, Point2 from, double heading_rad) {
  const double dx = std::cos(heading_rad), dy = std::sin(heading_rad);
  double nearest = std::numeric_limits<double>::infinity();
  for (const world::Segment& s : surfaces) {
    const double ex = s.b.x_mm - s.a.x_mm, ey = s.b.y_mm - s.a.y_mm;
    const double denominator = dx * ey - dy * ex;
    if (std::abs(denominator) < 1e-12) continue;
    const double wx = s.a.x_mm - from.x_mm, wy = s.a.y_mm - from.y_mm;
    const double along = (wx * ey - wy * ex) / denominator;
    const double at = (wx * dy - wy * dx) / denominator;
    if (along > 0 && at >= 0 && at <= 1) nearest = std::min(nearest, along);
  }
  return nearest;
}

struct NavHarness {
  // `true_start`: where the robot is; `told_start`: what the controller is told (empty: nothing).
  // `mapped`: furniture the map holds besides room()'s; `unmapped`: what it does not hold.
  NavHarness(robot::Pose2D true_start, std::optional<robot::Pose2D> told_start,
             std::vector<world::OrientedBox> unmapped = {},
             const std::vector<world::OrientedBox>& mapped = {})
      : map(room(mapped)),
        surfaces(surfacesOf(map, unmapped)),
        robot(true_start),
        controller(makeConfig(map, told_start)) {}

  static ControllerConfig makeConfig(const world::LabMap& map,
                                     std::optional<robot::Pose2D> told_start) {
    ControllerConfig config;
    config.profile = Profile::kNavigate;
    config.map = &map;
    config.known_start = told_start;
    return config;
  }

  const CycleRecord& cycle() {
    const robot::Pose2D& pose = robot.pose();
    const double c = std::cos(pose.heading_deg * robot::kDegToRad);
    const double s = std::sin(pose.heading_deg * robot::kDegToRad);
    for (std::size_t i = 0; i < robot::kSonarCount; ++i) {
      const robot::SonarMount& mount = robot::pioneer1().sonars[i];
      const Point2 from{pose.x_mm + c * mount.x_mm - s * mount.y_mm,
                        pose.y_mm + s * mount.x_mm + c * mount.y_mm};
      // The nearest surface in the transducer's 30 deg cone, five rays as in the simulator.
      double range = std::numeric_limits<double>::infinity();
      for (const double offset_deg : {-15.0, -7.5, 0.0, 7.5, 15.0}) {
        range = std::min(
            range, castRay(surfaces, from,
                           (pose.heading_deg + mount.heading_deg + offset_deg) * robot::kDegToRad));
      }
      robot.sonar_range_mm[i] = range < 5000.0 ? range : robot::kNoEcho;
      if (crowded_mm) robot.sonar_range_mm[i] = *crowded_mm;
    }
    const robot::StatusUpdate update = robot.nextStatus();
    vision.setTime(update.status.time_s);
    records.push_back(controller.step(update.status, vision));
    for (const robot::MotionCommand& command : records.back().commands) robot.send(command);
    return records.back();
  }
  bool runUntil(const std::function<bool(const CycleRecord&)>& done, int max_cycles) {
    for (int i = 0; i < max_cycles; ++i) {
      if (done(cycle())) return true;
    }
    return false;
  }
  double distanceTo(const robot::Pose2D& pose) const {
    return std::hypot(robot.pose().x_mm - pose.x_mm, robot.pose().y_mm - pose.y_mm);
  }
  const MapNavigator& navigator() const { return *controller.navigator(); }

  world::LabMap map;
  std::vector<world::Segment> surfaces;
  testing::ScriptedRobot robot;
  testing::ScriptedVision vision;
  // Set: every transducer hears an echo at this range (people close round the robot).
  std::optional<double> crowded_mm;
  DockingController controller;
  std::vector<CycleRecord> records;
};

bool staged(const CycleRecord& record) { return hasEvent(record, DockingEvent::kStagingReached); }

TEST(NavigateProfile, IsTheImprovedProfileWithMapNavigation) {
  EXPECT_EQ(parseProfile("navigate"), Profile::kNavigate);
  EXPECT_EQ(toString(Profile::kNavigate), "navigate");
  ProfileSettings navigate = settingsFor(Profile::kNavigate);
  EXPECT_TRUE(navigate.map_navigation);
  EXPECT_FALSE(settingsFor(Profile::kImproved).map_navigation);
  navigate.map_navigation = false;
  EXPECT_EQ(navigate.search_timeout_s, settingsFor(Profile::kImproved).search_timeout_s);
  EXPECT_EQ(navigate.wander_velocity_mm_s, settingsFor(Profile::kImproved).wander_velocity_mm_s);
  EXPECT_TRUE(navigate.seek_unseen_floor);
}

TEST(NavigateProfile, NeedsTheMap) {
  ControllerConfig config;
  config.profile = Profile::kNavigate;
  EXPECT_THROW(DockingController{config}, std::invalid_argument);
}

TEST(MapNavigator, TheStagingPoseIsInFrontOfTheGreenRectangleFacingIt) {
  const world::LabMap map = room();
  const LikelihoodField field(map);
  const PathPlanner planner(field);
  const robot::Pose2D staging = stagingPose(map, planner, NavigatorParams{});
  EXPECT_NEAR(staging.x_mm, 2300.0 - NavigatorParams{}.staging_distance_mm, 1.0);
  EXPECT_NEAR(staging.y_mm, 0.0, 1.0);
  EXPECT_NEAR(staging.heading_deg, 0.0, 1e-6);
  world::LabMap no_green = map;
  no_green.green.reset();
  EXPECT_THROW(stagingPose(no_green, planner, NavigatorParams{}), std::invalid_argument);
}

TEST(MapNavigator, FromAKnownStartItDrivesThePlannedPathToTheStagingPose) {
  NavHarness h({-2000, 0, 180}, robot::Pose2D{-2000, 0, 180});
  const CycleRecord& first = h.cycle();
  EXPECT_TRUE(hasEvent(first, DockingEvent::kLocalized));
  EXPECT_EQ(first.state, DockingState::kNavigate);
  EXPECT_EQ(h.navigator().phase(), NavigatorPhase::kFollow);
  ASSERT_TRUE(h.runUntil(staged, 600));
  const robot::Pose2D staging = h.navigator().staging();
  EXPECT_LT(h.distanceTo(staging), 250.0);
  EXPECT_NEAR(robot::wrapDeg(h.robot.pose().heading_deg - staging.heading_deg), 0.0, 10.0);
  // Tracking kept the estimate on the truth.
  EXPECT_LT(std::hypot(h.navigator().mapPose().x_mm - h.robot.pose().x_mm,
                       h.navigator().mapPose().y_mm - h.robot.pose().y_mm),
            150.0);
  // No green in view there: the search's pan looks round.
  h.cycle();
  EXPECT_EQ(h.records.back().state, DockingState::kPanRotation);
}

TEST(MapNavigator, GreenWhereTheMapHasNoRectangleIsIgnoredGreenWhereItHasOneIsApproached) {
  NavHarness h({-2000, 0, 180}, robot::Pose2D{-2000, 0, 180});
  h.cycle();
  // Facing the west wall: green in the lower image is on the floor a metre ahead, far from the
  // rectangle.
  h.vision.see(Landmark::kGreen, 160, 200);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(h.cycle().state, DockingState::kNavigate);
  h.vision.hide(Landmark::kGreen);
  // A metre before the rectangle's near edge, facing it: the same green is on the rectangle.
  ASSERT_TRUE(h.runUntil([&](const CycleRecord&) { return h.robot.pose().x_mm > 900.0; }, 600));
  ASSERT_EQ(h.records.back().state, DockingState::kNavigate);
  h.vision.see(Landmark::kGreen, 160, 200);
  const CycleRecord& record = h.cycle();
  EXPECT_TRUE(hasEvent(record, DockingEvent::kGreenFound));
  EXPECT_EQ(record.state, DockingState::kGoToGreen);
  EXPECT_EQ(h.navigator().phase(), NavigatorPhase::kHandedOver);
}

TEST(MapNavigator, ALostApproachDrivesToTheStagingPoseInsteadOfPanning) {
  NavHarness h({-2000, 0, 180}, robot::Pose2D{-2000, 0, 180});
  // Short of the staging pose, facing the rectangle: green on it, approached past the staging pose.
  ASSERT_TRUE(h.runUntil([&](const CycleRecord&) { return h.robot.pose().x_mm > 800.0; }, 600));
  h.vision.see(Landmark::kGreen, 160, 200);
  ASSERT_EQ(h.cycle().state, DockingState::kGoToGreen);
  ASSERT_TRUE(h.runUntil(
      [&](const CycleRecord&) { return h.robot.pose().x_mm > h.navigator().staging().x_mm; }, 40));
  h.vision.hide(Landmark::kGreen);
  ASSERT_TRUE(h.runUntil(
      [](const CycleRecord& r) { return hasEvent(r, DockingEvent::kGreenLostForGood); }, 40));
  // Seen again on the way back (the green just lost): not approached before the staging pose.
  h.vision.see(Landmark::kGreen, 160, 200);
  EXPECT_EQ(h.cycle().state, DockingState::kNavigate);
  ASSERT_TRUE(
      h.runUntil([](const CycleRecord& r) { return hasEvent(r, DockingEvent::kGreenFound); }, 900));
  for (const CycleRecord& record : h.records) {
    EXPECT_FALSE(hasEvent(record, DockingEvent::kPanStarted)) << "at " << record.time_s << " s";
  }
  // Approached again only once back there (FollowPath's goal_reached_mm), not where it was lost.
  EXPECT_LT(h.distanceTo(h.navigator().staging()), FollowPathParams{}.goal_reached_mm + 10.0);
  EXPECT_EQ(h.records.back().state, DockingState::kGoToGreen);
}

TEST(MapNavigator, AnApproachFoundByTheLookRoundAtTheStagingPoseThatFailsDoesNotPanAgain) {
  NavHarness h({-2000, 0, 180}, robot::Pose2D{-2000, 0, 180});
  ASSERT_TRUE(h.runUntil(staged, 600));
  const auto in = [](DockingState state) {
    return [state](const CycleRecord& r) { return r.state == state; };
  };
  ASSERT_TRUE(h.runUntil(in(DockingState::kPanRotation), 3));
  h.vision.see(Landmark::kGreen, 160, 200);
  ASSERT_TRUE(h.runUntil(in(DockingState::kGoToGreen), 3));
  h.vision.hide(Landmark::kGreen);
  ASSERT_TRUE(h.runUntil(
      [](const CycleRecord& r) { return hasEvent(r, DockingEvent::kGreenLostForGood); }, 40));
  const std::size_t lost_at = h.records.size();
  ASSERT_TRUE(h.runUntil(in(DockingState::kNavigate), 5));
  for (std::size_t i = lost_at; i < h.records.size(); ++i) {
    EXPECT_FALSE(hasEvent(h.records[i], DockingEvent::kPanStarted)) << h.records[i].time_s;
  }
}

TEST(MapNavigator, ThePanAfterALostApproachEndsOnceThePlaceIsKnown) {
  // Not told where it is: green seen at once is approached by the search, lost, and the pan
  // looks round; the turning lets the localizer converge, and the path replaces the pan.
  NavHarness h({-2000, 0, 0}, std::nullopt);
  h.vision.see(Landmark::kGreen, 160, 100);
  ASSERT_TRUE(
      h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kGoToGreen; }, 5));
  h.vision.hide(Landmark::kGreen);
  ASSERT_TRUE(
      h.runUntil([](const CycleRecord& r) { return hasEvent(r, DockingEvent::kPanStarted); }, 40));
  const int pan_cycles = settingsFor(Profile::kNavigate).pan_cycles;
  ASSERT_TRUE(h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kNavigate; },
                         pan_cycles - 1));
  for (const CycleRecord& record : h.records) {
    EXPECT_FALSE(hasEvent(record, DockingEvent::kPanFinished)) << "at " << record.time_s << " s";
  }
  EXPECT_EQ(h.navigator().phase(), NavigatorPhase::kFollow);
}

TEST(MapNavigator, TheAlignmentTurnsFirstTheWayTheMapShowsTheStrip) {
  // In front of the rectangle, turned 40 deg off the strip (east) to one side or the other; the
  // green is seen near, the strip never: the first turn of the alignment goes towards the strip.
  for (const double heading_deg : {-40.0, 40.0}) {
    NavHarness h({1700, 0, heading_deg}, robot::Pose2D{1700, 0, heading_deg});
    h.vision.see(Landmark::kGreen, 160, 230);
    ASSERT_TRUE(
        h.runUntil([](const CycleRecord& r) { return r.state == DockingState::kNearGreen; }, 20));
    h.vision.hide(Landmark::kGreen);
    ASSERT_TRUE(h.runUntil(
        [](const CycleRecord& r) { return r.state == DockingState::kSearchYellow; }, 40));
    const std::optional<double> turn_deg =
        testing::commandValue(h.records.back().commands, robot::CommandKind::kHeading);
    ASSERT_TRUE(turn_deg.has_value()) << heading_deg;
    EXPECT_GT(robot::wrapDeg(*turn_deg - h.robot.pose().heading_deg) * -heading_deg, 0.0)
        << "from " << heading_deg << " deg";
  }
}

TEST(MapNavigator, GreenTheMapCannotPlaceIsIgnoredWhileFollowingThoughTheEstimateWavers) {
  NavHarness h({-2000, 0, 180}, robot::Pose2D{-2000, 0, 180});
  ASSERT_TRUE(h.runUntil([&](const CycleRecord&) { return h.robot.pose().x_mm > -1500.0; }, 600));
  // Echoes the map explains from nowhere near: the estimate loses its convergence a moment.
  h.crowded_mm = 400.0;
  ASSERT_TRUE(
      h.runUntil([&](const CycleRecord&) { return !h.navigator().estimate().converged; }, 50));
  h.crowded_mm.reset();
  ASSERT_EQ(h.navigator().phase(), NavigatorPhase::kFollow);
  // Green on the floor a metre ahead, far from the rectangle: not approached.
  h.vision.see(Landmark::kGreen, 160, 200);
  for (int k = 0; k < 5; ++k) {
    const CycleRecord& record = h.cycle();
    EXPECT_EQ(record.state, DockingState::kNavigate) << "cycle " << k;
    EXPECT_FALSE(hasEvent(record, DockingEvent::kGreenFound)) << "cycle " << k;
  }
}

TEST(MapNavigator, GreenSeenFromTheStationsSideIsNotApproachedTheWayGoesRoundToTheStaging) {
  // Between the rectangle and the station, facing the rectangle: approached from here, the robot
  // would cross it away from the station and find the strip behind it.
  NavHarness h({2800, 300, 180}, robot::Pose2D{2800, 300, 180});
  h.cycle();
  h.vision.see(Landmark::kGreen, 160, 200);
  for (int k = 0; k < 5; ++k) {
    const CycleRecord& record = h.cycle();
    EXPECT_EQ(record.state, DockingState::kNavigate);
    EXPECT_FALSE(hasEvent(record, DockingEvent::kGreenFound));
  }
  // The path goes on over the rectangle to the staging pose in front of it.
  h.vision.hide(Landmark::kGreen);
  ASSERT_TRUE(h.runUntil(staged, 900));
  EXPECT_LT(h.distanceTo(h.navigator().staging()), 250.0);
}

TEST(MapNavigator, ReplansAroundAnObstacleTheMapDoesNotHold) {
  // A box on the straight way from the start to the staging pose.
  NavHarness h({-2000, 0, 0}, robot::Pose2D{-2000, 0, 0}, {box(-500, 0, 500, 500)});
  ASSERT_TRUE(h.runUntil(staged, 1200));
  int replans = 0;
  for (const CycleRecord& record : h.records) replans += hasEvent(record, DockingEvent::kReplanned);
  EXPECT_GE(replans, 1);
  EXPECT_EQ(h.navigator().stats().replans, replans);
  EXPECT_LT(h.distanceTo(h.navigator().staging()), 250.0);
}

TEST(MapNavigator, ThreadsAMappedGapNarrowerThanAvoidFrontsReachOnBothSides) {
  // A wall across the room at x -500 with an 800 mm gap on the way to the staging pose: its sides
  // are within AvoidFront's reach (radius + obstacle distance, 620 mm) of a robot in the middle,
  // and mapped, so that AvoidFront stays off while the robot threads it (left on, it turns the
  // robot away from the sides and the path turns it back: no progress).
  NavHarness h({-2000, 0, 0}, robot::Pose2D{-2000, 0, 0}, {},
               {box(-500, 1450, 500, 2100), box(-500, -1450, 500, 2100)});
  ASSERT_TRUE(h.runUntil(staged, 900));
  for (const CycleRecord& record : h.records) {
    EXPECT_FALSE(hasEvent(record, DockingEvent::kNoProgress)) << "at " << record.time_s << " s";
  }
  EXPECT_EQ(h.navigator().stats().plans, 1);
  EXPECT_LT(h.distanceTo(h.navigator().staging()), 250.0);
}

TEST(MapNavigator, AvoidFrontStillGuardsAgainstWhatTheMapDoesNotHold) {
  // Following past mapped furniture only, AvoidFront is off; a box the map does not hold on the
  // way switches it on once an echo from it is within AvoidFront's reach.
  const auto avoid_front_on = [](const CycleRecord& record) {
    return record.state == DockingState::kNavigate &&
           std::find(record.active_actions.begin(), record.active_actions.end(), "AvoidFront") !=
               record.active_actions.end();
  };
  NavHarness clear({-2000, 0, 0}, robot::Pose2D{-2000, 0, 0});
  ASSERT_TRUE(clear.runUntil(staged, 900));
  EXPECT_TRUE(std::none_of(clear.records.begin(), clear.records.end(), avoid_front_on));
  NavHarness boxed({-2000, 0, 0}, robot::Pose2D{-2000, 0, 0}, {box(-500, 0, 500, 500)});
  ASSERT_TRUE(boxed.runUntil(staged, 1200));
  EXPECT_TRUE(std::any_of(boxed.records.begin(), boxed.records.end(), avoid_front_on));
}

TEST(MapNavigator, AnEstimateTheSonarContradictsIsDropped) {
  // Told it stands in the middle of the room facing east; it stands by the west wall facing north.
  NavHarness h({-3000, 500, 90}, robot::Pose2D{0, 0, 0});
  ASSERT_TRUE(h.runUntil(
      [](const CycleRecord& record) {
        return hasEvent(record, DockingEvent::kLocalizationDropped);
      },
      600));
  EXPECT_EQ(h.navigator().stats().restarts, 1);
  EXPECT_EQ(h.navigator().phase(), NavigatorPhase::kLocalize);
}

TEST(MapNavigator, FollowingThatMakesNoProgressEscapesByExploringThenDropsTheEstimate) {
  NavHarness h({-2000, 0, 0}, robot::Pose2D{-2000, 0, 0});
  h.robot.wedged = true;  // the wheels turn, the body stays: no stall flag, the odometry still
  const auto no_progress = [](const CycleRecord& record) {
    return hasEvent(record, DockingEvent::kNoProgress);
  };
  ASSERT_TRUE(h.runUntil(no_progress, 200));
  const double first_s = h.records.back().time_s;
  EXPECT_GT(first_s, NavigatorParams{}.no_progress_s);
  EXPECT_EQ(h.navigator().phase(), NavigatorPhase::kLocalize);
  EXPECT_EQ(h.navigator().stats().restarts, 0);
  EXPECT_FALSE(h.records.back().state == DockingState::kNavigate);
  // It explores, plans again, and is stuck again: the estimate that put the way there is dropped.
  ASSERT_TRUE(h.runUntil(no_progress, 600));
  EXPECT_GT(h.records.back().time_s - first_s, NavigatorParams{}.explore_after_failure_s);
  EXPECT_TRUE(hasEvent(h.records.back(), DockingEvent::kLocalizationDropped));
  EXPECT_EQ(h.navigator().stats().no_progress, 2);
  EXPECT_EQ(h.navigator().stats().restarts, 1);
  for (const CycleRecord& record : h.records) {
    EXPECT_FALSE(hasEvent(record, DockingEvent::kStagingReached));
  }
}

TEST(MapNavigator, FromAnUnknownStartItExploresUntilLocalizedThenDrives) {
  NavHarness h({-1500, -500, 120}, std::nullopt);
  const CycleRecord& first = h.cycle();
  EXPECT_EQ(first.state, DockingState::kWander);
  EXPECT_EQ(h.navigator().phase(), NavigatorPhase::kLocalize);
  ASSERT_TRUE(h.runUntil(staged, 3000));
  ASSERT_TRUE(h.navigator().stats().first_converged_s.has_value());
  EXPECT_LT(h.distanceTo(h.navigator().staging()), 300.0);
}

}  // namespace
}  // namespace speedy::controller::nav
