#include "speedy/engine/lab_plot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace speedy::engine {

namespace {

cv::Scalar bgr(const world::RgbColor& color) { return cv::Scalar(color.b, color.g, color.r); }

// The asked scale, or a smaller one at which the map's area holds at most kMaxLabPlotPixels.
double boundedScale(const world::LabMap& map, double scale_px_per_mm) {
  const double width_mm = std::max(map.max_pos.x_mm - map.min_pos.x_mm, 1.0);
  const double height_mm = std::max(map.max_pos.y_mm - map.min_pos.y_mm, 1.0);
  const double pixels = width_mm * height_mm * scale_px_per_mm * scale_px_per_mm;
  if (pixels <= kMaxLabPlotPixels) return scale_px_per_mm;
  return std::sqrt(kMaxLabPlotPixels / (width_mm * height_mm));
}

}  // namespace

LabPlot::LabPlot(const world::LabMap& map, double scale_px_per_mm)
    : scale_px_per_mm_(boundedScale(map, scale_px_per_mm)),
      min_x_mm_(map.min_pos.x_mm),
      max_y_mm_(map.max_pos.y_mm) {
  map_width_px_ =
      static_cast<int>(std::ceil((map.max_pos.x_mm - map.min_pos.x_mm) * scale_px_per_mm_));
  map_height_px_ =
      static_cast<int>(std::ceil((map.max_pos.y_mm - map.min_pos.y_mm) * scale_px_per_mm_));
  const int width = map_width_px_ + kLeftPx + kRightPx;
  const int height = map_height_px_ + kTopPx + kAxisPx + kLegendPx;
  image_ = cv::Mat(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  drawMap(map);
  drawAxes(map);
}

cv::Point LabPlot::toPixel(double x_mm, double y_mm) const {
  return {static_cast<int>(std::lround((x_mm - min_x_mm_) * scale_px_per_mm_)) + kLeftPx,
          static_cast<int>(std::lround((max_y_mm_ - y_mm) * scale_px_per_mm_)) + kTopPx};
}

void LabPlot::drawAxes(const world::LabMap& map) {
  const cv::Scalar ink(40, 40, 40);
  const cv::Rect area(kLeftPx, kTopPx, map_width_px_, map_height_px_);
  cv::rectangle(image_, area, cv::Scalar(180, 180, 180), 1);
  const double span_m =
      std::max(map.max_pos.x_mm - map.min_pos.x_mm, map.max_pos.y_mm - map.min_pos.y_mm) / 1000.0;
  const double step_m = niceTickStep(span_m);
  auto label = [&](double value_m) {
    return fmt::format("{:g}", std::abs(value_m) < step_m * 1e-6 ? 0.0 : value_m);
  };
  for (double x_m = std::ceil(map.min_pos.x_mm / 1000.0 / step_m) * step_m;
       x_m <= map.max_pos.x_mm / 1000.0 + 1e-9; x_m += step_m) {
    const cv::Point at(toPixel(x_m * 1000.0, 0.0).x, area.y + area.height);
    cv::line(image_, at, at + cv::Point(0, 5), ink, 1);
    const std::string text = label(x_m);
    cv::putText(image_, text, at + cv::Point(-4 * static_cast<int>(text.size()), 19),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  }
  for (double y_m = std::ceil(map.min_pos.y_mm / 1000.0 / step_m) * step_m;
       y_m <= map.max_pos.y_mm / 1000.0 + 1e-9; y_m += step_m) {
    const cv::Point at(area.x, toPixel(0.0, y_m * 1000.0).y);
    cv::line(image_, at, at - cv::Point(5, 0), ink, 1);
    const std::string text = label(y_m);
    cv::putText(image_, text, at - cv::Point(10 + 8 * static_cast<int>(text.size()), -4),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  }
  cv::putText(image_, "x (m)", cv::Point(area.x + area.width - 40, area.y + area.height + 34),
              cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  cv::putText(image_, "y (m)", cv::Point(4, kTopPx - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1,
              cv::LINE_AA);
}

void LabPlot::drawMap(const world::LabMap& map) {
  auto fill_box = [&](const world::OrientedBox& box, const cv::Scalar& color) {
    std::vector<cv::Point> polygon;
    for (const world::Point2& corner : box.corners())
      polygon.push_back(toPixel(corner.x_mm, corner.y_mm));
    cv::fillConvexPoly(image_, polygon, color, cv::LINE_AA);
  };
  if (map.green) fill_box(map.green->area, bgr(map.green->color));
  if (map.yellow) fill_box(map.yellow->asBox(), bgr(map.yellow->color));
  for (const world::Distractor& distractor : map.distractors)
    fill_box(distractor.footprint, bgr(distractor.color));
  for (const world::BoxObstacle& obstacle : map.obstacles)
    fill_box(obstacle.footprint, cv::Scalar(120, 120, 120));
  if (map.dock) {
    for (const world::OrientedBox& guide : map.dock->guides)
      fill_box(guide, cv::Scalar(60, 60, 60));
    for (const world::OrientedBox& stop : map.dock->end_stops)
      fill_box(stop, cv::Scalar(0, 0, 160));
    fill_box(map.dock->base, cv::Scalar(90, 90, 90));
    fill_box(map.dock->contacts, cv::Scalar(0, 140, 255));
  }
  for (const world::Segment& wall : map.walls) {
    cv::line(image_, toPixel(wall.a.x_mm, wall.a.y_mm), toPixel(wall.b.x_mm, wall.b.y_mm),
             cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  }
}

void LabPlot::drawPath(const std::vector<robot::Pose2D>& path,
                       const std::vector<cv::Scalar>& colors_bgr) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    const cv::Scalar& color = i < colors_bgr.size() ? colors_bgr[i] : cv::Scalar(0, 0, 0);
    cv::line(image_, toPixel(path[i - 1].x_mm, path[i - 1].y_mm),
             toPixel(path[i].x_mm, path[i].y_mm), color, 2, cv::LINE_AA);
  }
}

void LabPlot::drawPolyline(const std::vector<world::Point2>& points, const cv::Scalar& color_bgr,
                           int thickness_px) {
  for (std::size_t i = 1; i < points.size(); ++i) {
    cv::line(image_, toPixel(points[i - 1].x_mm, points[i - 1].y_mm),
             toPixel(points[i].x_mm, points[i].y_mm), color_bgr, thickness_px, cv::LINE_AA);
  }
}

void LabPlot::drawDashedPolyline(const std::vector<world::Point2>& points,
                                 const cv::Scalar& color_bgr) {
  // Dashes of kDashMm, as long gaps, along the whole line (a dash may turn a corner).
  constexpr double kDashMm = 100.0;
  double along_mm = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const world::Point2 a = points[i - 1];
    const world::Point2 b = points[i];
    const double length_mm = std::hypot(b.x_mm - a.x_mm, b.y_mm - a.y_mm);
    double at_mm = 0.0;
    while (at_mm < length_mm) {
      const double phase_mm = std::fmod(along_mm + at_mm, 2.0 * kDashMm);
      const double step_mm =
          std::min(length_mm - at_mm, (phase_mm < kDashMm ? kDashMm : 2.0 * kDashMm) - phase_mm);
      if (phase_mm < kDashMm) {
        const double from = at_mm / length_mm;
        const double to = (at_mm + step_mm) / length_mm;
        cv::line(image_,
                 toPixel(a.x_mm + from * (b.x_mm - a.x_mm), a.y_mm + from * (b.y_mm - a.y_mm)),
                 toPixel(a.x_mm + to * (b.x_mm - a.x_mm), a.y_mm + to * (b.y_mm - a.y_mm)),
                 color_bgr, 1, cv::LINE_AA);
      }
      at_mm += step_mm;
    }
    along_mm += length_mm;
  }
}

void LabPlot::drawRobot(const robot::Pose2D& pose, const cv::Scalar& color_bgr) {
  world::OrientedBox footprint;
  footprint.center = {pose.x_mm, pose.y_mm};
  footprint.heading_deg = pose.heading_deg;
  footprint.length_mm = 500.0;
  footprint.width_mm = 400.0;
  std::vector<cv::Point> polygon;
  for (const world::Point2& corner : footprint.corners())
    polygon.push_back(toPixel(corner.x_mm, corner.y_mm));
  cv::polylines(image_, polygon, true, color_bgr, 1, cv::LINE_AA);
}

void LabPlot::drawMarker(const robot::Pose2D& pose, const cv::Scalar& color_bgr,
                         const std::string& label) {
  const cv::Point centre = toPixel(pose.x_mm, pose.y_mm);
  const double heading_rad = pose.heading_deg * std::numbers::pi / 180.0;
  const cv::Point tip =
      toPixel(pose.x_mm + 300.0 * std::cos(heading_rad), pose.y_mm + 300.0 * std::sin(heading_rad));
  cv::circle(image_, centre, 6, color_bgr, cv::FILLED, cv::LINE_AA);
  cv::arrowedLine(image_, centre, tip, color_bgr, 2, cv::LINE_AA, 0, 0.3);
  cv::putText(image_, label, centre + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45, color_bgr,
              1, cv::LINE_AA);
}

void LabPlot::fillCell(double x_mm, double y_mm, double size_mm, const cv::Scalar& color_bgr,
                       double alpha) {
  const cv::Point top_left = toPixel(x_mm - size_mm / 2.0, y_mm + size_mm / 2.0);
  const cv::Point bottom_right = toPixel(x_mm + size_mm / 2.0, y_mm - size_mm / 2.0);
  const cv::Rect cell = cv::Rect(top_left, bottom_right) & cv::Rect(0, 0, image_.cols, image_.rows);
  if (cell.empty()) return;
  cv::Mat region = image_(cell);
  cv::Mat overlay(region.size(), region.type(), color_bgr);
  cv::addWeighted(overlay, alpha, region, 1.0 - alpha, 0.0, region);
}

void LabPlot::drawLegend(const std::vector<std::pair<std::string, cv::Scalar>>& entries) {
  constexpr int kRowPx = kLegendPx / 2;
  for (const auto& [label, color] : entries) {
    const int width_px = 26 + 8 * static_cast<int>(label.size());
    if (legend_x_px_ + width_px > image_.cols && legend_x_px_ > kLeftPx && legend_row_ == 0) {
      legend_row_ = 1;
      legend_x_px_ = kLeftPx;
    }
    const int y = kTopPx + map_height_px_ + kAxisPx + kRowPx * legend_row_ + 16;
    cv::rectangle(image_, cv::Rect(legend_x_px_, y - 11, 14, 14), color, cv::FILLED);
    cv::putText(image_, label, cv::Point(legend_x_px_ + 18, y + 1), cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    legend_x_px_ += width_px;
  }
}

void LabPlot::drawColorScale(const std::string& title,
                             const std::function<cv::Scalar(double fraction)>& color_of,
                             const std::vector<std::pair<double, std::string>>& ticks) {
  constexpr int kBarWidthPx = 240;
  const int top = kTopPx + map_height_px_ + kAxisPx + kLegendPx / 2;
  const int left = kLeftPx;
  for (int x = 0; x < kBarWidthPx; ++x) {
    cv::line(image_, cv::Point(left + x, top), cv::Point(left + x, top + 10),
             color_of(double(x) / (kBarWidthPx - 1)), 1);
  }
  cv::rectangle(image_, cv::Rect(left, top, kBarWidthPx, 11), cv::Scalar(90, 90, 90), 1);
  for (const auto& [fraction, label] : ticks) {
    const int x = left + static_cast<int>(std::lround(fraction * (kBarWidthPx - 1)));
    cv::line(image_, cv::Point(x, top + 10), cv::Point(x, top + 14), cv::Scalar(40, 40, 40), 1);
    cv::putText(image_, label, cv::Point(x - 4 * static_cast<int>(label.size()), top + 27),
                cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
  cv::putText(image_, title, cv::Point(left + kBarWidthPx + 14, top + 10), cv::FONT_HERSHEY_SIMPLEX,
              0.42, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

void LabPlot::save(const std::string& path) const {
  if (!cv::imwrite(path, image_)) throw std::runtime_error("cannot write image " + path);
}

std::vector<unsigned char> LabPlot::encodePng() const {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image_, png)) throw std::runtime_error("cannot encode a PNG");
  return png;
}

cv::Scalar successColor(double rate) {
  const double clamped = std::clamp(rate, 0.0, 1.0);
  // BGR: red at 0, yellow at 0.5, green at 1.
  const double red = clamped < 0.5 ? 255.0 : 255.0 * (1.0 - clamped) * 2.0;
  const double green = clamped < 0.5 ? 255.0 * clamped * 2.0 : 200.0;
  return cv::Scalar(0.0, green, red);
}

double niceTickStep(double span, int max_ticks) {
  if (!(span > 0.0) || max_ticks < 1) return 1.0;
  const double raw = span / max_ticks;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double factor : {1.0, 2.0, 5.0, 10.0}) {
    if (factor * power >= raw) return factor * power;
  }
  return 10.0 * power;
}

}  // namespace speedy::engine
