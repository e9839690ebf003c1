#include "speedy/controller/vision/synthetic_scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include <opencv2/imgproc.hpp>

#include "speedy/controller/vision/landmark_detector.hpp"
#include "speedy/robot/camera.hpp"
#include "speedy/robot/random_stream.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::controller::vision {
namespace {

constexpr int kWidthPx = robot::kImageWidthPx;
constexpr int kHeightPx = robot::kImageHeightPx;
using robot::kDegToRad;
const cv::Scalar kFloorBgr{122, 126, 130};
// Floor polygons are cut at this distance ahead of the camera (well inside the image's lower edge).
constexpr double kMinForwardCm = 10.0;

std::vector<cv::Point2d> projectedCorners(const FloorRect& rect, const robot::CameraModel& camera) {
  const double yaw = rect.yaw_deg * kDegToRad;
  const cv::Point2d along{std::cos(yaw), std::sin(yaw)};  // (forward, left)
  const cv::Point2d across{-std::sin(yaw), std::cos(yaw)};
  const cv::Point2d centre{rect.centre_forward_cm, rect.centre_left_cm};
  std::vector<cv::Point2d> floor_corners;
  for (const auto& [a, b] :
       std::array<std::pair<double, double>, 4>{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}}) {
    floor_corners.push_back(centre + along * (a * rect.length_cm / 2.0) +
                            across * (b * rect.width_cm / 2.0));
  }
  // Clip to the floor ahead of the camera (Sutherland-Hodgman, one edge): behind it there is no image.
  std::vector<cv::Point2d> ahead;
  for (std::size_t k = 0; k < floor_corners.size(); ++k) {
    const cv::Point2d& from = floor_corners[k];
    const cv::Point2d& to = floor_corners[(k + 1) % floor_corners.size()];
    const bool from_in = from.x >= kMinForwardCm;
    const bool to_in = to.x >= kMinForwardCm;
    if (from_in) ahead.push_back(from);
    if (from_in != to_in) {
      const double t = (kMinForwardCm - from.x) / (to.x - from.x);
      ahead.push_back(from + (to - from) * t);
    }
  }
  const Eigen::Vector2d below_lens = camera.lensPositionMm().head<2>();
  std::vector<cv::Point2d> corners;
  for (const auto& point : ahead) {
    const std::optional<Eigen::Vector2d> pixel =
        camera.pixelOfFloorPoint(below_lens + 10.0 * Eigen::Vector2d(point.x, point.y));
    if (pixel) corners.emplace_back(pixel->x(), pixel->y());
  }
  return corners;
}

// Fills a polygon given in sub-pixel image coordinates (8 fractional bits).
void fillPolygon(cv::Mat& image, const std::vector<cv::Point2d>& polygon,
                 const cv::Scalar& colour) {
  constexpr int kShift = 8;
  std::vector<cv::Point> fixed;
  for (const auto& point : polygon) {
    fixed.emplace_back(static_cast<int>(std::lround(point.x * (1 << kShift))),
                       static_cast<int>(std::lround(point.y * (1 << kShift))));
  }
  const std::vector<std::vector<cv::Point>> polygons{fixed};
  cv::fillPoly(image, polygons, colour, cv::LINE_8, kShift);
}

void drawShape(cv::Mat& image, const ImageShape& shape, const cv::Scalar& colour) {
  switch (shape.kind) {
    case ImageShape::Kind::kDisc:
      cv::circle(image, cv::Point(cv::Point2d(shape.centre_px)),
                 static_cast<int>(std::lround(shape.size_px.width / 2.0)), colour, cv::FILLED);
      return;
    case ImageShape::Kind::kRectangle: {
      const cv::RotatedRect box(cv::Point2f(shape.centre_px), cv::Size2f(shape.size_px),
                                static_cast<float>(shape.angle_deg));
      std::array<cv::Point2f, 4> corners;
      box.points(corners.data());
      fillPolygon(image, {corners.begin(), corners.end()}, colour);
      return;
    }
    case ImageShape::Kind::kTriangle: {
      const double angle = shape.angle_deg * kDegToRad;
      std::vector<cv::Point2d> corners;
      for (int k = 0; k < 3; ++k) {
        const double a = angle + k * 2.0 * std::numbers::pi / 3.0;
        corners.emplace_back(shape.centre_px.x + shape.size_px.width / 2.0 * std::cos(a),
                             shape.centre_px.y + shape.size_px.height / 2.0 * std::sin(a));
      }
      fillPolygon(image, corners, colour);
      return;
    }
  }
}

