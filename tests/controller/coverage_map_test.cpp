#include "speedy/controller/coverage_map.hpp"

#include <random>

#include <gtest/gtest.h>

#include "speedy/robot/pioneer1.hpp"

namespace speedy::controller {
namespace {

robot::RobotStatus statusAt(robot::Pose2D pose) {
  robot::RobotStatus status;
  status.odometry = pose;
  status.sonar_range_mm.fill(robot::kNoEcho);
  return status;
}

TEST(CoverageMap, MarksTheFloorInTheCamerasViewAsSeen) {
  CoverageMap map;
  map.observe(statusAt({0.0, 0.0, 0.0}), robot::pioneer1());
  EXPECT_TRUE(map.seen(1000.0, 0.0)) << "ahead, in view";
  EXPECT_FALSE(map.seen(-1500.0, 0.0)) << "behind";
  EXPECT_FALSE(map.seen(0.0, 1500.0)) << "to the left";
  EXPECT_GT(map.seenCells(), 2u);
}

TEST(CoverageMap, LookingSomewhereLeavesLessUnseenThere) {
  CoverageMap map;
  const robot::Pose2D start{0.0, 0.0, 0.0};
  map.observe(statusAt(start), robot::pioneer1());
  const int ahead_before = map.unseenAlong(start, 0.0);
  const int left_before = map.unseenAlong(start, 90.0);
  for (double x_mm = 0.0; x_mm <= 3000.0; x_mm += 100.0) {
    map.observe(statusAt({x_mm, 0.0, 0.0}), robot::pioneer1());
  }
  EXPECT_LT(map.unseenAlong(start, 0.0), ahead_before);
  EXPECT_EQ(map.unseenAlong(start, 90.0), left_before) << "the left was never looked at";
}

TEST(CoverageMap, TheBestCourseHeadsForUnseenFloor) {
  CoverageMap map;
  // Drive east and back: the floor east is seen, west is not.
  for (double x_mm = 0.0; x_mm <= 3000.0; x_mm += 100.0) {
    map.observe(statusAt({x_mm, 0.0, 0.0}), robot::pioneer1());
  }
  std::mt19937_64 random(1);
  const std::optional<CoverageCourse> best = map.bestCourse({1500.0, 0.0, 0.0}, random);
  ASSERT_TRUE(best.has_value());
  EXPECT_GT(std::abs(best->heading_deg), 45.0)
      << "not back over the seen floor: " << best->heading_deg;
  // Only the turns `allowed` accepts are considered.
  const std::optional<CoverageCourse> left_only =
      map.bestCourse({1500.0, 0.0, 0.0}, random, [](double turn_deg) { return turn_deg > 0.0; });
  ASSERT_TRUE(left_only.has_value());
  EXPECT_GT(left_only->heading_deg, 0.0);
}

TEST(CoverageMap, ASonarEchoMarksAnObstacleThatEndsACourse) {
  CoverageMap map;
  robot::RobotStatus status = statusAt({0.0, 0.0, 0.0});
  // Every sonar echoes 1 m out: a ring of obstacles.
  status.sonar_range_mm.fill(1000.0);
  for (int i = 0; i < 3; ++i) map.observe(status, robot::pioneer1());
  const robot::Pioneer1Params robot = robot::pioneer1();
  bool any_obstacle = false;
  for (const robot::SonarMount& mount : robot.sonars) {
    const double bearing_rad = mount.heading_deg * 3.14159265358979 / 180.0;
    any_obstacle = any_obstacle || map.obstacle(mount.x_mm + 1000.0 * std::cos(bearing_rad),
                                                mount.y_mm + 1000.0 * std::sin(bearing_rad));
  }
  EXPECT_TRUE(any_obstacle);
  CoverageMap open;
  open.observe(statusAt({0.0, 0.0, 0.0}), robot::pioneer1());
  EXPECT_LT(map.unseenAlong({0.0, 0.0, 0.0}, 0.0), open.unseenAlong({0.0, 0.0, 0.0}, 0.0))
      << "the course ahead stops at the echo";
}

}  // namespace
}  // namespace speedy::controller
