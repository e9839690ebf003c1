#include "speedy/controller/nav/path_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>

namespace speedy::controller::nav {

world::LabMap planningMap(const world::LabMap& map) {
  world::LabMap planning = map;
  const auto add_edges = [&](const world::OrientedBox& box) {
    const auto corners = box.corners();
    for (std::size_t k = 0; k < corners.size(); ++k) {
      planning.walls.push_back({corners[k], corners[(k + 1) % corners.size()]});
    }
  };
  for (const world::BoxObstacle& obstacle : map.obstacles) {
    if (!obstacle.sonar_reflects) add_edges(obstacle.footprint);
  }
  for (const world::Segment& line : map.forbidden_lines) planning.walls.push_back(line);
  for (const world::OrientedBox& area : map.forbidden_areas) add_edges(area);
  return planning;
}

PathPlanner::PathPlanner(const LikelihoodField& field, PlannerParams params,
                         std::vector<world::OrientedBox> keep_out)
    : field_(field), params_(params), origin_(field.minPos()), keep_out_(std::move(keep_out)) {
  if (!(params_.cell_mm > 0.0) || !(params_.clearance_mm >= 0.0)) {
    throw std::invalid_argument(
        "path planner: cell_mm must be positive, clearance_mm not negative");
  }
  columns_ = static_cast<int>(std::ceil((field.maxPos().x_mm - origin_.x_mm) / params_.cell_mm));
  rows_ = static_cast<int>(std::ceil((field.maxPos().y_mm - origin_.y_mm) / params_.cell_mm));
  clearance_mm_.resize(static_cast<std::size_t>(columns_) * rows_);
  for (int row = 0; row < rows_; ++row) {
    for (int column = 0; column < columns_; ++column) {
      clearance_mm_[cellIndex(column, row)] =
          static_cast<float>(clearanceAt(cellCentre(column, row)));
    }
  }
  map_clearance_mm_ = clearance_mm_;
}

void PathPlanner::addObstacle(world::Point2 center, double radius_mm) {
  obstacles_.push_back({center, radius_mm});
  // Only cells within reach of the disc change: the clearance and the comfort zone around it.
  const double reach_mm = radius_mm + params_.clearance_mm + params_.comfort_mm;
  const int first_column = std::max(
      0, static_cast<int>(std::floor((center.x_mm - reach_mm - origin_.x_mm) / params_.cell_mm)));
  const int last_column = std::min(
      columns_ - 1,
      static_cast<int>(std::floor((center.x_mm + reach_mm - origin_.x_mm) / params_.cell_mm)));
  const int first_row = std::max(
      0, static_cast<int>(std::floor((center.y_mm - reach_mm - origin_.y_mm) / params_.cell_mm)));
  const int last_row = std::min(
      rows_ - 1,
      static_cast<int>(std::floor((center.y_mm + reach_mm - origin_.y_mm) / params_.cell_mm)));
  for (int row = first_row; row <= last_row; ++row) {
    for (int column = first_column; column <= last_column; ++column) {
      const world::Point2 at = cellCentre(column, row);
      const double distance_mm =
          std::max(0.0, std::hypot(at.x_mm - center.x_mm, at.y_mm - center.y_mm) - radius_mm);
      float& clearance = clearance_mm_[cellIndex(column, row)];
      clearance = std::min(clearance, static_cast<float>(distance_mm));
    }
  }
}

void PathPlanner::clearObstacles() {
  obstacles_.clear();
  clearance_mm_ = map_clearance_mm_;
}

double PathPlanner::clearanceAt(world::Point2 point) const {
  for (const world::OrientedBox& area : keep_out_) {
    if (area.contains(point)) return 0.0;
  }
  double clearance_mm = field_.distanceMm(point);
  for (const Disc& disc : obstacles_) {
    clearance_mm = std::min(clearance_mm, std::max(0.0, std::hypot(point.x_mm - disc.center.x_mm,
                                                                   point.y_mm - disc.center.y_mm) -
                                                            disc.radius_mm));
  }
  return clearance_mm;
}

world::Point2 PathPlanner::cellCentre(int column, int row) const {
  return {origin_.x_mm + (column + 0.5) * params_.cell_mm,
          origin_.y_mm + (row + 0.5) * params_.cell_mm};
}

bool PathPlanner::isFree(world::Point2 point) const {
  return clearanceAt(point) >= params_.clearance_mm;
}

bool PathPlanner::segmentFree(world::Point2 a, world::Point2 b) const {
  const double length_mm = std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm);
  const int steps = std::max(1, static_cast<int>(std::ceil(length_mm / (params_.cell_mm / 2))));
  for (int k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    if (!isFree({a.x_mm + t * (b.x_mm - a.x_mm), a.y_mm + t * (b.y_mm - a.y_mm)})) return false;
  }
  return true;
}

