#pragma once
// The lab as the sonar hears it, for localization: the distance from any floor point to the nearest
// surface that returns an echo (walls, the solid obstacles, the charging station's rails, end stops
// and body), on a grid over the map's bounds, computed once from the map (OpenCV's exact Euclidean
// distance transform; surfaces drawn 4-connected, so that no ray slips between the cells of a
// diagonal one). Floor tape and distractors lying flat on the floor return no echo and are not
// in it.

#include <vector>

#include "speedy/world/lab_map.hpp"

namespace speedy::controller::nav {

// Distance (mm) from `point` to the box (0 inside).
double distanceToBoxMm(const world::OrientedBox& box, world::Point2 point);

class LikelihoodField {
 public:
  // Throws std::invalid_argument naming the map's bounds when they hold no floor, or when the grid
  // would exceed `max_cells` (a map of 1 km square at 50 mm cells is 400 million cells).
  explicit LikelihoodField(const world::LabMap& map, double cell_mm = 50.0,
                           std::size_t max_cells = 20'000'000);

  // The distance (mm) from `point` to the nearest echoing surface, to within half a cell; outside
  // the map's bounds, the distance back to the bounds plus the distance there.
  double distanceMm(world::Point2 point) const;
  // How far a ray from `origin` along the unit direction (dx, dy) runs before it meets an echoing
  // surface, to within about half a cell; `reach_mm` when it meets none that near. Sphere tracing
  // on the distance grid (each step as long as the way is known to be clear, at least 0.4 cells,
  // thinner than any drawn surface).
  double rayMm(world::Point2 origin, double dx, double dy, double reach_mm) const;

  double cellMm() const { return cell_mm_; }
  // The map's bounds.
  world::Point2 minPos() const { return origin_; }
  world::Point2 maxPos() const { return end_; }
  int columns() const { return columns_; }
  int rows() const { return rows_; }
  // The same grid over the same bounds, every cell's distance the same.
  bool operator==(const LikelihoodField& other) const;

 private:
  world::Point2 origin_;  // the map's bounds
  world::Point2 end_;
  double cell_mm_;
  int columns_ = 0, rows_ = 0;
  std::vector<float> distance_mm_;  // row-major, rows along y
};

}  // namespace speedy::controller::nav
