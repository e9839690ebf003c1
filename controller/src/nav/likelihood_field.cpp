#include "speedy/controller/nav/likelihood_field.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace speedy::controller::nav {
namespace {

// The surfaces the sonar hears, as segments.
std::vector<world::Segment> echoingSurfaces(const world::LabMap& map) {
  std::vector<world::Segment> surfaces = map.walls;
  const auto add_box = [&](const world::OrientedBox& box) {
    const auto corners = box.corners();
    for (std::size_t k = 0; k < corners.size(); ++k) {
      surfaces.push_back({corners[k], corners[(k + 1) % corners.size()]});
    }
  };
  for (const world::BoxObstacle& obstacle : map.obstacles) {
    if (obstacle.sonar_reflects) add_box(obstacle.footprint);
  }
  for (const world::Distractor& distractor : map.distractors) {
    if (distractor.solid) add_box(distractor.footprint);
  }
  if (map.dock) {
    for (const world::OrientedBox& guide : map.dock->guides) add_box(guide);
    for (const world::OrientedBox& stop : map.dock->end_stops) add_box(stop);
    add_box(map.dock->base);
  }
  return surfaces;
}

}  // namespace

double distanceToBoxMm(const world::OrientedBox& box, world::Point2 point) {
  const double heading_rad = box.heading_deg * std::numbers::pi / 180.0;
  const double dx = point.x_mm - box.center.x_mm, dy = point.y_mm - box.center.y_mm;
  const double along = std::cos(heading_rad) * dx + std::sin(heading_rad) * dy;
  const double across = -std::sin(heading_rad) * dx + std::cos(heading_rad) * dy;
  return std::hypot(std::max(0.0, std::abs(along) - box.length_mm / 2),
                    std::max(0.0, std::abs(across) - box.width_mm / 2));
}

LikelihoodField::LikelihoodField(const world::LabMap& map, double cell_mm, std::size_t max_cells)
    : origin_(map.min_pos), end_(map.max_pos), cell_mm_(cell_mm) {
  const double width_mm = map.max_pos.x_mm - map.min_pos.x_mm;
  const double height_mm = map.max_pos.y_mm - map.min_pos.y_mm;
  if (!(cell_mm > 0.0) || !(width_mm > 0.0) || !(height_mm > 0.0)) {
    throw std::invalid_argument(
        "likelihood field: the map's bounds hold no floor (MinPos " +
        std::to_string(map.min_pos.x_mm) + " " + std::to_string(map.min_pos.y_mm) + ", MaxPos " +
        std::to_string(map.max_pos.x_mm) + " " + std::to_string(map.max_pos.y_mm) + ")");
  }
  const double cells = (std::ceil(width_mm / cell_mm) + 1) * (std::ceil(height_mm / cell_mm) + 1);
  if (cells > static_cast<double>(max_cells)) {
    throw std::invalid_argument("likelihood field: the map's bounds (" + std::to_string(width_mm) +
                                " x " + std::to_string(height_mm) + " mm) need more than " +
                                std::to_string(max_cells) + " cells of " + std::to_string(cell_mm) +
                                " mm");
  }
  // One cell more than the bounds need, so that a wall on the upper bound is on the grid.
  columns_ = static_cast<int>(std::ceil(width_mm / cell_mm)) + 1;
  rows_ = static_cast<int>(std::ceil(height_mm / cell_mm)) + 1;
  // Surfaces drawn as zero-valued cells (a one-cell line) on a free (255) grid, then the distance
  // of every cell centre to the nearest surface cell.
  cv::Mat free_cells(rows_, columns_, CV_8UC1, cv::Scalar(255));
  const auto cell_of = [&](world::Point2 point) {
    return cv::Point(static_cast<int>(std::floor((point.x_mm - origin_.x_mm) / cell_mm_)),
                     static_cast<int>(std::floor((point.y_mm - origin_.y_mm) / cell_mm_)));
  };
  for (const world::Segment& surface : echoingSurfaces(map)) {
    cv::line(free_cells, cell_of(surface.a), cell_of(surface.b), cv::Scalar(0), 1, cv::LINE_4);
  }
  cv::Mat distance_cells;
  cv::distanceTransform(free_cells, distance_cells, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  distance_mm_.resize(static_cast<std::size_t>(rows_) * columns_);
  for (int row = 0; row < rows_; ++row) {
    for (int column = 0; column < columns_; ++column) {
      distance_mm_[static_cast<std::size_t>(row) * columns_ + column] =
          distance_cells.at<float>(row, column) * static_cast<float>(cell_mm_);
    }
  }
}

bool LikelihoodField::operator==(const LikelihoodField& other) const {
  return origin_.x_mm == other.origin_.x_mm && origin_.y_mm == other.origin_.y_mm &&
         end_.x_mm == other.end_.x_mm && end_.y_mm == other.end_.y_mm &&
         cell_mm_ == other.cell_mm_ && columns_ == other.columns_ && rows_ == other.rows_ &&
         distance_mm_ == other.distance_mm_;
}

double LikelihoodField::distanceMm(world::Point2 point) const {
  const int column = std::clamp(
      static_cast<int>(std::floor((point.x_mm - origin_.x_mm) / cell_mm_)), 0, columns_ - 1);
  const int row = std::clamp(static_cast<int>(std::floor((point.y_mm - origin_.y_mm) / cell_mm_)),
                             0, rows_ - 1);
  // Beyond the bounds: the way back to them counts too.
  const double outside_x_mm = std::max({0.0, origin_.x_mm - point.x_mm, point.x_mm - end_.x_mm});
  const double outside_y_mm = std::max({0.0, origin_.y_mm - point.y_mm, point.y_mm - end_.y_mm});
  const double grid_mm = distance_mm_[static_cast<std::size_t>(row) * columns_ + column];
  // Within the bounds (the rays' usual case) there is no way back: std::hypot, dear in the ray
  // casts of every particle's every reading, would add 0.
  if (outside_x_mm == 0.0 && outside_y_mm == 0.0) return grid_mm;
  return grid_mm + std::hypot(outside_x_mm, outside_y_mm);
}

double LikelihoodField::rayMm(world::Point2 origin, double dx, double dy, double reach_mm) const {
  const double min_step_mm = 0.4 * cell_mm_;
  double along_mm = 0.0;
  while (along_mm < reach_mm) {
    const double distance_mm =
        distanceMm({origin.x_mm + dx * along_mm, origin.y_mm + dy * along_mm});
    // Only a surface cell itself is nearer than half a cell.
    if (distance_mm < 0.5 * cell_mm_) return along_mm;
    // The grid's distance is a cell centre's, to a surface cell's centre: less the point's and the
    // surface's offsets from their centres (under 0.71 cells each) the way is clear; a step of
    // 1.2 cells less ends at most 0.22 cells inside a surface cell.
    along_mm += std::max(distance_mm - 1.2 * cell_mm_, min_step_mm);
  }
  return reach_mm;
}

}  // namespace speedy::controller::nav