std::optional<std::vector<world::Point2>> PathPlanner::plan(world::Point2 from,
                                                            world::Point2 to) const {
  const auto cell_of = [&](world::Point2 p) {
    return std::pair{
        std::clamp(static_cast<int>(std::floor((p.x_mm - origin_.x_mm) / params_.cell_mm)), 0,
                   columns_ - 1),
        std::clamp(static_cast<int>(std::floor((p.y_mm - origin_.y_mm) / params_.cell_mm)), 0,
                   rows_ - 1)};
  };
  if (!isFree(to)) return std::nullopt;
  const auto [start_column, start_row] = cell_of(from);
  const auto [goal_column, goal_row] = cell_of(to);
  const int start = cellIndex(start_column, start_row);
  const int goal = cellIndex(goal_column, goal_row);
  // A cell may be entered when it is free, or (leaving a start inside the clearance) when it is
  // no closer to the surfaces than the cell it is entered from.
  const auto cost_per_mm = [&](int cell) {
    const double beyond = clearance_mm_[cell] - params_.clearance_mm;
    if (beyond >= params_.comfort_mm) return 1.0;
    return 1.0 + params_.near_cost * (1.0 - std::max(0.0, beyond) / params_.comfort_mm);
  };
  std::vector<double> cost(clearance_mm_.size(), std::numeric_limits<double>::infinity());
  std::vector<int> parent(clearance_mm_.size(), -1);
  using Entry = std::pair<double, int>;  // estimated total, cell
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const auto heuristic = [&](int cell) {
    const int column = cell % columns_, row = cell / columns_;
    return params_.cell_mm * std::hypot(column - goal_column, row - goal_row);
  };
  cost[start] = 0.0;
  open.emplace(heuristic(start), start);
  while (!open.empty()) {
    const auto [estimate, cell] = open.top();
    open.pop();
    if (cell == goal) break;
    if (estimate - heuristic(cell) > cost[cell] + 1e-9) continue;  // a stale entry
    const int column = cell % columns_, row = cell / columns_;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int next_column = column + dx, next_row = row + dy;
        if (next_column < 0 || next_row < 0 || next_column >= columns_ || next_row >= rows_) {
          continue;
        }
        const int next = cellIndex(next_column, next_row);
        const bool free = clearance_mm_[next] >= params_.clearance_mm;
        const bool leaving = clearance_mm_[cell] < params_.clearance_mm &&
                             clearance_mm_[next] >= clearance_mm_[cell];
        if (!free && !leaving) continue;
        const double step_mm = params_.cell_mm * std::hypot(dx, dy);
        const double next_cost = cost[cell] + step_mm * cost_per_mm(next);
        if (next_cost < cost[next]) {
          cost[next] = next_cost;
          parent[next] = cell;
          open.emplace(next_cost + heuristic(next), next);
        }
      }
    }
  }
  if (!std::isfinite(cost[goal])) return std::nullopt;
  std::vector<world::Point2> cells;
  for (int cell = goal; cell != start; cell = parent[cell]) {
    cells.push_back(cellCentre(cell % columns_, cell / columns_));
  }
  std::reverse(cells.begin(), cells.end());
  // Shortcut: from each kept point, jump to the farthest later point in plain sight.
  std::vector<world::Point2> path{from};
  cells.push_back(to);
  std::size_t at = 0;
  while (at < cells.size()) {
    std::size_t farthest = at;
    for (std::size_t k = cells.size(); k-- > at;) {
      if (segmentFree(path.back(), cells[k])) {
        farthest = k;
        break;
      }
    }
    path.push_back(cells[farthest]);
    at = farthest + 1;
  }
  return path;
}

}  // namespace speedy::controller::nav
