#pragma once
// Top-down pictures of a lab: the map itself, a trial's trajectory coloured by controller state, and
// heat maps of batch results over start positions. Map x right, y up; the image is flipped so that
// the picture looks like the map as ARIA tools draw it. The map area is framed by axes in metres
// (map coordinates), with room below for a legend of swatches and a colour scale.

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "speedy/robot/robot_status.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::engine {

// The most pixels a LabPlot's map area may have (4000 x 4000): a map too large for the asked scale
// (its bounds may span 2 km) is drawn at a smaller scale instead of allocating gigabytes.
inline constexpr double kMaxLabPlotPixels = 16.0e6;

class LabPlot {
 public:
  // The picture around the map area: the y axis' labels on the left, the x axis' below, then two
  // rows for the legend and the colour scale.
  static constexpr int kLeftPx = 56;
  static constexpr int kRightPx = 24;
  static constexpr int kTopPx = 28;
  static constexpr int kAxisPx = 40;
  static constexpr int kLegendPx = 64;

  // `scale_px_per_mm` of 0.1 draws an 8 m room 800 px wide (plus a margin); smaller when the map
  // would take more than kMaxLabPlotPixels at that scale.
  explicit LabPlot(const world::LabMap& map, double scale_px_per_mm = 0.1);

  double scalePxPerMm() const { return scale_px_per_mm_; }

  cv::Mat& image() { return image_; }
  cv::Point toPixel(double x_mm, double y_mm) const;

  // A path segment by segment; `colors_bgr` gives each point's colour (same length as `path`).
  void drawPath(const std::vector<robot::Pose2D>& path, const std::vector<cv::Scalar>& colors_bgr);
  // A line through `points` (map frame) of `thickness_px`, solid or in dashes.
  void drawPolyline(const std::vector<world::Point2>& points, const cv::Scalar& color_bgr,
                    int thickness_px);
  void drawDashedPolyline(const std::vector<world::Point2>& points, const cv::Scalar& color_bgr);
  // The robot's footprint at `pose`, outlined.
  void drawRobot(const robot::Pose2D& pose, const cv::Scalar& color_bgr);
  void drawMarker(const robot::Pose2D& pose, const cv::Scalar& color_bgr, const std::string& label);
  // A filled square cell of side `size_mm` centred at (x, y), blended over the map.
  void fillCell(double x_mm, double y_mm, double size_mm, const cv::Scalar& color_bgr,
                double alpha);
  // Swatches with labels in the legend rows below the axes, wrapping to the second row.
  void drawLegend(const std::vector<std::pair<std::string, cv::Scalar>>& entries);
  // A colour bar in the lower legend row: `color_of(f)` for f from 0 (left) to 1 (right), titled
  // `title`, with `ticks` (f, label) written under it.
  void drawColorScale(const std::string& title,
                      const std::function<cv::Scalar(double fraction)>& color_of,
                      const std::vector<std::pair<double, std::string>>& ticks);

  // Writes the picture as PNG; throws std::runtime_error naming the path when it cannot.
  void save(const std::string& path) const;
  // The picture as PNG bytes.
  std::vector<unsigned char> encodePng() const;

 private:
  void drawMap(const world::LabMap& map);
  void drawAxes(const world::LabMap& map);

  double scale_px_per_mm_;
  double min_x_mm_;
  double max_y_mm_;
  int map_width_px_ = 0;
  int map_height_px_ = 0;
  int legend_row_ = 0;  // next legend row's swatches start at legend_x_px_ in it
  int legend_x_px_ = kLeftPx;
  cv::Mat image_;
};

// Red (0) through yellow to green (1), for success rates.
cv::Scalar successColor(double rate);

// The spacing of axis ticks over `span` (any unit): 1, 2 or 5 times a power of ten, giving at most
// `max_ticks` intervals.
double niceTickStep(double span, int max_ticks = 10);

}  // namespace speedy::engine