// A mottled grey floor: low-frequency brightness variation plus fine texture.
cv::Mat makeFloor(cv::RNG& rng) {
  cv::Mat coarse(6, 8, CV_32FC1);
  rng.fill(coarse, cv::RNG::UNIFORM, -8.0, 8.0);
  cv::Mat variation;
  cv::resize(coarse, variation, cv::Size(kWidthPx, kHeightPx), 0, 0, cv::INTER_CUBIC);
  cv::Mat fine(kHeightPx, kWidthPx, CV_32FC1);
  rng.fill(fine, cv::RNG::NORMAL, 0.0, 2.5);
  variation += fine;
  cv::Mat floor(kHeightPx, kWidthPx, CV_32FC3, kFloorBgr);
  cv::Mat variation3;
  cv::merge(std::vector<cv::Mat>{variation, variation, variation}, variation3);
  floor += variation3;
  cv::Mat floor8;
  floor.convertTo(floor8, CV_8UC3);
  return floor8;
}

void applyLighting(cv::Mat& image, const SyntheticLighting& lighting, cv::RNG& rng) {
  cv::Mat light;
  image.convertTo(light, CV_32FC3);
  const cv::Vec3d gains = lighting.tint_bgr * lighting.brightness;
  cv::multiply(light, cv::Scalar(gains[0], gains[1], gains[2]), light);
  if (lighting.shadow_depth > 0.0) {
    // A soft-edged dark ellipse somewhere in the view, like the shadow of an object or a person.
    // Drawn and softened at quarter resolution, then scaled up (soft edges are cheap there).
    cv::Mat shadow_small(kHeightPx / 4, kWidthPx / 4, CV_32FC1, cv::Scalar(0));
    const cv::Point centre(rng.uniform(0, kWidthPx / 4), rng.uniform(0, kHeightPx / 4));
    const cv::Size axes(rng.uniform(10, 35), rng.uniform(8, 25));
    cv::ellipse(shadow_small, centre, axes, rng.uniform(0.0, 180.0), 0, 360, cv::Scalar(1.0),
                cv::FILLED);
    cv::GaussianBlur(shadow_small, shadow_small, cv::Size(9, 9), 0);
    cv::Mat shadow;
    cv::resize(shadow_small, shadow, cv::Size(kWidthPx, kHeightPx), 0, 0, cv::INTER_LINEAR);
    cv::Mat attenuation = 1.0 - lighting.shadow_depth * shadow;
    cv::Mat attenuation3;
    cv::merge(std::vector<cv::Mat>{attenuation, attenuation, attenuation}, attenuation3);
    cv::multiply(light, attenuation3, light);
  }
  if (lighting.noise_sigma > 0.0) {
    cv::Mat noise(kHeightPx, kWidthPx, CV_32FC3);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, lighting.noise_sigma);
    light += noise;
  }
  light.convertTo(image, CV_8UC3);
  if (lighting.blur_kernel_px > 1) {
    const int kernel = lighting.blur_kernel_px | 1;
    cv::GaussianBlur(image, image, cv::Size(kernel, kernel), 0);
  }
}

}  // namespace

