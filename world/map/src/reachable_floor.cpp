#include "speedy/world/reachable_floor.hpp"

#include <cmath>
#include <deque>
#include <stdexcept>

#include "speedy/world/robot_footprint.hpp"

namespace speedy::world {

ReachableFloor::ReachableFloor(const LabMap& map, const std::vector<Point2>& seeds, double cell_mm)
    : origin_(map.min_pos), cell_mm_(cell_mm) {
  if (!(map.max_pos.x_mm > map.min_pos.x_mm && map.max_pos.y_mm > map.min_pos.y_mm)) {
    throw std::invalid_argument(map.source +
                                ": the map has no bounds (MinPos/MaxPos) to draw floor in");
  }
  if (!(cell_mm > 0.0)) throw std::invalid_argument("reachable floor: cell size must be positive");
  if (seeds.empty())
    throw std::invalid_argument(map.source + ": no seed point for the reachable floor");
  // In doubles first: the grid's size is checked before anything is cast or allocated.
  const double columns = std::ceil((map.max_pos.x_mm - map.min_pos.x_mm) / cell_mm);
  const double rows = std::ceil((map.max_pos.y_mm - map.min_pos.y_mm) / cell_mm);
  if (!(columns * rows <= static_cast<double>(kMaxReachableFloorCells))) {
    throw std::invalid_argument(
        map.source + ": the map's bounds (" + std::to_string(map.min_pos.x_mm) + ", " +
        std::to_string(map.min_pos.y_mm) + ") .. (" + std::to_string(map.max_pos.x_mm) + ", " +
        std::to_string(map.max_pos.y_mm) + ") mm make a reachable-floor grid of " +
        std::to_string(columns) + " x " + std::to_string(rows) + " cells of " +
        std::to_string(cell_mm) + " mm, more than the " + std::to_string(kMaxReachableFloorCells) +
        " allowed");
  }
  columns_ = static_cast<int>(columns);
  rows_ = static_cast<int>(rows);
  reachable_.assign(static_cast<std::size_t>(columns_) * rows_, 0);

  // 0 not yet looked at, 1 reachable, 2 blocked.
  std::vector<char> state(reachable_.size(), 0);
  auto index = [this](int column, int row) {
    return static_cast<std::size_t>(row) * columns_ + column;
  };
  auto passable = [&](int column, int row) {
    const double x_mm = origin_.x_mm + (column + 0.5) * cell_mm_;
    const double y_mm = origin_.y_mm + (row + 0.5) * cell_mm_;
    return robotFitsAt(map, {x_mm, y_mm, 0.0}, 0.0) || robotFitsAt(map, {x_mm, y_mm, 90.0}, 0.0);
  };
  std::deque<std::pair<int, int>> frontier;
  for (const Point2& seed : seeds) {
    const double seed_column = std::floor((seed.x_mm - origin_.x_mm) / cell_mm_);
    const double seed_row = std::floor((seed.y_mm - origin_.y_mm) / cell_mm_);
    if (!(seed_column >= 0 && seed_column < columns_ && seed_row >= 0 && seed_row < rows_)) {
      throw std::invalid_argument(map.source + ": reachable-floor seed (" +
                                  std::to_string(seed.x_mm) + ", " + std::to_string(seed.y_mm) +
                                  ") lies outside the map's bounds");
    }
    const int column = static_cast<int>(seed_column);
    const int row = static_cast<int>(seed_row);
    // A seed's own cell counts even where the robot does not fit at its centre (the green
    // rectangle's centre is on the floor, the robot may stand a little off it).
    if (state[index(column, row)] == 0) {
      state[index(column, row)] = 1;
      frontier.emplace_back(column, row);
    }
  }
  constexpr int kSteps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  while (!frontier.empty()) {
    const auto [column, row] = frontier.front();
    frontier.pop_front();
    for (const auto& step : kSteps) {
      const int next_column = column + step[0];
      const int next_row = row + step[1];
      if (next_column < 0 || next_column >= columns_ || next_row < 0 || next_row >= rows_) continue;
      char& next = state[index(next_column, next_row)];
      if (next != 0) continue;
      next = passable(next_column, next_row) ? 1 : 2;
      if (next == 1) frontier.emplace_back(next_column, next_row);
    }
  }
  for (std::size_t cell = 0; cell < state.size(); ++cell) {
    reachable_[cell] = state[cell] == 1;
    reachable_cells_ += reachable_[cell];
  }
}

bool ReachableFloor::contains(Point2 point) const {
  const double column = std::floor((point.x_mm - origin_.x_mm) / cell_mm_);
  const double row = std::floor((point.y_mm - origin_.y_mm) / cell_mm_);
  if (column < 0 || column >= columns_ || row < 0 || row >= rows_) return false;
  return reachable_[static_cast<std::size_t>(row) * columns_ + static_cast<std::size_t>(column)] !=
         0;
}

ReachableFloor reachableFromHome(const LabMap& map) {
  std::vector<Point2> seeds;
  if (map.home) seeds.push_back({map.home->x_mm, map.home->y_mm});
  if (map.green) seeds.push_back(map.green->area.center);
  if (seeds.empty()) {
    throw std::invalid_argument(map.source +
                                ": the map has neither a RobotHome nor a green rectangle to tell "
                                "the room's floor from the floor outside it");
  }
  return ReachableFloor(map, seeds);
}

robot::Pose2D sampleFreePose(const LabMap& map, const ReachableFloor& floor, double margin_mm,
                             std::mt19937_64& random, const std::string& what) {
  std::uniform_real_distribution<double> x_mm(map.min_pos.x_mm, map.max_pos.x_mm);
  std::uniform_real_distribution<double> y_mm(map.min_pos.y_mm, map.max_pos.y_mm);
  std::uniform_real_distribution<double> heading_deg(-180.0, 180.0);
  for (int draw = 0; draw < kMaxFreePoseDraws; ++draw) {
    const robot::Pose2D pose{x_mm(random), y_mm(random), heading_deg(random)};
    if (floor.contains({pose.x_mm, pose.y_mm}) && robotFitsAt(map, pose, margin_mm)) return pose;
  }
  throw std::invalid_argument(map.source + ": no free floor found for " + what);
}

}  // namespace speedy::world
