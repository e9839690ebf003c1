// The global planner in a room split by a partition: it finds the way through the opening, keeps
// the robot's clearance all along, refuses an opening too narrow for the robot, and gets a robot
// standing close to a wall out of it.

#include "speedy/controller/nav/path_planner.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "speedy/world/map_loader.hpp"

namespace speedy::controller::nav {
namespace {

using world::Point2;

// A 6 m x 4 m room; a partition at x = 0 from the south wall up to `partition_end_y_mm` leaves an
// opening to the north wall (at y = 2000).
world::LabMap partitionedRoom(double partition_end_y_mm) {
  world::LabMap map;
  map.min_pos = {-3000, -2000};
  map.max_pos = {3000, 2000};
  const Point2 corners[] = {{-3000, -2000}, {3000, -2000}, {3000, 2000}, {-3000, 2000}};
  for (int k = 0; k < 4; ++k) map.walls.push_back({corners[k], corners[(k + 1) % 4]});
  map.walls.push_back({{0, -2000}, {0, partition_end_y_mm}});
  return map;
}

double pathLengthMm(const std::vector<Point2>& path) {
  double length = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    length += std::hypot(path[k].x_mm - path[k - 1].x_mm, path[k].y_mm - path[k - 1].y_mm);
  }
  return length;
}

// The smallest distance to a surface along the path, sampled every 10 mm.
double leastClearanceMm(const LikelihoodField& field, const std::vector<Point2>& path) {
  double least = 1e9;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Point2 a = path[k - 1], b = path[k];
    const int steps = static_cast<int>(std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm) / 10.0) + 1;
    for (int s = 0; s <= steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      least = std::min(least, field.distanceMm({a.x_mm + t * (b.x_mm - a.x_mm),
                                                a.y_mm + t * (b.y_mm - a.y_mm)}));
    }
  }
  return least;
}

TEST(PathPlanner, GoesThroughTheOpeningKeepingItsClearance) {
  const world::LabMap map = partitionedRoom(600.0);  // a 1.4 m opening
  const LikelihoodField field(map);
  const PathPlanner planner(field);
  const auto path = planner.plan({-2000, -1000}, {2000, -1000});
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->front().x_mm, -2000);
  EXPECT_EQ(path->back().x_mm, 2000);
  // Through the opening: some waypoint above the partition's end plus the clearance.
  bool through = false;
  for (const Point2& p : *path) through = through || (std::abs(p.x_mm) < 400 && p.y_mm > 900);
  EXPECT_TRUE(through);
  EXPECT_GE(leastClearanceMm(field, *path), PlannerParams{}.clearance_mm - field.cellMm());
  // Not much longer than the two straight legs via the opening's middle (1300 mm up).
  const double via_opening = 2 * std::hypot(2000.0, 1300.0 + 1000.0);
  EXPECT_LT(pathLengthMm(*path), 1.1 * via_opening);
  // A few corners, not a staircase of cells.
  EXPECT_LE(path->size(), 8u);
}

TEST(PathPlanner, FindsNoWayThroughAnOpeningNarrowerThanTheRobot) {
  const world::LabMap map = partitionedRoom(1500.0);  // a 0.5 m opening: the robot is 0.74 m
  const LikelihoodField field(map);
  const PathPlanner planner(field);
  EXPECT_FALSE(planner.plan({-2000, -1000}, {2000, -1000}).has_value());
  // The same side is still reachable.
  EXPECT_TRUE(planner.plan({-2000, -1000}, {-1000, 1000}).has_value());
}

TEST(PathPlanner, LeadsARobotStandingByAWallOutOfIt) {
  const world::LabMap map = partitionedRoom(600.0);
  const LikelihoodField field(map);
  const PathPlanner planner(field);
  EXPECT_FALSE(planner.isFree({-2900, -1000}));
  const auto path = planner.plan({-2900, -1000}, {-1500, 0});
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->back().y_mm, 0);
}

TEST(PathPlanner, RefusesAGoalInsideTheClearance) {
  const world::LabMap map = partitionedRoom(600.0);
  const LikelihoodField field(map);
  const PathPlanner planner(field);
  EXPECT_FALSE(planner.plan({-2000, -1000}, {2950, 0}).has_value());
}

// The default lab: from the robot's home to the green rectangle's centre, around the furniture.
TEST(PathPlanner, PlansFromHomeToTheGreenRectangleInTheDefaultLab) {
  const world::LabMap map = world::loadMap(std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map");
  ASSERT_TRUE(map.home && map.green);
  const LikelihoodField field(map);
  const PathPlanner planner(field);
  const Point2 green = map.green->area.center;
  const auto path = planner.plan({map.home->x_mm, map.home->y_mm}, green);
  ASSERT_TRUE(path.has_value());
  EXPECT_GE(leastClearanceMm(field, std::vector<Point2>(path->begin() + 1, path->end())),
            PlannerParams{}.clearance_mm - field.cellMm());
}

TEST(PathPlanner, KeepsItsClearanceFromAForbiddenLineAsFromAWall) {
  // No partition, but a forbidden line where it stood: the way through the opening, not straight.
  world::LabMap map = partitionedRoom(-2000.0);
  map.walls.pop_back();
  map.forbidden_lines.push_back({{0, -2000}, {0, 600}});
  const LikelihoodField field(planningMap(map));
  const PathPlanner planner(field, {}, map.forbidden_areas);
  const auto path = planner.plan({-2000, -1000}, {2000, -1000});
  ASSERT_TRUE(path.has_value());
  bool through = false;
  for (const Point2& p : *path) through = through || (std::abs(p.x_mm) < 400 && p.y_mm > 900);
  EXPECT_TRUE(through);
  EXPECT_GE(leastClearanceMm(field, *path), PlannerParams{}.clearance_mm - field.cellMm());
  // The sonar's field knows nothing of it: straight across is clear there.
  const LikelihoodField echoes(map);
  EXPECT_GT(echoes.distanceMm({0, -1000}), 900.0);
}

TEST(PathPlanner, GoesRoundAForbiddenAreaAndNeverIntoIt) {
  world::LabMap map = partitionedRoom(-2000.0);
  map.walls.pop_back();
  world::OrientedBox area;
  area.center = {0, -500};
  area.length_mm = 800;
  area.width_mm = 2000;
  map.forbidden_areas.push_back(area);
  const LikelihoodField field(planningMap(map));
  const PathPlanner planner(field, {}, map.forbidden_areas);
  const auto path = planner.plan({-2000, -500}, {2000, -500});
  ASSERT_TRUE(path.has_value());
  // Round it, its edges kept at the clearance (inflated by the robot's radius).
  EXPECT_GE(leastClearanceMm(field, *path), PlannerParams{}.clearance_mm - field.cellMm());
  for (const Point2& p : *path) EXPECT_FALSE(area.contains(p));
  EXPECT_FALSE(planner.isFree({0, -500}));  // deep inside, far from its edges
  EXPECT_FALSE(planner.plan({-2000, -500}, {0, -500}).has_value());
}

}  // namespace
}  // namespace speedy::controller::nav
