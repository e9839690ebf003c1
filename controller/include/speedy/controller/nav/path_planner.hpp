#pragma once
// A global path on the lab map: A* over a grid of the map's floor, on which a cell is free when
// the robot's body, turning on the spot there, keeps `clearance_mm` from every echoing surface
// (the likelihood field's distances), and cells near the clearance cost more so that paths keep
// to open floor. The path is then shortened to the corners that line-of-sight needs.

#include <optional>
#include <vector>

#include "speedy/controller/nav/likelihood_field.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::controller::nav {

struct PlannerParams {
  double cell_mm = 50.0;
  // The Pioneer 1's half-diagonal (500 x 400 mm body: 320 mm): the circle the body sweeps turning
  // on the spot, plus a margin for the localization's error.
  double clearance_mm = 320.0 + 50.0;
  // Within this distance beyond the clearance a cell's cost rises linearly to `near_cost` extra
  // per mm travelled (keeps paths off walls when there is room).
  double comfort_mm = 300.0;
  double near_cost = 2.0;
};

// The map as the planner must see it: besides what the sonar hears (the likelihood field's
// surfaces), the edges of the obstacles it does not hear and ARIA's forbidden lines and the edges of
// its forbidden areas, as walls. Give the planner the map's forbidden areas as keep-out too.
world::LabMap planningMap(const world::LabMap& map);

class PathPlanner {
 public:
  // `keep_out`: areas the robot's centre must never stand in (forbidden areas), besides the
  // clearance from the field's surfaces.
  PathPlanner(const LikelihoodField& field, PlannerParams params = {},
              std::vector<world::OrientedBox> keep_out = {});

  // True when the robot's centre may stand at `point`.
  bool isFree(world::Point2 point) const;

  // Something the map does not hold (an echo where the path was blocked): a disc of `radius_mm`
  // the body keeps its clearance from too, until clearObstacles().
  void addObstacle(world::Point2 center, double radius_mm);
  void clearObstacles();
  std::size_t obstacleCount() const { return obstacles_.size(); }

  // Waypoints from `from` to `to` (both included), or empty when no free path joins them. A start
  // inside the clearance (the robot close to a wall) leaves it by the shortest way out; a goal
  // inside it has no path.
  std::optional<std::vector<world::Point2>> plan(world::Point2 from, world::Point2 to) const;

 private:
  int cellIndex(int column, int row) const { return row * columns_ + column; }
  world::Point2 cellCentre(int column, int row) const;
  bool segmentFree(world::Point2 a, world::Point2 b) const;

  const LikelihoodField& field_;
  PlannerParams params_;
  world::Point2 origin_;
  int columns_ = 0, rows_ = 0;
  // The distance (mm) from `point` to the nearest surface or added obstacle.
  double clearanceAt(world::Point2 point) const;

  struct Disc {
    world::Point2 center;
    double radius_mm;
  };
  std::vector<Disc> obstacles_;
  std::vector<world::OrientedBox> keep_out_;
  std::vector<float> map_clearance_mm_;  // per cell: distance to the nearest surface of the map
  std::vector<float> clearance_mm_;      // the same with the added obstacles
};

}  // namespace speedy::controller::nav
