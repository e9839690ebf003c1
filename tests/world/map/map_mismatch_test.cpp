#include "speedy/world/map_mismatch.hpp"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "map_test_labs.hpp"
#include "speedy/world/kidnap.hpp"
#include "speedy/world/map_loader.hpp"
#include "speedy/world/robot_footprint.hpp"

namespace speedy::world {
namespace {

namespace fs = std::filesystem;
const fs::path kRepoMaps = fs::path(SPEEDY_SOURCE_DIR) / "maps";

// The distance from `point` to the box's outline or inside (0 inside).
double distanceToBox(Point2 point, const OrientedBox& box) {
  const double heading_rad = box.heading_deg * M_PI / 180.0;
  const double dx = point.x_mm - box.center.x_mm;
  const double dy = point.y_mm - box.center.y_mm;
  const double local_x = std::cos(heading_rad) * dx + std::sin(heading_rad) * dy;
  const double local_y = -std::sin(heading_rad) * dx + std::cos(heading_rad) * dy;
  const double out_x = std::max(0.0, std::abs(local_x) - box.length_mm / 2.0);
  const double out_y = std::max(0.0, std::abs(local_y) - box.width_mm / 2.0);
  return std::hypot(out_x, out_y);
}

double boxToBoxMm(const OrientedBox& a, const OrientedBox& b) {
  double nearest = 1e18;
  for (const Point2 corner : a.corners()) nearest = std::min(nearest, distanceToBox(corner, b));
  for (const Point2 corner : b.corners()) nearest = std::min(nearest, distanceToBox(corner, a));
  return nearest;
}

TEST(MapMismatch, FindsTheDoorsOfTheRepositoryMapsAndNoneInAClosedRoom) {
  const std::vector<Segment> lab = findDoors(loadMap(kRepoMaps / "lab.map"));
  ASSERT_EQ(lab.size(), 1u);
  EXPECT_NEAR(std::min(lab[0].a.x_mm, lab[0].b.x_mm), 6000, 1e-9);
  EXPECT_NEAR(std::max(lab[0].a.x_mm, lab[0].b.x_mm), 6900, 1e-9);
  EXPECT_NEAR(lab[0].a.y_mm, 0, 1e-9);
  EXPECT_NEAR(lab[0].b.y_mm, 0, 1e-9);
  const std::vector<Segment> cluttered = findDoors(loadMap(kRepoMaps / "cluttered.map"));
  ASSERT_EQ(cluttered.size(), 1u);
  EXPECT_NEAR(std::min(cluttered[0].a.x_mm, cluttered[0].b.x_mm), 1000, 1e-9);
  EXPECT_NEAR(std::max(cluttered[0].a.x_mm, cluttered[0].b.x_mm), 1900, 1e-9);
  EXPECT_TRUE(findDoors(testing::walledRoom(0, 0, 4000, 3000)).empty());
  // A wall split with a 2 m gap is an opening, not a door; a 700 mm one is a door.
  LabMap wide = testing::walledRoom(0, 0, 6000, 3000);
  wide.walls[0] = {{0, 0}, {2000, 0}};
  wide.walls.push_back({{4000, 0}, {6000, 0}});
  EXPECT_TRUE(findDoors(wide).empty());
  wide.walls.back() = {{2700, 0}, {6000, 0}};
  EXPECT_EQ(findDoors(wide).size(), 1u);
}

TEST(MapMismatch, MovesFurnitureUpTo300MmAddsBoxesOffTheTapeAndClosesTheDoor) {
  for (const char* name : {"lab.map", "cluttered.map"}) {
    SCOPED_TRACE(name);
    const LabMap map = loadMap(kRepoMaps / name);
    const std::string map_text = writeMap(map);
    const ReachableFloor floor = reachableFromHome(map);
    int moved = 0;
    int boxes = 0;
    for (std::uint64_t index = 0; index < 20; ++index) {
      const MapMismatch mismatch = drawMapMismatch(map, floor, 1, index);
      const LabMap world = mismatchedWorld(map, mismatch);
      ASSERT_EQ(world.obstacles.size(), map.obstacles.size() + mismatch.added_boxes.size());
      for (std::size_t i = 0; i < map.obstacles.size(); ++i) {
        const double shift_mm = std::hypot(
            world.obstacles[i].footprint.center.x_mm - map.obstacles[i].footprint.center.x_mm,
            world.obstacles[i].footprint.center.y_mm - map.obstacles[i].footprint.center.y_mm);
        EXPECT_LE(shift_mm, kMaxFurnitureMoveMm + 1e-9);
        if (shift_mm > 1.0) ++moved;
        EXPECT_EQ(world.obstacles[i].footprint.heading_deg, map.obstacles[i].footprint.heading_deg);
      }
      for (std::size_t i = 0; i < map.distractors.size(); ++i) {
        const double shift_mm = std::hypot(
            world.distractors[i].footprint.center.x_mm - map.distractors[i].footprint.center.x_mm,
            world.distractors[i].footprint.center.y_mm - map.distractors[i].footprint.center.y_mm);
        EXPECT_LE(shift_mm, kMaxFurnitureMoveMm + 1e-9);
        if (!map.distractors[i].solid) {
          EXPECT_EQ(shift_mm, 0.0);  // floor patches stay
        }
      }
      for (const BoxObstacle& box : mismatch.added_boxes) {
        ++boxes;
        EXPECT_TRUE(floor.contains(box.footprint.center));
        EXPECT_GE(distanceToBox({map.home->x_mm, map.home->y_mm}, box.footprint),
                  kBoxClearanceMm + kRobotReachMm - 1.0);
        EXPECT_GE(box.footprint.length_mm, kBoxMinSideMm);
        EXPECT_LE(box.footprint.length_mm, kBoxMaxSideMm);
        EXPECT_GE(boxToBoxMm(box.footprint, map.green->area), kBoxStationClearanceMm - 1.0);
        EXPECT_GE(boxToBoxMm(box.footprint, map.yellow->asBox()), kBoxStationClearanceMm - 1.0);
        for (const BoxObstacle& furniture : world.obstacles) {
          if (&furniture.footprint == &box.footprint || furniture.label == box.label) continue;
          EXPECT_GE(boxToBoxMm(box.footprint, furniture.footprint), kBoxClearanceMm - 1.0)
              << box.label << " near " << furniture.label;
        }
      }
      ASSERT_TRUE(mismatch.closed_door.has_value());
      EXPECT_EQ(world.walls.size(), map.walls.size() + 1);
      // The green rectangle stays reachable from home in the world when it is on the map.
      const ReachableFloor map_home_floor(map, {{map.home->x_mm, map.home->y_mm}});
      const ReachableFloor home_floor(world, {{map.home->x_mm, map.home->y_mm}});
      EXPECT_EQ(home_floor.contains(map.green->area.center),
                map_home_floor.contains(map.green->area.center));
      EXPECT_TRUE(map_home_floor.contains(map.green->area.center));
      // The world is drawn again identically from the same seed and index.
      const MapMismatch again = drawMapMismatch(map, floor, 1, index);
      EXPECT_EQ(writeMap(mismatchedWorld(map, again)), writeMap(world));
    }
    EXPECT_GT(moved, 20 * 5);  // most pieces move
    EXPECT_GE(boxes, 20 * 2);
    // The map itself is untouched.
    EXPECT_EQ(writeMap(map), map_text);
    // Another seed draws another world.
    EXPECT_NE(writeMap(mismatchedWorld(map, drawMapMismatch(map, floor, 2, 0))),
              writeMap(mismatchedWorld(map, drawMapMismatch(map, floor, 1, 0))));
  }
}

TEST(MapMismatch, TheClosedDoorShutsTheRecessOff) {
  const LabMap map = loadMap(kRepoMaps / "lab.map");
  const MapMismatch mismatch = drawMapMismatch(map, reachableFromHome(map), 1, 0);
  const LabMap world = mismatchedWorld(map, mismatch);
  // The robot fits in the door's recess south of the wall on the map, and it is reachable; in the
  // world the door closes it off.
  EXPECT_TRUE(reachableFromHome(map).contains({6450, -400}));
  EXPECT_FALSE(reachableFromHome(world).contains({6450, -400}));
}

TEST(MapMismatch, RefusesAMovedPieceTheMapDoesNotHave) {
  const LabMap map = testing::walledRoom(0, 0, 4000, 3000);
  MapMismatch mismatch;
  mismatch.moved.push_back({MovedFurniture::Kind::kObstacle, 3, "ghost", 10, 0});
  EXPECT_THROW(mismatchedWorld(map, mismatch), std::invalid_argument);
}

TEST(Kidnap, DrawsAFreePoseFromItsOwnStream) {
  const LabMap map = loadMap(kRepoMaps / "lab.map");
  const ReachableFloor floor = reachableFromHome(map);
  const KidnapEvent event = drawKidnap(map, floor, 30.0, 1, 4);
  EXPECT_EQ(event.at_s, 30.0);
  EXPECT_TRUE(floor.contains({event.pose.x_mm, event.pose.y_mm}));
  EXPECT_TRUE(robotFitsAt(map, event.pose, kStartMarginMm));
  const KidnapEvent again = drawKidnap(map, floor, 30.0, 1, 4);
  EXPECT_EQ(again.pose.x_mm, event.pose.x_mm);
  EXPECT_EQ(again.pose.heading_deg, event.pose.heading_deg);
  EXPECT_NE(drawKidnap(map, floor, 30.0, 1, 5).pose.x_mm, event.pose.x_mm);
  EXPECT_THROW(drawKidnap(map, floor, 0.0, 1, 4), std::invalid_argument);
}

}  // namespace
}  // namespace speedy::world
