#pragma once
// The floor the robot can drive to from inside the room. A map's bounds often hold floor outside
// its walls (lab.map's bounds reach 750 mm south of the room for the door's recess), where the robot
// fits but could never have come from; start poses are drawn from this floor only.

#include <cstddef>
#include <random>
#include <string>
#include <vector>

#include "speedy/world/lab_map.hpp"

namespace speedy::world {

// The most cells a reachable-floor grid may have (a 200 m x 200 m map at 100 mm cells), so that a
// map with huge bounds fails with a clear error instead of allocating gigabytes.
inline constexpr std::size_t kMaxReachableFloorCells = 4'000'000;

class ReachableFloor {
 public:
  // Flood-fills a grid of `cell_mm` cells over the map's bounds from the cells of `seeds`: a cell
  // joins when the robot fits at its centre (robotFitsAt, no margin, heading 0 or 90 deg) and it
  // touches a joined cell on a side. Throws std::invalid_argument when the map has no bounds, a
  // seed lies outside them, there are no seeds, or the grid would exceed kMaxReachableFloorCells.
  ReachableFloor(const LabMap& map, const std::vector<Point2>& seeds, double cell_mm = 100.0);

  // True when `point` lies in a reachable cell.
  bool contains(Point2 point) const;
  std::size_t reachableCellCount() const { return reachable_cells_; }
  double cellMm() const { return cell_mm_; }

 private:
  Point2 origin_;
  double cell_mm_;
  int columns_ = 0, rows_ = 0;
  std::vector<char> reachable_;  // row-major, rows along y
  std::size_t reachable_cells_ = 0;
};

// The floor reachable from the map's RobotHome and from the green rectangle's centre (the robot
// must get there to dock), whichever the map has. Throws std::invalid_argument naming the map when
// it has neither, or no bounds.
ReachableFloor reachableFromHome(const LabMap& map);

// A pose drawn uniformly over `floor` inside the map's bounds, the robot's footprint clear of
// everything by `margin_mm` (robotFitsAt), with a uniform heading, by rejection sampling from
// `random` (x, y, heading per draw). Throws std::invalid_argument naming the map and `what` (e.g.
// "a start pose") when no draw fits in kMaxFreePoseDraws.
inline constexpr int kMaxFreePoseDraws = 100000;
// The margin a start or kidnap pose keeps from everything.
inline constexpr double kStartMarginMm = 50.0;
robot::Pose2D sampleFreePose(const LabMap& map, const ReachableFloor& floor, double margin_mm,
                             std::mt19937_64& random, const std::string& what);

}  // namespace speedy::world