FloorRect yellowStripTowardsRobot(const FloorRect& green, double length_cm, double width_cm) {
  // The strip leaves the rectangle's centre perpendicular to its long side, towards the robot.
  const double yaw = green.yaw_deg * kDegToRad;
  FloorRect strip;
  strip.yaw_deg = green.yaw_deg;
  strip.length_cm = length_cm;
  strip.width_cm = width_cm;
  strip.centre_forward_cm = green.centre_forward_cm - std::cos(yaw) * length_cm / 2.0;
  strip.centre_left_cm = green.centre_left_cm - std::sin(yaw) * length_cm / 2.0;
  return strip;
}

SyntheticFrame renderSyntheticScene(const SyntheticScene& scene, const robot::CameraModel& camera) {
  cv::RNG rng(scene.seed);
  SyntheticFrame frame;
  frame.image_bgr = makeFloor(rng);
  cv::Mat green_mask = cv::Mat::zeros(kHeightPx, kWidthPx, CV_8UC1);
  cv::Mat yellow_mask = cv::Mat::zeros(kHeightPx, kWidthPx, CV_8UC1);
  double green_full_area_px = 0.0;

  if (scene.yellow) {
    const auto corners = projectedCorners(*scene.yellow, camera);
    if (corners.size() >= 3) {
      fillPolygon(frame.image_bgr, corners, scene.yellow_bgr);
      fillPolygon(yellow_mask, corners, cv::Scalar(255));
    }
  }
  if (scene.green) {
    const auto corners = projectedCorners(*scene.green, camera);
    if (corners.size() >= 3) {
      fillPolygon(frame.image_bgr, corners, scene.green_bgr);
      fillPolygon(green_mask, corners, cv::Scalar(255));
      fillPolygon(yellow_mask, corners, cv::Scalar(0));
      const std::vector<cv::Point2f> corners_f(corners.begin(), corners.end());
      green_full_area_px = cv::contourArea(corners_f);
    }
  }
  for (const auto* shapes : {&scene.distractors, &scene.occluders}) {
    for (const auto& shape : *shapes) {
      drawShape(frame.image_bgr, shape, shape.colour_bgr);
      drawShape(green_mask, shape, cv::Scalar(0));
      drawShape(yellow_mask, shape, cv::Scalar(0));
    }
  }
  applyLighting(frame.image_bgr, scene.lighting, rng);

  const cv::Moments green_moments = cv::moments(green_mask, true);
  if (green_moments.m00 > 0.0) {
    frame.green_truth.x = static_cast<int>(std::lround(green_moments.m10 / green_moments.m00));
    frame.green_truth.y = static_cast<int>(std::lround(green_moments.m01 / green_moments.m00));
    frame.green_truth.pixel_count = static_cast<int>(green_moments.m00);
    frame.green_truth.confidence = 1.0;
    frame.green_visible_fraction =
        green_full_area_px > 0.0 ? std::min(1.0, green_moments.m00 / green_full_area_px) : 0.0;
  }
  const cv::Moments band_moments =
      cv::moments(yellow_mask.rowRange(kHeightPx - kBottomBandRows, kHeightPx), true);
  if (band_moments.m00 > 0.0) {
    frame.yellow_truth.x = yellowUnitsFromPixelX(band_moments.m10 / band_moments.m00);
    frame.yellow_truth.y = kYellowReportedY;
    frame.yellow_truth.pixel_count = static_cast<int>(band_moments.m00);
    frame.yellow_truth.confidence = 1.0;
  }
  frame.green_truth.taken_at_s = 0.0;
  frame.yellow_truth.taken_at_s = 0.0;
  return frame;
}

