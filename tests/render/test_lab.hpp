#pragma once
// A small lab built in code for the render tests: a 5 m x 4 m room with a door gap, the green
// rectangle, the yellow strip into a docking station on the top wall, two boxes and two
// distractors. Built here rather than loaded so that the tests know every coordinate.
//
//   y = 4000  +--------------[dock]--------------+
//             |  desk          |                 |
//             |                | yellow strip    |
//   door gap  |             [green] (2500, 2470) |
//             |                        yellow box|
//             |  green mat               cabinet |
//   y = 0     +----------------------------------+
//           x = 0                              x = 5000

#include <filesystem>

#include "speedy/world/dock_geometry.hpp"
#include "speedy/world/lab_map.hpp"
#include "speedy/world/map_loader.hpp"

namespace speedy::render::testlab {

inline constexpr double kGreenCenterX = 2500.0;
inline constexpr double kGreenCenterY = 2470.0;

inline world::LabMap testLab() {
  world::LabMap map;
  map.source = "test-lab";
  map.min_pos = {0.0, 0.0};
  map.max_pos = {5000.0, 4000.0};
  map.walls = {
      {{0, 0}, {5000, 0}},    {{5000, 0}, {5000, 4000}}, {{5000, 4000}, {0, 4000}},
      {{0, 4000}, {0, 2400}}, {{0, 1600}, {0, 0}},  // door gap from y 1600 to 2400
  };
  world::BoxObstacle desk;
  desk.label = "desk";
  desk.footprint = {{800, 3500}, 0.0, 1200.0, 600.0};
  desk.height_mm = 750.0;
  desk.color = {150, 110, 70};
  world::BoxObstacle cabinet;
  cabinet.label = "cabinet";
  cabinet.footprint = {{4500, 1000}, 0.0, 500.0, 400.0};
  cabinet.height_mm = 1200.0;
  cabinet.color = {120, 125, 135};
  map.obstacles = {desk, cabinet};

  world::Distractor mat;
  mat.label = "green mat";
  mat.footprint = {{1000, 1000}, 20.0, 400.0, 300.0};
  mat.color = {40, 170, 70};
  world::Distractor yellow_box;
  yellow_box.label = "yellow box";
  yellow_box.footprint = {{4000, 2500}, 0.0, 300.0, 300.0};
  yellow_box.height_mm = 300.0;
  yellow_box.color = {220, 190, 40};
  yellow_box.solid = true;
  map.distractors = {mat, yellow_box};

  world::GreenTape green;
  green.area = {{kGreenCenterX, kGreenCenterY}, 0.0, 420.0, 180.0};
  map.green = green;
  world::YellowStrip yellow;
  yellow.start = {kGreenCenterX, kGreenCenterY};
  yellow.end = {kGreenCenterX, 3950.0};
  map.yellow = yellow;

  world::DockStation dock;
  dock.contact_pose = {kGreenCenterX, 3850.0, 90.0};
  world::deriveDockGeometry(dock);
  map.dock = dock;
  map.home = robot::Pose2D{2500.0, 800.0, 90.0};
  return map;
}

// The project's default lab, maps/lab.map.
inline world::LabMap loadDefaultLab() {
  return world::loadMap(std::filesystem::path(SPEEDY_SOURCE_DIR) / "maps" / "lab.map");
}

}  // namespace speedy::render::testlab
