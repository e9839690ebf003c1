// The path-following action (ARIA's ArActionGoto on a list of waypoints), alone: what it asks for
// facing its waypoint and away from it, that a robot obeying it (at the Pioneer's 20 deg/s) goes
// round the corners of a path and ends at the goal facing the goal's heading, and that an echo in
// the way before the next waypoint stops it and reports where the echo was, while one beyond the
// waypoint does not.

#include "speedy/controller/nav/follow_path.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "speedy/robot/pioneer1.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::controller::nav {
namespace {

struct Harness {
  FollowPath follow;
  robot::RobotStatus status;
  robot::Pose2D pose;

  std::optional<DesiredMotion> fire() {
    follow.setPose(pose);
    status.odometry = pose;
    const CycleContext context{status, robot::pioneer1(), {}};
    std::optional<DesiredMotion> desired = follow.fire(DesiredMotion{}, context);
    status.time_s += 0.1;
    ++status.cycle;
    return desired;
  }

  // One 100 ms cycle of an ideal robot obeying `desired`, turning at most 20 deg/s.
  void move(const DesiredMotion& desired) {
    const double turn_deg = std::clamp(desired.deltaHeading().value(), -2.0, 2.0);
    pose.heading_deg = robot::wrapDeg(pose.heading_deg + turn_deg);
    const double step_mm = desired.vel().value() * 0.1;
    pose.x_mm += step_mm * std::cos(pose.heading_deg * robot::kDegToRad);
    pose.y_mm += step_mm * std::sin(pose.heading_deg * robot::kDegToRad);
  }
};

TEST(FollowPath, DrivesAtFullSpeedTowardsAWaypointAhead) {
  Harness h;
  h.follow.setPath({{0, 0}, {3000, 0}}, std::nullopt);
  const auto desired = h.fire();
  ASSERT_TRUE(desired.has_value());
  EXPECT_DOUBLE_EQ(desired->vel().value(), FollowPathParams{}.max_vel_mm_s);
  EXPECT_NEAR(desired->deltaHeading().value(), 0.0, 1e-9);
}

TEST(FollowPath, TurnsOnTheSpotTowardsAWaypointToTheSide) {
  Harness h;
  h.follow.setPath({{0, 0}, {0, 2000}}, std::nullopt);
  const auto desired = h.fire();
  ASSERT_TRUE(desired.has_value());
  EXPECT_DOUBLE_EQ(desired->vel().value(), 0.0);
  EXPECT_DOUBLE_EQ(desired->deltaHeading().value(), FollowPathParams{}.max_turn_deg);
  h.pose.heading_deg = 180.0;  // now the waypoint is on the right
  EXPECT_DOUBLE_EQ(h.fire()->deltaHeading().value(), -FollowPathParams{}.max_turn_deg);
}

TEST(FollowPath, WithoutAPathItAsksForNothing) {
  Harness h;
  EXPECT_FALSE(h.fire().has_value());
  h.follow.setPath({{0, 0}, {1000, 0}}, std::nullopt);
  h.follow.clearPath();
  EXPECT_FALSE(h.fire().has_value());
}

TEST(FollowPath, GoesRoundTheCornersAndEndsAtTheGoalFacingItsHeading) {
  Harness h;
  h.pose = {0, 0, -90.0};
  h.follow.setPath({{0, 0}, {2000, 0}, {2000, 1500}, {500, 2500}}, 45.0);
  double farthest_off_mm = 0.0;
  int cycles = 0;
  for (; cycles < 1200 && !h.follow.arrived(); ++cycles) {
    const auto desired = h.fire();
    ASSERT_TRUE(desired.has_value());
    h.move(*desired);
    // Off the legs: distance to the nearest leg of the path.
    double off_mm = 1e9;
    const auto& w = h.follow.waypoints();
    for (std::size_t k = 1; k < w.size(); ++k) {
      const double lx = w[k].x_mm - w[k - 1].x_mm, ly = w[k].y_mm - w[k - 1].y_mm;
      const double t =
          std::clamp(((h.pose.x_mm - w[k - 1].x_mm) * lx + (h.pose.y_mm - w[k - 1].y_mm) * ly) /
                         (lx * lx + ly * ly),
                     0.0, 1.0);
      off_mm = std::min(off_mm, std::hypot(h.pose.x_mm - (w[k - 1].x_mm + t * lx),
                                           h.pose.y_mm - (w[k - 1].y_mm + t * ly)));
    }
    farthest_off_mm = std::max(farthest_off_mm, off_mm);
  }
  ASSERT_TRUE(h.follow.arrived()) << "after " << cycles << " cycles at " << h.pose.x_mm << ", "
                                  << h.pose.y_mm;
  EXPECT_LT(std::hypot(h.pose.x_mm - 500, h.pose.y_mm - 2500), FollowPathParams{}.goal_reached_mm);
  EXPECT_NEAR(robot::wrapDeg(h.pose.heading_deg - 45.0), 0.0,
              FollowPathParams{}.goal_heading_tolerance_deg);
  // Corners are cut by less than the planner's comfort zone.
  EXPECT_LT(farthest_off_mm, 300.0);
  // 6.3 m of path at up to 350 mm/s plus the turns: well within a minute.
  EXPECT_LT(cycles, 600);
  // Arrived, it holds still.
  const auto still = h.fire();
  EXPECT_DOUBLE_EQ(still->vel().value(), 0.0);
  EXPECT_DOUBLE_EQ(still->deltaHeading().value(), 0.0);
}

TEST(FollowPath, AnEchoBeforeTheWaypointBlocksItAndSaysWhere) {
  Harness h;
  h.follow.setPath({{0, 0}, {3000, 0}}, std::nullopt);
  h.status.sonar_range_mm[3] = 600.0;  // the front transducer, 130 mm ahead of the centre
  for (int k = 1; k < FollowPathParams{}.blocked_cycles; ++k) {
    EXPECT_GT(h.fire()->vel().value(), 0.0);
    EXPECT_FALSE(h.follow.blocked());
  }
  const auto desired = h.fire();
  ASSERT_TRUE(h.follow.blocked());
  EXPECT_DOUBLE_EQ(desired->vel().value(), 0.0);
  ASSERT_TRUE(h.follow.blockingEcho().has_value());
  EXPECT_NEAR(h.follow.blockingEcho()->x_mm, 730.0, 1.0);
  EXPECT_NEAR(h.follow.blockingEcho()->y_mm, 0.0, 1.0);
  // A new path clears it.
  h.status.sonar_range_mm[3] = robot::kNoEcho;
  h.follow.setPath({{0, 0}, {3000, 0}}, std::nullopt);
  EXPECT_FALSE(h.follow.blocked());
  EXPECT_GT(h.fire()->vel().value(), 0.0);
}

TEST(FollowPath, AnEchoTheMapExplainsDoesNotBlock) {
  Harness h;
  h.follow.setPath({{0, 0}, {3000, 0}}, std::nullopt);
  std::optional<world::Point2> asked;
  h.follow.setExpectedEcho([&](world::Point2 echo) {
    asked = echo;
    return echo.x_mm > 700.0;  // a mapped desk's edge there
  });
  h.status.sonar_range_mm[3] = 600.0;
  for (int k = 0; k < 10; ++k) EXPECT_GT(h.fire()->vel().value(), 0.0);
  EXPECT_FALSE(h.follow.blocked());
  ASSERT_TRUE(asked.has_value());
  EXPECT_NEAR(asked->x_mm, 730.0, 1.0);
  // Something nearer than the desk is not the desk.
  h.status.sonar_range_mm[3] = 400.0;
  for (int k = 0; k < FollowPathParams{}.blocked_cycles; ++k) h.fire();
  EXPECT_TRUE(h.follow.blocked());
}

TEST(FollowPath, AnEchoBeyondTheWaypointOrOffTheWayDoesNotBlock) {
  Harness h;
  h.follow.setPath({{0, 0}, {500, 0}, {500, 3000}}, std::nullopt);
  h.status.sonar_range_mm[3] = 800.0;  // the wall behind the corner
  h.status.sonar_range_mm[0] = 300.0;  // something at the robot's left side
  for (int k = 0; k < 10; ++k) h.fire();
  EXPECT_FALSE(h.follow.blocked());
}

}  // namespace
}  // namespace speedy::controller::nav