SyntheticScene randomSyntheticScene(std::uint64_t seed, std::uint64_t index) {
  auto random = robot::makeRandomStream(seed, "synthetic-vision-scene", index);
  auto uniform = [&random](double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(random);
  };
  auto chance = [&uniform](double p) { return uniform(0.0, 1.0) < p; };

  SyntheticScene scene;
  scene.seed = random();
  const double kind = uniform(0.0, 1.0);
  if (kind < 0.7) {
    // The green rectangle somewhere ahead, its strip running towards the robot.
    FloorRect green;
    green.centre_forward_cm = uniform(30.0, 140.0);
    green.centre_left_cm = uniform(-45.0, 45.0);
    green.yaw_deg = uniform(-60.0, 60.0);
    scene.green = green;
    scene.yellow = yellowStripTowardsRobot(green);
  } else if (kind < 0.85) {
    // On the strip, the rectangle behind or beyond the view.
    FloorRect strip;
    strip.centre_forward_cm = uniform(20.0, 45.0);
    strip.centre_left_cm = uniform(-10.0, 10.0);
    strip.yaw_deg = uniform(-30.0, 30.0);
    strip.length_cm = 60.0;
    strip.width_cm = 5.0;
    scene.yellow = strip;
  }
  // Small coloured things on the floor, some of the landmarks' own colours, lying apart from the
  // tape (as in the lab, where they stand away from the dock).
  std::vector<cv::Rect2d> tape_boxes;
  for (const auto& tape : {scene.green, scene.yellow}) {
    if (!tape) continue;
    std::vector<cv::Point2f> corners;
    for (const auto& corner : projectedCorners(*tape, robot::CameraModel{})) {
      corners.emplace_back(corner);
    }
    if (corners.size() < 3) continue;
    const cv::Rect2d box = cv::boundingRect(corners);
    tape_boxes.emplace_back(box.x - 12.0, box.y - 12.0, box.width + 24.0, box.height + 24.0);
  }
  const std::array<cv::Scalar, 5> colours{kSyntheticGreenBgr, kSyntheticYellowBgr,
                                          cv::Scalar(40, 40, 200), cv::Scalar(200, 80, 40),
                                          cv::Scalar(70, 150, 60)};
  const int distractor_count = static_cast<int>(uniform(0.0, 3.99));
  for (int k = 0; k < distractor_count; ++k) {
    ImageShape shape;
    shape.kind = static_cast<ImageShape::Kind>(static_cast<int>(uniform(0.0, 2.99)));
    // Up to ten draws for a place off the tape; the last draw stands if none is.
    for (int attempt = 0; attempt < 10; ++attempt) {
      shape.centre_px = {uniform(20.0, 300.0), uniform(20.0, 200.0)};
      const bool on_tape =
          std::any_of(tape_boxes.begin(), tape_boxes.end(),
                      [&shape](const cv::Rect2d& box) { return box.contains(shape.centre_px); });
      if (!on_tape) break;
    }
    const double size = uniform(4.0, 18.0);
    shape.size_px = {size, size * uniform(0.6, 1.4)};
    shape.angle_deg = uniform(0.0, 180.0);
    shape.colour_bgr = colours[static_cast<std::size_t>(uniform(0.0, 4.99))];
    scene.distractors.push_back(shape);
  }
  if (chance(0.15)) {
    ImageShape box;
    box.kind = ImageShape::Kind::kRectangle;
    box.centre_px = {uniform(40.0, 280.0), uniform(20.0, 120.0)};
    box.size_px = {uniform(30.0, 80.0), uniform(30.0, 80.0)};
    box.colour_bgr = cv::Scalar(90, 95, 100);
    scene.occluders.push_back(box);
  }
  SyntheticLighting& lighting = scene.lighting;
  lighting.brightness = uniform(0.4, 1.6);
  lighting.tint_bgr = SyntheticLighting::temperatureTint(uniform(-0.6, 0.6));
  lighting.noise_sigma = chance(0.8) ? uniform(1.0, 8.0) : 0.0;
  lighting.shadow_depth = chance(0.5) ? uniform(0.3, 0.75) : 0.0;
  lighting.blur_kernel_px = chance(0.3) ? (chance(0.5) ? 3 : 5) : 0;
  return scene;
}

}  // namespace speedy::controller::vision
