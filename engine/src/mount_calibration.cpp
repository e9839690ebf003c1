#include "speedy/engine/mount_calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "speedy/robot/units.hpp"

namespace speedy::engine {
namespace {

// A pixel is a candidate for the tape when its green exceeds both its red and its blue by this
// many 8-bit levels: grey floor, yellow tape, wood and skin fall below it; any tape green is far
// above (0x1ea03c: 100, 0x00a651: 85).
constexpr double kMinGreenExcess = 25.0;
// Fewer tape pixels than this cannot give four edges to fit.
constexpr int kMinRegionPx = 200;
// The outline is traced on the green-excess image resampled this many times finer, at half the
// tape's own level: the edge is found to a fraction of a pixel where tape and floor mix half and
// half.
constexpr int kUpsample = 4;
// Edge points within this distance (px) of the straight edge between two corners, and away from
// the corners by this fraction of the edge, are fitted.
constexpr double kEdgeBandPx = 2.0;
constexpr double kCornerSkip = 0.12;

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2.0;
}

double spread(const std::vector<double>& values) {
  const auto [low, high] = std::minmax_element(values.begin(), values.end());
  return *high - *low;
}

// G - max(R, B) of each pixel: linear in the mix of tape and floor across an edge.
cv::Mat greenExcess(const cv::Mat& image_bgr) {
  cv::Mat channels[3];
  cv::split(image_bgr, channels);
  cv::Mat other;
  cv::max(channels[0], channels[2], other);
  cv::Mat excess;
  cv::subtract(channels[1], other, excess, cv::noArray(), CV_32F);
  return excess;
}

// A line a x + b y = c with (a, b) a unit normal.
struct Line {
  double a = 0.0, b = 0.0, c = 0.0;
};

cv::Point2d intersect(const Line& p, const Line& q) {
  const double det = p.a * q.b - p.b * q.a;
  return {(p.c * q.b - p.b * q.c) / det, (p.a * q.c - p.c * q.a) / det};
}

// The line fitted to the outline's points along the edge from `from` to `to`; empty when too few.
std::optional<Line> fitEdge(const std::vector<cv::Point2d>& outline, cv::Point2d from,
                            cv::Point2d to) {
  const cv::Point2d along = to - from;
  const double length = std::hypot(along.x, along.y);
  const cv::Point2d unit = along / length;
  std::vector<cv::Point2f> near_edge;
  for (const cv::Point2d& p : outline) {
    const cv::Point2d d = p - from;
    const double t = d.dot(unit) / length;
    const double off = std::abs(d.x * unit.y - d.y * unit.x);
    if (t > kCornerSkip && t < 1.0 - kCornerSkip && off < kEdgeBandPx) {
      near_edge.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    }
  }
  if (near_edge.size() < 8) return std::nullopt;
  cv::Vec4f fitted;
  cv::fitLine(near_edge, fitted, cv::DIST_HUBER, 0, 0.01, 0.01);
  Line line;
  line.a = -fitted[1];
  line.b = fitted[0];
  line.c = line.a * fitted[2] + line.b * fitted[3];
  return line;
}

Eigen::Matrix3d turnAboutZ(double angle_deg) {
  return Eigen::AngleAxisd(robot::degToRad(angle_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
Eigen::Matrix3d turnAboutY(double angle_deg) {
  return Eigen::AngleAxisd(robot::degToRad(angle_deg), Eigen::Vector3d::UnitY()).toRotationMatrix();
}

}  // namespace

MountTarget mountTarget(const world::LabMap& map, double distance_mm) {
  if (!(distance_mm > 0.0)) {
    throw CalibrationError(
        "--distance-mm " + std::to_string(distance_mm) +
        ": the robot's centre to the rectangle's near edge, mm, must be positive");
  }
  if (!map.green) throw CalibrationError(map.source + ": the map has no green rectangle");
  // The approach line: from the rectangle towards the station, along the strip.
  Eigen::Vector2d ahead;
  if (map.yellow) {
    ahead = {map.yellow->end.x_mm - map.yellow->start.x_mm,
             map.yellow->end.y_mm - map.yellow->start.y_mm};
  } else if (map.dock) {
    const double heading = robot::degToRad(map.dock->docked_pose.heading_deg);
    ahead = {std::cos(heading), std::sin(heading)};
  } else {
    throw CalibrationError(map.source +
                           ": the map has neither a yellow strip nor a dock to say from which side "
                           "the robot faces the green rectangle");
  }
  if (!(ahead.norm() > 0.0))
    throw CalibrationError(map.source + ": the yellow strip has no length");
  ahead.normalize();
  const Eigen::Vector2d left(-ahead.y(), ahead.x());
  const Eigen::Vector2d centre(map.green->area.center.x_mm, map.green->area.center.y_mm);
  const std::array<world::Point2, 4> corners = map.green->area.corners();
  double near_mm = 1e300;
  for (const world::Point2& c : corners) {
    near_mm = std::min(near_mm, (Eigen::Vector2d(c.x_mm, c.y_mm) - centre).dot(ahead));
  }
  const Eigen::Vector2d robot_at = centre + (near_mm - distance_mm) * ahead;
  MountTarget target;
  target.robot_pose = {robot_at.x(), robot_at.y(),
                       robot::radToDeg(std::atan2(ahead.y(), ahead.x()))};
  std::vector<cv::Point3d> in_robot;
  for (const world::Point2& c : corners) {
    const Eigen::Vector2d offset = Eigen::Vector2d(c.x_mm, c.y_mm) - robot_at;
    in_robot.emplace_back(offset.dot(ahead), offset.dot(left), 0.0);
  }
  // Near (smaller x) first; of each pair, near-left then near-right, far-right then far-left.
  std::sort(in_robot.begin(), in_robot.end(),
            [](const cv::Point3d& p, const cv::Point3d& q) { return p.x < q.x; });
  if (in_robot[0].y < in_robot[1].y) std::swap(in_robot[0], in_robot[1]);
  if (in_robot[2].y > in_robot[3].y) std::swap(in_robot[2], in_robot[3]);
  target.corners_mm = in_robot;
  return target;
}

RectangleCorners findRectangleCorners(const cv::Mat& image_bgr, const robot::CameraModel& camera) {
  RectangleCorners found;
  const cv::Mat excess = greenExcess(image_bgr);
  cv::Mat candidate = excess > kMinGreenExcess;
  cv::morphologyEx(candidate, candidate, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(candidate, labels, stats, centroids, 8);
  int best = 0;
  for (int k = 1; k < count; ++k) {
    if (!best || stats.at<int>(k, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) {
      best = k;
    }
  }
  if (!best || stats.at<int>(best, cv::CC_STAT_AREA) < kMinRegionPx) {
    found.why = "no green region of " + std::to_string(kMinRegionPx) + " pixels or more";
    return found;
  }
  const cv::Rect box(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                     stats.at<int>(best, cv::CC_STAT_WIDTH),
                     stats.at<int>(best, cv::CC_STAT_HEIGHT));
  constexpr int kBorderPx = 2;
  if (box.x < kBorderPx || box.y < kBorderPx || box.br().x > image_bgr.cols - kBorderPx ||
      box.br().y > image_bgr.rows - kBorderPx) {
    found.why = "the green region touches the image border (the rectangle is not wholly in view)";
    return found;
  }
  const cv::Mat region = labels == best;
  // The tape's own level: the median excess inside the region, away from its edges.
  cv::Mat core;
  cv::erode(region, core, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  std::vector<float> inside;
  for (int v = box.y; v < box.br().y; ++v) {
    for (int u = box.x; u < box.br().x; ++u) {
      if (core.at<unsigned char>(v, u)) inside.push_back(excess.at<float>(v, u));
    }
  }
  if (inside.size() < 20) {
    found.why = "the green region is too thin to be the rectangle";
    return found;
  }
  std::nth_element(inside.begin(), inside.begin() + inside.size() / 2, inside.end());
  const double half_level = inside[inside.size() / 2] / 2.0;

  // The outline at half the tape's level, on the excess resampled finer, near the region only.
  const cv::Rect roi =
      (box + cv::Point(-4, -4) + cv::Size(8, 8)) & cv::Rect(0, 0, image_bgr.cols, image_bgr.rows);
  cv::Mat fine;
  cv::resize(excess(roi), fine, {}, kUpsample, kUpsample, cv::INTER_LINEAR);
  cv::Mat near_region;
  cv::dilate(region(roi), near_region, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  cv::resize(near_region, near_region, fine.size(), 0, 0, cv::INTER_NEAREST);
  cv::Mat fine_mask = (fine > half_level) & near_region;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(fine_mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) {
    found.why = "no outline at half the tape's level";
    return found;
  }
  const auto& contour = *std::max_element(
      contours.begin(), contours.end(),
      [](const auto& p, const auto& q) { return cv::contourArea(p) < cv::contourArea(q); });

  // The outline in undistorted pixels: the edges are straight there.
  const robot::CameraIntrinsics& in = camera.intrinsics();
  std::vector<cv::Point2d> outline;
  std::vector<cv::Point2f> outline_f;
  for (const cv::Point& p : contour) {
    const Eigen::Vector2d pixel(roi.x + (p.x + 0.5) / kUpsample - 0.5,
                                roi.y + (p.y + 0.5) / kUpsample - 0.5);
    const Eigen::Vector2d ideal = camera.normalisedFromPixel(pixel);
    outline.emplace_back(in.cx_px + in.fx_px * ideal.x(), in.cy_px + in.fy_px * ideal.y());
    outline_f.emplace_back(static_cast<float>(outline.back().x),
                           static_cast<float>(outline.back().y));
  }
  // Four corners from the convex hull (the yellow strip's notch and scuffs lie inside it).
  std::vector<cv::Point2f> hull;
  cv::convexHull(outline_f, hull);
  const double perimeter = cv::arcLength(hull, true);
  std::vector<cv::Point2f> quad;
  for (double fraction = 0.01; fraction <= 0.1 && quad.size() != 4; fraction += 0.005) {
    cv::approxPolyDP(hull, quad, fraction * perimeter, true);
  }
  if (quad.size() != 4) {
    found.why = "the green outline has no four corners";
    return found;
  }
  std::array<Line, 4> edges;
  for (std::size_t k = 0; k < 4; ++k) {
    const std::optional<Line> edge = fitEdge(outline, quad[k], quad[(k + 1) % 4]);
    if (!edge) {
      found.why = "an edge of the green outline is not straight";
      return found;
    }
    edges[k] = *edge;
  }
  std::vector<cv::Point2d> corners;
  for (std::size_t k = 0; k < 4; ++k) corners.push_back(intersect(edges[(k + 3) % 4], edges[k]));
  // Near edge (lower in the image) first: near-left, near-right, far-right, far-left.
  std::sort(corners.begin(), corners.end(),
            [](const cv::Point2d& p, const cv::Point2d& q) { return p.y > q.y; });
  if (corners[0].x > corners[1].x) std::swap(corners[0], corners[1]);
  if (corners[2].x < corners[3].x) std::swap(corners[2], corners[3]);
  found.pixels = corners;
  return found;
}

robot::CameraMount mountFromCorners(const std::vector<cv::Point3d>& target_mm,
                                    const std::vector<cv::Point2d>& pixels,
                                    const robot::CameraIntrinsics& intrinsics, double& rms_px) {
  const cv::Matx33d k(intrinsics.fx_px, 0, intrinsics.cx_px, 0, intrinsics.fy_px, intrinsics.cy_px,
                      0, 0, 1);
  cv::Vec3d rotation, translation;
  cv::solvePnP(target_mm, pixels, k, cv::noArray(), rotation, translation, false,
               cv::SOLVEPNP_IPPE);
  cv::solvePnPRefineLM(target_mm, pixels, k, cv::noArray(), rotation, translation);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(target_mm, rotation, translation, k, cv::noArray(), projected);
  double sum = 0.0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const cv::Point2d d = projected[i] - pixels[i];
    sum += d.dot(d);
  }
  rms_px = std::sqrt(sum / pixels.size());

  cv::Matx33d camera_from_robot;
  cv::Rodrigues(rotation, camera_from_robot);
  Eigen::Matrix3d turn;  // robot from camera
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) turn(r, c) = camera_from_robot(c, r);
  }
  const Eigen::Vector3d lens =
      -turn * Eigen::Vector3d(translation[0], translation[1], translation[2]);
  // robot::CameraModel's mount: turn = Rz(yaw) Ry(tilt) level Rz(roll); the optical axis (camera
  // z) is (cos tilt cos yaw, cos tilt sin yaw, -sin tilt).
  const Eigen::Vector3d axis = turn.col(2);
  robot::CameraMount mount;
  mount.ahead_of_centre_mm = lens.x();
  mount.lateral_mm = lens.y();
  mount.height_mm = lens.z();
  mount.tilt_down_deg = robot::radToDeg(std::asin(std::clamp(-axis.z(), -1.0, 1.0)));
  mount.yaw_deg = robot::radToDeg(std::atan2(axis.y(), axis.x()));
  Eigen::Matrix3d level;
  level << 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0;
  const Eigen::Matrix3d roll =
      (turnAboutZ(mount.yaw_deg) * turnAboutY(mount.tilt_down_deg) * level).transpose() * turn;
  mount.roll_deg = robot::radToDeg(std::atan2(roll(1, 0), roll(0, 0)));
  return mount;
}

MountCalibration calibrateMount(const std::vector<std::filesystem::path>& images,
                                const robot::CameraParams& camera, const world::LabMap& map,
                                const MountCalibrationOptions& options) {
  const MountTarget target = mountTarget(map, options.distance_mm);
  const robot::CameraModel model(camera);
  const robot::CameraIntrinsics& in = camera.intrinsics;
  MountCalibration result;
  std::vector<double> ahead, lateral, height, tilt, yaw, roll;
  std::vector<std::vector<cv::Point2d>> corners_used;
  double corner_sum_px2 = 0.0;
  for (const std::filesystem::path& path : images) {
    const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image.empty()) throw CalibrationError(path.string() + ": cannot read the image");
    if (image.cols != in.width_px || image.rows != in.height_px) {
      throw CalibrationError(path.string() + ": " + std::to_string(image.cols) + "x" +
                             std::to_string(image.rows) +
                             " pixels where [camera.intrinsics] says " +
                             std::to_string(in.width_px) + "x" + std::to_string(in.height_px));
    }
    const RectangleCorners found = findRectangleCorners(image, model);
    std::string why = found.why;
    robot::CameraMount mount;
    double rms_px = 0.0;
    if (why.empty()) {
      mount = mountFromCorners(target.corners_mm, found.pixels, in, rms_px);
      if (rms_px > options.max_corner_rms_px) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "the corners fit the rectangle's shape to %.2f px RMS only (at most %.2f)",
                      rms_px, options.max_corner_rms_px);
        why = text;
      } else if (!(mount.height_mm > 0.0)) {
        why = "the rectangle seen from below the floor (corners out of order)";
      }
    }
    if (!why.empty()) {
      result.rejected.push_back(path);
      result.rejected_why.push_back(why);
      continue;
    }
    result.used.push_back(path);
    corners_used.push_back(found.pixels);
    corner_sum_px2 += rms_px * rms_px * 4.0;
    ahead.push_back(mount.ahead_of_centre_mm);
    lateral.push_back(mount.lateral_mm);
    height.push_back(mount.height_mm);
    tilt.push_back(mount.tilt_down_deg);
    yaw.push_back(mount.yaw_deg);
    roll.push_back(mount.roll_deg);
  }
  const std::size_t needed = std::max<std::size_t>(options.min_images, 1);
  if (result.used.size() < needed) {
    throw CalibrationError(
        "the whole green rectangle was found in " + std::to_string(result.used.size()) + " of " +
        std::to_string(images.size()) + " images; at least " + std::to_string(needed) +
        " are needed" +
        (result.rejected.empty()
             ? ""
             : " (" + framesWithWhy(result.rejected, result.rejected_why, 6) + ")") +
        ". Each frame must show the whole rectangle, with nothing on it");
  }
  result.found_ahead_of_centre_mm = median(ahead);
  result.placement_error_mm = camera.mount.ahead_of_centre_mm - result.found_ahead_of_centre_mm;
  if (std::abs(result.placement_error_mm) > options.max_placement_error_mm) {
    char text[600];
    std::snprintf(
        text, sizeof text,
        "the robot was not where --distance-mm %.0f says: the rectangle appears %.0f mm %s "
        "(the lens found %.0f mm ahead of the robot's centre, [camera.mount] ahead_of_centre_mm "
        "is %.0f; at most %.0f mm apart). Measure from the robot's centre (midway between the "
        "drive wheels' contact points) to the rectangle's near edge, or correct "
        "ahead_of_centre_mm",
        options.distance_mm, std::abs(result.placement_error_mm),
        result.placement_error_mm > 0 ? "farther" : "nearer", result.found_ahead_of_centre_mm,
        camera.mount.ahead_of_centre_mm, options.max_placement_error_mm);
    throw CalibrationError(text);
  }
  result.mount = camera.mount;
  result.mount.lateral_mm = median(lateral);
  result.mount.height_mm = median(height);
  result.mount.tilt_down_deg = median(tilt);
  result.mount.yaw_deg = median(yaw);
  result.mount.roll_deg = median(roll);
  result.height_spread_mm = spread(height);
  result.tilt_spread_deg = spread(tilt);
  result.yaw_spread_deg = spread(yaw);
  result.corner_rms_px = std::sqrt(corner_sum_px2 / (4.0 * result.used.size()));

  // The calibrated mount seen from the marked placement, against every frame's corners.
  robot::CameraParams calibrated = camera;
  calibrated.mount = result.mount;
  const Eigen::Isometry3d camera_from_robot =
      robot::CameraModel(calibrated).robotFromCamera().inverse();
  double sum_px2 = 0.0;
  for (const std::vector<cv::Point2d>& pixels : corners_used) {
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const cv::Point3d& c = target.corners_mm[i];
      const Eigen::Vector3d seen = camera_from_robot * Eigen::Vector3d(c.x, c.y, c.z);
      const cv::Point2d d(in.cx_px + in.fx_px * seen.x() / seen.z() - pixels[i].x,
                          in.cy_px + in.fy_px * seen.y() / seen.z() - pixels[i].y);
      sum_px2 += d.dot(d);
    }
  }
  const std::size_t points = 4 * corners_used.size();
  result.placement_rms_px = points ? std::sqrt(sum_px2 / points) : 0.0;
  return result;
}

}  // namespace speedy::engine
