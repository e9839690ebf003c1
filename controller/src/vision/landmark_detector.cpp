#include "speedy/controller/vision/landmark_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "speedy/controller/vision/colour_pass.hpp"
#include "speedy/robot/camera.hpp"

namespace speedy::controller::vision {
namespace {

constexpr int kFullWidthPx = robot::kImageWidthPx;
constexpr int kFullHeightPx = robot::kImageHeightPx;
constexpr int kHalfWidthPx = kFullWidthPx / 2;
constexpr int kHalfHeightPx = kFullHeightPx / 2;
constexpr int kThumbWidthPx = 20;
constexpr int kThumbHeightPx = 15;
// A thumbnail pixel is "near-neutral" for the white balance when its saturation (0..255) is at most
// this (first pass unbalanced, second pass balanced by the first estimate), and it is not black.
constexpr int kNeutralSaturation[] = {110, 48};
constexpr int kNeutralMinValue = 12;
// At least this share of the thumbnail must be near-neutral for the refined estimate to be used.
constexpr double kNeutralMinShare = 0.2;
// A green blob next to the landmark joins it as a piece cut off by an occluder when it holds at
// least this share of the landmark's main blob.
constexpr double kMinPieceShare = 0.15;
// Floor distance given to pixels at or above the horizon.
constexpr double kBeyondHorizonMm = 1e6;

std::string describeMat(const cv::Mat& image) {
  return std::to_string(image.cols) + "x" + std::to_string(image.rows) + " with " +
         std::to_string(image.channels()) + " channel(s) of depth " + std::to_string(image.depth());
}

// Grey-world gains (B, G, R) that map `mean_bgr` to grey, clamped to [1/max_gain, max_gain].
cv::Vec3d greyWorldGains(const cv::Scalar& mean_bgr, double max_gain) {
  const double level = (mean_bgr[0] + mean_bgr[1] + mean_bgr[2]) / 3.0;
  cv::Vec3d gains{1.0, 1.0, 1.0};
  if (level < 1.0) return gains;  // a black frame has no colour cast to undo
  for (int channel = 0; channel < 3; ++channel) {
    const double gain = level / std::max(mean_bgr[channel], 1e-3);
    gains[channel] = std::clamp(gain, 1.0 / max_gain, max_gain);
  }
  return gains;
}

bool touchesBorder(const cv::Rect& box, int width, int height) {
  return box.x <= 0 || box.y <= 0 || box.x + box.width >= width || box.y + box.height >= height;
}

// All of an 8-bit mask set to 0 (a plain fill where it is continuous: Mat::setTo's general path costs
// more than the fill of a mask this small).
void clearMask(cv::Mat& mask) {
  if (mask.isContinuous()) {
    std::fill_n(mask.data, mask.total(), std::uint8_t{0});
  } else {
    mask.setTo(0);
  }
}

struct BlobMoments {
  double area_px = 0.0;  // pixels of the blob at the mask's resolution
  double centroid_x = 0.0;
  double centroid_y = 0.0;
};

// Exact pixel area and centroid of the blob bounded by `contour` (holes excluded, other blobs in
// its bounding box ignored), at the mask's resolution.
BlobMoments blobMoments(const cv::Mat& mask, const std::vector<cv::Point>& contour,
                        const cv::Rect& box, cv::Mat& scratch) {
  scratch.create(box.size(), CV_8UC1);
  clearMask(scratch);
  const std::vector<std::vector<cv::Point>> one{contour};
  cv::drawContours(scratch, one, 0, cv::Scalar(255), cv::FILLED, cv::LINE_8, cv::noArray(), 0,
                   -box.tl());
  cv::bitwise_and(scratch, mask(box), scratch);
  const cv::Moments moments = cv::moments(scratch, true);
  BlobMoments result;
  result.area_px = moments.m00;
  if (moments.m00 > 0.0) {
    result.centroid_x = box.x + moments.m10 / moments.m00;
    result.centroid_y = box.y + moments.m01 / moments.m00;
  }
  return result;
}

// Approximate pixel area and centroid from the outline alone, for screening: the contour runs
// through the boundary pixels' centres, so about perimeter / 2 + 1 pixels lie outside it.
BlobMoments outlineMoments(const std::vector<cv::Point>& contour, const cv::Rect& box) {
  const cv::Moments moments = cv::moments(contour);
  BlobMoments result;
  result.area_px = std::abs(moments.m00) + cv::arcLength(contour, true) / 2.0 + 1.0;
  if (std::abs(moments.m00) > 1e-9) {
    result.centroid_x = moments.m10 / moments.m00;
    result.centroid_y = moments.m01 / moments.m00;
  } else {
    result.centroid_x = box.x + (box.width - 1) / 2.0;
    result.centroid_y = box.y + (box.height - 1) / 2.0;
  }
  return result;
}

// Solidity: pixel area against the hull of the pixel centres, grown by the half pixel the contour
// runs inside the blob's outline (about perimeter / 2 + 1 pixels).
double solidity(const std::vector<cv::Point>& contour, double area_px,
                std::vector<cv::Point>& hull) {
  cv::convexHull(contour, hull);
  const double hull_area = cv::contourArea(hull) + cv::arcLength(hull, true) / 2.0 + 1.0;
  return std::min(1.0, area_px / hull_area);
}

cv::Rect toFullResolution(const cv::Rect& half_box) {
  return {2 * half_box.x, 2 * half_box.y, 2 * half_box.width, 2 * half_box.height};
}

// The floor point (mm, robot axes, from the point below the lens: footprints need no more) seen at
// a full-resolution pixel; at most kBeyondHorizonMm away (robot::CameraModel::floorOffsetWithin).
cv::Point2d floorFromLensMm(const robot::CameraModel& camera, cv::Point2d image_px) {
  const Eigen::Vector2d floor =
      camera.floorOffsetWithin({image_px.x, image_px.y}, kBeyondHorizonMm);
  return {floor.x(), floor.y()};
}

// The floor distance (mm) between the points seen at `image_px` and one row below it: what one
// pixel of the image spans on the floor there, along the view.
double floorMmPerPixelRow(const robot::CameraModel& camera, cv::Point2d image_px) {
  const cv::Point2d here = floorFromLensMm(camera, image_px);
  const cv::Point2d below = floorFromLensMm(camera, {image_px.x, image_px.y + 1.0});
  return std::hypot(here.x - below.x, here.y - below.y);
}

// `camera` with its mount tilted down by `tilt_deg` more and lowered by `lower_mm` (negative: the
// other way). Throws std::invalid_argument naming the uncertainty that makes no camera.
robot::CameraModel movedMount(const robot::CameraModel& camera, double tilt_deg, double lower_mm) {
  robot::CameraParams params = camera.params();
  params.mount.tilt_down_deg += tilt_deg;
  params.mount.height_mm -= lower_mm;
  if (params.mount.height_mm <= 0.0 || std::abs(params.mount.tilt_down_deg) >= 90.0) {
    throw std::invalid_argument("the detector's mount uncertainty (mount_tilt_uncertainty_deg " +
                                std::to_string(tilt_deg) + ", mount_height_uncertainty_mm " +
                                std::to_string(lower_mm) +
                                ") moves the camera below the floor or tilts it past the vertical");
  }
  return robot::CameraModel(params);
}

// `bgr` with its HSV hue turned by `turn_deg` (positive: towards blue from green), its saturation
// and value kept.
cv::Vec3d hueTurned(const cv::Vec3d& bgr, double turn_deg) {
  const double b = bgr[0], g = bgr[1], r = bgr[2];
  const double value = std::max({r, g, b});
  const double chroma = value - std::min({r, g, b});
  if (chroma <= 0.0) return bgr;
  double hue_deg = 0.0;
  if (value == r) {
    hue_deg = 60.0 * (g - b) / chroma;
  } else if (value == g) {
    hue_deg = 60.0 * (2.0 + (b - r) / chroma);
  } else {
    hue_deg = 60.0 * (4.0 + (r - g) / chroma);
  }
  hue_deg = std::fmod(hue_deg + turn_deg + 360.0, 360.0);
  // The channel at hue h: value - chroma * clamp(min(k, 4 - k), 0, 1), k = (n + h / 60) mod 6.
  const auto channel = [&](double n) {
    const double k = std::fmod(n + hue_deg / 60.0, 6.0);
    return value - chroma * std::clamp(std::min(k, 4.0 - k), 0.0, 1.0);
  };
  return {channel(1.0), channel(3.0), channel(5.0)};
}

// `bgr` with its HSV saturation scaled by `scale` (at most to full saturation), its hue and value
// kept: each channel's distance below the largest scaled.
cv::Vec3d saturationScaled(const cv::Vec3d& bgr, double scale) {
  const double value = std::max({bgr[0], bgr[1], bgr[2]});
  const double chroma = value - std::min({bgr[0], bgr[1], bgr[2]});
  if (chroma <= 0.0) return bgr;
  const double applied = std::min(scale, value / chroma);
  cv::Vec3d scaled;
  for (int channel = 0; channel < 3; ++channel) {
    scaled[channel] = value - (value - bgr[channel]) * applied;
  }
  return scaled;
}

std::string colourText(const world::RgbColor& color) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%02x%02x%02x", color.r, color.g, color.b);
  return text;
}

// An RGB colour as OpenCV's BGR triple.
cv::Vec3d bgrOf(const world::RgbColor& color) {
  return {static_cast<double>(color.b), static_cast<double>(color.g), static_cast<double>(color.r)};
}

cv::Vec3d floorBgr(const DetectorParams& params) { return bgrOf(params.floor_color); }

// (b, g, r) as the white balance leaves it: the floor's channels brought to their mean.
cv::Vec3d balancedBgr(const cv::Vec3d& bgr, const cv::Vec3d& floor_bgr) {
  const double floor_level = (floor_bgr[0] + floor_bgr[1] + floor_bgr[2]) / 3.0;
  return {bgr[0] * floor_level / floor_bgr[0], bgr[1] * floor_level / floor_bgr[1],
          bgr[2] * floor_level / floor_bgr[2]};
}

cv::Vec3d balancedBgr(const world::RgbColor& color, const cv::Vec3d& floor_bgr) {
  return balancedBgr(bgrOf(color), floor_bgr);
}

// True when a surface of `color` (in the light the floor has its configured colour) passes the green
// pixel tests and the blob hue test of `gates`.
bool passesGreenTests(const ColourGates& gates, const DetectorParams& params,
                      const world::RgbColor& color) {
  const cv::Vec3d bgr = balancedBgr(color, floorBgr(params));
  if (bgr[1] <= bgr[2] || std::max(bgr[0], bgr[2]) > gates.green_max_other_to_green * bgr[1]) {
    return false;
  }
  const double hue = (bgr[0] - bgr[2]) / (bgr[1] - bgr[2]);
  return hue >= gates.green_min_hue && hue <= gates.green_max_hue;
}

}  // namespace

ColourGates colourGates(const DetectorParams& params) {
  const cv::Vec3d floor_bgr = floorBgr(params);
  if (floor_bgr[0] <= 0.0 || floor_bgr[1] <= 0.0 || floor_bgr[2] <= 0.0) {
    const world::RgbColor& floor = params.floor_color;
    throw std::invalid_argument("the floor colour needs every channel above 0, got red " +
                                std::to_string(floor.r) + ", green " + std::to_string(floor.g) +
                                ", blue " + std::to_string(floor.b));
  }
  ColourGates gates;
  gates.green_expected_bgr = balancedBgr(params.green_tape_color, floor_bgr);
  gates.yellow_expected_bgr = balancedBgr(params.yellow_tape_color, floor_bgr);
  const cv::Vec3d& green = gates.green_expected_bgr;
  const cv::Vec3d& yellow = gates.yellow_expected_bgr;
  if (green[1] <= std::max(green[0], green[2])) {
    throw std::invalid_argument("the green tape colour " + colourText(params.green_tape_color) +
                                " is not green on this floor: its green must exceed its red and "
                                "blue once the floor is balanced to grey");
  }
  if (yellow[0] >= std::min(yellow[1], yellow[2])) {
    throw std::invalid_argument("the yellow tape colour " + colourText(params.yellow_tape_color) +
                                " is not yellow on this floor: its blue must be below its red and "
                                "green once the floor is balanced to grey");
  }
  if (!(params.tape_saturation_uncertainty >= 0.0 &&
        params.tape_saturation_uncertainty <= kMaxTapeSaturationUncertainty)) {
    throw std::invalid_argument("tape_saturation_uncertainty must be within 0.." +
                                std::to_string(kMaxTapeSaturationUncertainty) + ", got " +
                                std::to_string(params.tape_saturation_uncertainty));
  }
  if (!(params.tape_hue_uncertainty_deg >= 0.0 &&
        params.tape_hue_uncertainty_deg <= kMaxTapeHueUncertaintyDeg)) {
    throw std::invalid_argument("tape_hue_uncertainty_deg must be within 0.." +
                                std::to_string(kMaxTapeHueUncertaintyDeg) + ", got " +
                                std::to_string(params.tape_hue_uncertainty_deg));
  }
  gates.green_expected_hue = (green[0] - green[2]) / (green[1] - green[2]);
  // Each test is set by the loosest of the tape's colour and that colour turned by the hue
  // uncertainty either way (same saturation and value).
  const double share = params.min_saturation_share;  // 1 - ratio becomes share * (1 - ratio)
  const cv::Vec3d map_green = bgrOf(params.green_tape_color);
  gates.green_max_other_to_green = 0.0;
  gates.green_min_hue = gates.green_expected_hue;
  gates.green_max_hue = gates.green_expected_hue;
  gates.yellow_max_blue_to_red_green = 0.0;
  gates.yellow_min_green_to_red = yellow[1] / yellow[2];
  gates.yellow_min_red_to_green = yellow[2] / yellow[1];
  for (const double turn_deg :
       {-params.tape_hue_uncertainty_deg, 0.0, params.tape_hue_uncertainty_deg}) {
    const cv::Vec3d g = hueTurned(green, turn_deg);
    gates.green_max_other_to_green =
        std::max(gates.green_max_other_to_green, 1.0 - share * (1.0 - std::max(g[0], g[2]) / g[1]));
    // The hue window holds the tape's family as it lies on the floor -- the map's colour turned
    // and its saturation scaled within the uncertainties, under the floor's light -- seen through
    // the white balance. The hue (b - r) / (g - r) of a colour does not change with its saturation,
    // but the balance's gains differ from channel to channel (the floor is not grey), and the
    // balanced hue of a paler tape lies further towards the floor's complement.
    for (const double saturation_scale : {1.0 - params.tape_saturation_uncertainty, 1.0,
                                          1.0 + params.tape_saturation_uncertainty}) {
      const cv::Vec3d member = balancedBgr(
          saturationScaled(hueTurned(map_green, turn_deg), saturation_scale), floor_bgr);
      if (member[1] <= member[2]) continue;  // no longer green over red: no hue of this measure
      const double hue = (member[0] - member[2]) / (member[1] - member[2]);
      gates.green_min_hue = std::min(gates.green_min_hue, hue);
      gates.green_max_hue = std::max(gates.green_max_hue, hue);
    }
    const cv::Vec3d y = hueTurned(yellow, turn_deg);
    gates.yellow_max_blue_to_red_green = std::max(
        gates.yellow_max_blue_to_red_green, 1.0 - share * (1.0 - y[0] / ((y[1] + y[2]) / 2.0)));
    gates.yellow_min_green_to_red = std::min(gates.yellow_min_green_to_red, y[1] / y[2]);
    gates.yellow_min_red_to_green = std::min(gates.yellow_min_red_to_green, y[2] / y[1]);
  }
  gates.green_min_hue -= params.green_hue_warm_tolerance;
  gates.green_max_hue += params.green_hue_cold_tolerance;
  gates.yellow_min_green_to_red *= 1.0 - params.yellow_orange_tolerance;
  gates.yellow_min_red_to_green *= 1.0 - params.yellow_green_tolerance;
  return gates;
}

DetectorParams useMapLandmarks(DetectorParams params, const world::LabMap& map) {
  if (map.green) {
    params.green_tape_color = map.green->color;
    params.green_length_mm = map.green->area.length_mm;
    params.green_depth_mm = map.green->area.width_mm;
  }
  if (map.yellow) {
    params.yellow_tape_color = map.yellow->color;
    params.yellow_width_mm = map.yellow->width_mm;
  }
  params.floor_patches.clear();
  for (const world::Distractor& distractor : map.distractors) {
    if (distractor.height_mm <= 0.0) params.floor_patches.push_back(distractor);
  }
  return params;
}

// The opening keeps only pixels `raw` has, so it runs on their bounding box grown by its reach
// (erosion, then dilation, one pixel each), whose outer ring is all zero.
void openBlobs(const cv::Mat& raw, cv::Mat& opened, std::vector<std::vector<cv::Point>>& contours) {
  openBlobs(raw, cv::boundingRect(raw), opened, contours);
}

void openBlobs(const cv::Mat& raw, const cv::Rect& nonzero_box, cv::Mat& opened,
               std::vector<std::vector<cv::Point>>& contours) {
  opened.create(raw.size(), CV_8UC1);
  clearMask(opened);
  contours.clear();
  const cv::Rect& box = nonzero_box;
  if (box.empty()) return;
  constexpr int kReachPx = 2;
  const cv::Rect reach = cv::Rect(box.x - kReachPx, box.y - kReachPx, box.width + 2 * kReachPx,
                                  box.height + 2 * kReachPx) &
                         cv::Rect(0, 0, raw.cols, raw.rows);
  openMask3x3(raw, reach, opened);
  cv::findContours(opened(reach), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, reach.tl());
}

LandmarkDetector::LandmarkDetector(DetectorParams params)
    : params_(params),
      gates_(colourGates(params_)),
      smallest_camera_(movedMount(params_.camera, params_.mount_tilt_uncertainty_deg,
                                  params_.mount_height_uncertainty_mm)),
      largest_camera_(movedMount(params_.camera, -params_.mount_tilt_uncertainty_deg,
                                 -params_.mount_height_uncertainty_mm)) {
  for (const world::Distractor& patch : params_.floor_patches) {
    if (passesGreenTests(gates_, params_, patch.color)) green_like_patches_.push_back(patch);
  }
}

LandmarkDetection LandmarkDetector::detect(const cv::Mat& image_bgr, double taken_at_s) {
  if (image_bgr.type() != CV_8UC3 || image_bgr.cols != kFullWidthPx ||
      image_bgr.rows != kFullHeightPx) {
    throw std::invalid_argument("LandmarkDetector::detect needs a 320x240 8-bit BGR image, got " +
                                describeMat(image_bgr));
  }
  blobs_.clear();
  halveToPlanes(image_bgr, half_planes_);
  estimateWhiteBalance();
  LandmarkDetection detection;
  frame_bgr_ = &image_bgr;
  detection.green = findGreen(taken_at_s);
  detection.yellow = findYellow(image_bgr, taken_at_s);
  return detection;
}

void LandmarkDetector::estimateWhiteBalance() {
  // The thumbnail: every eighth pixel of the half-resolution frame, as cv::resize with
  // cv::INTER_NEAREST takes them. Its 300 pixels are handled here, where OpenCV's calls would cost
  // more than their work; each step gives what the OpenCV call it stands for gives.
  constexpr int kThumbStepPx = kHalfWidthPx / kThumbWidthPx;
  static_assert(kThumbStepPx * kThumbWidthPx == kHalfWidthPx &&
                kThumbStepPx * kThumbHeightPx == kHalfHeightPx);
  constexpr int kThumbPixels = kThumbWidthPx * kThumbHeightPx;
  // Planar, so that the loops below run without a branch per pixel (which pixels are neutral is
  // data: a branch on it would be mispredicted often).
  std::array<std::array<std::uint8_t, kThumbPixels>, 3> thumb{};
  for (int y = 0; y < kThumbHeightPx; ++y) {
    for (int channel = 0; channel < 3; ++channel) {
      const std::uint8_t* row = half_planes_[channel].ptr<std::uint8_t>(kThumbStepPx * y);
      for (int x = 0; x < kThumbWidthPx; ++x) {
        thumb[channel][y * kThumbWidthPx + x] = row[kThumbStepPx * x];
      }
    }
  }
  // The mean colour of the thumbnail's pixels whose `neutral` entry is 1 (all when null), as
  // cv::mean gives it: integer sums times the reciprocal of the count.
  const auto thumbMean = [&thumb](const std::array<std::uint8_t, kThumbPixels>* neutral) {
    int sums[3] = {0, 0, 0};
    int count = kThumbPixels;
    if (neutral == nullptr) {
      for (int channel = 0; channel < 3; ++channel) {
        for (int i = 0; i < kThumbPixels; ++i) sums[channel] += thumb[channel][i];
      }
    } else {
      count = 0;
      for (int i = 0; i < kThumbPixels; ++i) count += (*neutral)[i];
      for (int channel = 0; channel < 3; ++channel) {
        for (int i = 0; i < kThumbPixels; ++i) sums[channel] += thumb[channel][i] * (*neutral)[i];
      }
    }
    const double scale = count > 0 ? 1.0 / count : 0.0;
    return cv::Scalar(sums[0] * scale, sums[1] * scale, sums[2] * scale);
  };
  // Grey world over the near-neutral pixels only, in two passes: first those of low saturation as
  // they come (a colour-temperature shift leaves the grey floor below kNeutralSaturation[0]), then
  // those that look neutral under the first estimate. Tape, distractors and a landmark filling much
  // of the view never take part. Too few neutral pixels: grey world over the whole frame.
  cv::Scalar mean_bgr = thumbMean(nullptr);
  gains_bgr_ = {1.0, 1.0, 1.0};
  bool found_neutral = false;
  std::array<std::uint8_t, kThumbPixels> neutral{};
  for (const int max_saturation : kNeutralSaturation) {
    // Balanced as cv::transform applies a diagonal matrix to 8-bit pixels: gain (as a float)
    // times level, rounded to the nearest and saturated.
    const float gains[3] = {static_cast<float>(gains_bgr_[0]), static_cast<float>(gains_bgr_[1]),
                            static_cast<float>(gains_bgr_[2])};
    // Then its HSV saturation and value, as cv::cvtColor(COLOR_BGR2HSV) gives them.
    int neutral_count = 0;
    for (int i = 0; i < kThumbPixels; ++i) {
      std::array<std::uint8_t, 3> balanced{};
      for (int channel = 0; channel < 3; ++channel) {
        balanced[channel] = cv::saturate_cast<uchar>(gains[channel] * thumb[channel][i]);
      }
      const int value = std::max({balanced[0], balanced[1], balanced[2]});
      const bool is_neutral =
          (hsvSaturation(balanced[0], balanced[1], balanced[2]) <= max_saturation) &
          (value >= kNeutralMinValue);
      neutral[i] = static_cast<std::uint8_t>(is_neutral);
      neutral_count += is_neutral;
    }
    if (neutral_count < kNeutralMinShare * kThumbPixels) break;
    mean_bgr = thumbMean(&neutral);
    gains_bgr_ = greyWorldGains(mean_bgr, params_.max_white_balance_gain);
    found_neutral = true;
  }
  if (!found_neutral) {
    mean_bgr = thumbMean(nullptr);
    gains_bgr_ = greyWorldGains(mean_bgr, params_.max_white_balance_gain);
  }
  mean_level_ =
      (mean_bgr[0] * gains_bgr_[0] + mean_bgr[1] * gains_bgr_[1] + mean_bgr[2] * gains_bgr_[2]) /
      3.0;
}

LandmarkDetector::Footprint LandmarkDetector::footprint(const std::vector<cv::Point>& contour,
                                                        double scale, int row_offset,
                                                        const robot::CameraModel& camera) {
  // Pixel centres of a mask scaled by 1/scale sit at scale * i + (scale - 1) / 2 in full resolution.
  floor_points_.clear();
  const double shift = (scale - 1.0) / 2.0;
  for (const cv::Point& point : contour) {
    const cv::Point2d floor =
        floorFromLensMm(camera, {scale * point.x + shift, scale * point.y + shift + row_offset});
    // (A pixel beyond the horizon lands 1000 m away: such a blob fails every size check.)
    floor_points_.emplace_back(static_cast<float>(floor.x), static_cast<float>(floor.y));
  }
  // On the convex hull: the width (smallest extent over all directions, rotating calipers: the
  // extent across one of the hull's edges) and the diameter. Any part of a 420 x 180 rectangle is
  // at most 180 wide and as long as its diagonal, however it is cut.
  Footprint result;
  result.area_mm2 = cv::contourArea(floor_points_);
  cv::convexHull(floor_points_, floor_hull_);
  const std::size_t n = floor_hull_.size();
  if (n < 3) return result;
  result.short_mm = 1e12;
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Point2f edge = floor_hull_[(i + 1) % n] - floor_hull_[i];
    const double length = std::hypot(edge.x, edge.y);
    if (length < 1e-6) continue;
    double extent = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const cv::Point2f offset = floor_hull_[j] - floor_hull_[i];
      extent = std::max(extent, std::abs(edge.cross(offset)) / length);
      result.long_mm =
          std::max(result.long_mm, static_cast<double>(std::hypot(offset.x, offset.y)));
    }
    result.short_mm = std::min(result.short_mm, extent);
  }
  return result;
}

Observation LandmarkDetector::findGreen(double taken_at_s) {
  // Three tests on (b, g, r, 1) with the gains folded in, each to be passed by the margin:
  //   q g' - r' , q g' - b' , g' - level (the last one shifted so that its margin is the level).
  const double q = gates_.green_max_other_to_green;
  const double gb = gains_bgr_[0], gg = gains_bgr_[1], gr = gains_bgr_[2];
  const double margin = params_.colour_margin_levels;
  const double level = params_.green_min_level_fraction * mean_level_;
  const cv::Matx34d tests(0.0, q * gg, -gr, 0.0, -gb, q * gg, 0.0, 0.0, 0.0, gg, 0.0,
                          margin - level);
  // A 3x3 Gaussian first: sensor noise would otherwise break a large green object (a box face) into
  // fragments small enough to pass for a partial landmark. The strip joins the rectangle: a pixel
  // that also passes the yellow tests is strip. (Under a white balance that lifts green -- a
  // magenta floor balanced to grey -- the yellow strip can pass the tests of a blue-green tape and
  // would widen the rectangle's footprint.) One pass (smoothedGreenMask).
  const cv::Rect green_box =
      smoothedGreenMask(half_planes_, fixedPointTests(tests, margin),
                        fixedPointTests(yellowTests(), margin), green_raw_mask_);
  std::vector<std::vector<cv::Point>> contours;
  openBlobs(green_raw_mask_, green_box, green_mask_, contours);
  // Areas in half-resolution pixels; one is four full-resolution pixels.
  const double min_area = params_.green_min_area_px / 4.0;
  const double rectangle_area_mm2 = params_.green_length_mm * params_.green_depth_mm;
  // The largest footprint a piece of the rectangle may show with its far edge at full-resolution
  // row `top_row_px`: the margin grows with the floor a pixel covers there (far away, one pixel of
  // blur or quantisation is a few centimetres of floor).
  struct Limits {
    double long_mm, short_mm, area_mm2;
  };
  const auto limitsAt = [this](double column_px, double top_row_px) {
    const double slack_mm =
        params_.footprint_margin_mm +
        params_.footprint_margin_px * floorMmPerPixelRow(params_.camera, {column_px, top_row_px});
    return Limits{std::hypot(params_.green_length_mm, params_.green_depth_mm) + slack_mm,
                  params_.green_depth_mm + slack_mm,
                  (params_.green_length_mm + slack_mm) * (params_.green_depth_mm + slack_mm)};
  };
  const double min_area_mm2 = params_.green_min_floor_share * rectangle_area_mm2;
  const double min_isolated_area_mm2 = params_.green_min_isolated_floor_share * rectangle_area_mm2;
  // The least diameter the whole rectangle shows on the floor: its diagonal, short by the margin
  // (the outline runs inside the blob's edge pixels).
  const auto wholeDiameterAtLeast = [this](const Limits& limits) {
    const double slack_mm = limits.short_mm - params_.green_depth_mm;
    return std::hypot(params_.green_length_mm, params_.green_depth_mm) - slack_mm;
  };

  // Every blob big enough to be a piece of the landmark, and whether it could be the landmark.
  struct Candidate {
    std::size_t contour_index = 0;
    std::size_t report_index = 0;
    cv::Rect box;
    BlobMoments blob;
    double solidity = 0.0;
    Limits limits{};
    // Larger on the floor than the rectangle, or a standing face (standsUp): not the rectangle
    // nor a piece of it, and blobs along its edge are fragments of it.
    bool foreign = false;
    bool exact = false;  // `blob` from the pixels, not just the outline
    bool plausible = false;
  };
  std::vector<Candidate> candidates;
  std::vector<cv::Point> hull;
  for (std::size_t index = 0; index < contours.size(); ++index) {
    const auto& contour = contours[index];
    Candidate candidate;
    candidate.contour_index = index;
    candidate.box = cv::boundingRect(contour);
    if (candidate.box.area() < min_area) continue;
    candidate.blob = outlineMoments(contour, candidate.box);
    if (candidate.blob.area_px < min_area) continue;
    candidate.solidity = solidity(contour, candidate.blob.area_px, hull);
    const Footprint floor = footprint(contour, 2.0, 0, params_.camera);
    BlobReport report{Landmark::kGreen,
                      toFullResolution(candidate.box),
                      static_cast<int>(4.0 * candidate.blob.area_px),
                      floor.long_mm,
                      floor.short_mm,
                      floor.area_mm2,
                      ""};
    const bool at_border = touchesBorder(candidate.box, kHalfWidthPx, kHalfHeightPx);
    candidate.limits =
        limitsAt(2.0 * (candidate.box.x + candidate.box.width / 2.0), 2.0 * candidate.box.y);
    const auto exceeds = [&limits = candidate.limits](const Footprint& seen) {
      return seen.long_mm > limits.long_mm || seen.short_mm > limits.short_mm ||
             seen.area_mm2 > limits.area_mm2;
    };
    // Too large through the configured camera and through the one that shows the floor smallest.
    const bool oversize = exceeds(floor) && exceeds(footprint(contour, 2.0, 0, smallest_camera_));
    candidate.foreign = oversize;
    // Too small through the configured camera and through the one that shows the floor largest.
    const auto floorAreaAtMost = [&](double area_mm2) {
      return floor.area_mm2 < area_mm2 &&
             footprint(contour, 2.0, 0, largest_camera_).area_mm2 < area_mm2;
    };
    if (oversize) {
      report.verdict = "larger on the floor than the rectangle";
    } else if (candidate.solidity < params_.green_min_solidity) {
      report.verdict = "not convex";
    } else if (floorAreaAtMost(min_area_mm2)) {
      report.verdict = "too small on the floor";
    } else if (!at_border && floorAreaAtMost(min_isolated_area_mm2)) {
      report.verdict = "too small on the floor for a whole rectangle";
    } else if (!at_border && !green_like_patches_.empty() &&
               floor.long_mm < wholeDiameterAtLeast(candidate.limits) &&
               footprint(contour, 2.0, 0, largest_camera_).long_mm <
                   wholeDiameterAtLeast(candidate.limits) &&
               wholePatchLike(contour, candidate.limits.short_mm - params_.green_depth_mm)) {
      report.verdict = "a floor patch of the map, whole";
    } else {
      // Only now the exact pixels: the outline says nothing about holes (a green ring).
      candidate.blob = blobMoments(green_mask_, contour, candidate.box, blob_scratch_);
      candidate.exact = true;
      const double outline_area_px =
          std::abs(cv::contourArea(contour)) + cv::arcLength(contour, true) / 2.0 + 1.0;
      const bool hollow = candidate.blob.area_px < params_.green_min_solidity * outline_area_px;
      const std::optional<double> hue = hollow ? std::nullopt : greenHue(candidate.box);
      if (hue) report.hue = *hue;
      // Cut by the top border and no other: the far part of the rectangle, or the foot of
      // something standing on the floor beyond.
      const bool only_top_border = candidate.box.y <= 0 && candidate.box.x > 0 &&
                                   candidate.box.x + candidate.box.width < kHalfWidthPx &&
                                   candidate.box.y + candidate.box.height < kHalfHeightPx;
      if (hollow) {
        report.verdict = "hollow";
      } else if (hue && (*hue < gates_.green_min_hue || *hue > gates_.green_max_hue)) {
        report.verdict = "not the tape's hue";
      } else if (only_top_border && standsUp(contour)) {
        report.verdict = "sides spread away like a standing face's";
        candidate.foreign = true;
      } else if (candidate.box.y <= 0 && showsTwoFaces(contour)) {
        report.verdict = "two faces meeting at a vertical edge, like a box's corner";
        candidate.foreign = true;
      } else {
        candidate.plausible = true;
      }
    }
    candidate.report_index = blobs_.size();
    blobs_.push_back(report);
    candidates.push_back(candidate);
  }

  // Blobs along the edge of a green object too large to be the rectangle are fragments of it
  // (noise breaks up its outline), not the landmark.
  for (auto& candidate : candidates) {
    if (!candidate.plausible) continue;
    const cv::Point2f centre(static_cast<float>(candidate.blob.centroid_x),
                             static_cast<float>(candidate.blob.centroid_y));
    const double reach_px = std::max(4, std::max(candidate.box.width, candidate.box.height));
    for (const auto& other : candidates) {
      if (!other.foreign) continue;
      const double outside_px = -cv::pointPolygonTest(contours[other.contour_index], centre, true);
      if (outside_px <= reach_px) {
        candidate.plausible = false;
        blobs_[candidate.report_index].verdict = "fragment of a larger green object";
        break;
      }
    }
  }

  // The landmark is the largest plausible blob...
  const Candidate* main = nullptr;
  for (const auto& candidate : candidates) {
    if (candidate.plausible && (main == nullptr || candidate.blob.area_px > main->blob.area_px)) {
      main = &candidate;
    }
  }
  if (main == nullptr) return Observation::notSeen(taken_at_s);
  blobs_[main->report_index].verdict = "landmark";
  // ... together with the pieces an occluder cut off it: blobs that continue the main blob's
  // rectangle (their centre lies within its minimum-area rectangle stretched to three times its
  // length, at most a little wider), or sizeable blobs right next to it, as long as main blob and
  // piece together still fit in the rectangle on the floor. Small things elsewhere nearby are more
  // likely distractors. The reported centroid is that of all visible landmark pixels.
  const cv::RotatedRect fitted = cv::minAreaRect(contours[main->contour_index]);
  const bool width_is_long = fitted.size.width >= fitted.size.height;
  const double long_half = std::max(fitted.size.width, fitted.size.height) / 2.0;
  const double short_half = std::min(fitted.size.width, fitted.size.height) / 2.0;
  const double angle = fitted.angle * CV_PI / 180.0;
  const cv::Point2d long_axis = width_is_long ? cv::Point2d(std::cos(angle), std::sin(angle))
                                              : cv::Point2d(-std::sin(angle), std::cos(angle));
  const int grow_px = std::max(main->box.width, main->box.height) / 4;
  const cv::Rect neighbourhood(main->box.x - grow_px, main->box.y - grow_px,
                               main->box.width + 2 * grow_px, main->box.height + 2 * grow_px);
  auto isPiece = [&](const Candidate& candidate) {
    if (candidate.foreign) return false;
    const cv::Point2d offset(candidate.blob.centroid_x - fitted.center.x,
                             candidate.blob.centroid_y - fitted.center.y);
    const double along = std::abs(offset.dot(long_axis));
    const double across = std::abs(offset.cross(long_axis));
    const bool continues_it = along <= 3.0 * long_half && across <= 1.25 * short_half + 1.0;
    const bool big_neighbour = !(candidate.box & neighbourhood).empty() &&
                               candidate.blob.area_px >= kMinPieceShare * main->blob.area_px;
    if (!continues_it && !big_neighbour) return false;
    // Together they must still fit in the rectangle on the floor.
    std::vector<cv::Point> both = contours[main->contour_index];
    const auto& piece = contours[candidate.contour_index];
    both.insert(both.end(), piece.begin(), piece.end());
    const cv::Rect joined = main->box | candidate.box;
    const Limits limits = limitsAt(2.0 * (joined.x + joined.width / 2.0), 2.0 * joined.y);
    const Footprint together = footprint(both, 2.0, 0, params_.camera);
    return together.long_mm <= limits.long_mm && together.short_mm <= limits.short_mm;
  };
  // Exact pixel moments (holes excluded) for what is reported.
  double area = 0.0, sum_x = 0.0, sum_y = 0.0;
  for (const auto& candidate : candidates) {
    if (&candidate != main) {
      if (!isPiece(candidate)) continue;
      blobs_[candidate.report_index].verdict = "piece";
    }
    const BlobMoments exact = candidate.exact
                                  ? candidate.blob
                                  : blobMoments(green_mask_, contours[candidate.contour_index],
                                                candidate.box, blob_scratch_);
    area += exact.area_px;
    sum_x += exact.area_px * exact.centroid_x;
    sum_y += exact.area_px * exact.centroid_y;
  }
  if (area <= 0.0) return Observation::notSeen(taken_at_s);
  Observation green;
  green.taken_at_s = taken_at_s;
  green.x = static_cast<int>(std::lround(2.0 * sum_x / area + 0.5));
  green.y = static_cast<int>(std::lround(2.0 * sum_y / area + 0.5));
  green.pixel_count = static_cast<int>(std::lround(4.0 * area));
  // Confidence grows with size up to 400 full-resolution pixels, scaled by how convex it is.
  green.confidence = std::min(1.0, main->blob.area_px / 100.0) * main->solidity;
  return green;
}

std::optional<double> LandmarkDetector::greenHue(const cv::Rect& half_box) {
  // blob_scratch_ holds the blob's pixels within `half_box` (blobMoments): their brightest green
  // and mean colour, as cv::minMaxLoc and cv::mean with that mask give them.
  const MaskedPlaneSums blob = maskedPlaneSums(half_planes_, half_box, blob_scratch_);
  if (blob.max[1] >= params_.green_hue_saturation_level) return std::nullopt;
  const std::array<double, 3> mean = blob.mean();
  const double blue = mean[0] * gains_bgr_[0];
  const double green = mean[1] * gains_bgr_[1];
  const double red = mean[2] * gains_bgr_[2];
  return green > red ? (blue - red) / (green - red) : 1.0;
}

const world::Distractor* LandmarkDetector::wholePatchLike(const std::vector<cv::Point>& contour,
                                                          double slack_mm) {
  for (const robot::CameraModel* camera : {&params_.camera, &smallest_camera_, &largest_camera_}) {
    const Footprint seen = footprint(contour, 2.0, 0, *camera);
    for (const world::Distractor& patch : green_like_patches_) {
      const double wide = std::max(patch.footprint.length_mm, patch.footprint.width_mm);
      const double narrow = std::min(patch.footprint.length_mm, patch.footprint.width_mm);
      if (std::abs(seen.long_mm - std::hypot(wide, narrow)) <= slack_mm &&
          std::abs(seen.short_mm - narrow) <= slack_mm &&
          seen.area_mm2 >= std::max(0.0, wide - slack_mm) * std::max(0.0, narrow - slack_mm) &&
          seen.area_mm2 <= (wide + slack_mm) * (narrow + slack_mm)) {
        return &patch;
      }
    }
  }
  return nullptr;
}

bool LandmarkDetector::standsUp(const std::vector<cv::Point>& contour) {
  // The outline's corners: its hull with the staircase of the half-resolution mask smoothed out.
  std::vector<cv::Point> hull, corners;
  cv::convexHull(contour, hull);
  cv::approxPolyDP(hull, corners, 1.0, true);
  const int n = static_cast<int>(corners.size());
  if (n < 4)
    return false;  // a triangle: two sides meeting at the near corner, as a floor
                   // rectangle's may
  // The top edge's ends on the border row (or within the smoothing's pixel of it), and below each
  // the corner where that side ends.
  const auto onTop = [&](int i) { return corners[i].y <= 1; };
  int left = -1, right = -1;
  for (int i = 0; i < n; ++i) {
    if (!onTop(i)) continue;
    if (left < 0 || corners[i].x < corners[left].x) left = i;
    if (right < 0 || corners[i].x > corners[right].x) right = i;
  }
  if (left < 0 || left == right) return false;
  const auto cornerBelow = [&](int i) {
    const int previous = (i + n - 1) % n, next = (i + 1) % n;
    if (!onTop(previous) && onTop(next)) return previous;
    if (!onTop(next) && onTop(previous)) return next;
    return -1;
  };
  const int left_below = cornerBelow(left), right_below = cornerBelow(right);
  if (left_below < 0 || right_below < 0 || left_below == right_below) return false;

  // On the floor, from the point below the lens. A camera tilted down further than the real one
  // makes parallel floor lines converge away from it; the steepest within the uncertainty shows a
  // rectangle's sides parallel or converging away whatever the real tilt.
  const robot::CameraModel& camera = smallest_camera_;
  const auto fullPx = [](const cv::Point& half) {
    return cv::Point2d(2.0 * half.x + 0.5, 2.0 * half.y + 0.5);
  };
  struct Side {
    cv::Point2d top_px, bottom_px, top_mm, bottom_mm;
  };
  const auto side = [&](int top, int bottom) {
    Side s{fullPx(corners[top]), fullPx(corners[bottom]), {}, {}};
    s.top_mm = floorFromLensMm(camera, s.top_px);
    s.bottom_mm = floorFromLensMm(camera, s.bottom_px);
    return s;
  };
  const Side left_side = side(left, left_below), right_side = side(right, right_below);
  // A side too short to judge (DetectorParams::green_min_judged_side_px) says nothing.
  for (const Side* s : {&left_side, &right_side}) {
    const cv::Point2d run_px = s->bottom_px - s->top_px;
    if (std::hypot(run_px.x, run_px.y) < params_.green_min_judged_side_px) return false;
  }
  // Along the top edge (left to right) and across it towards the camera.
  cv::Point2d along = right_side.top_mm - left_side.top_mm;
  const double top_mm = std::hypot(along.x, along.y);
  if (top_mm < 1e-6) return false;
  along /= top_mm;
  cv::Point2d towards(-along.y, along.x);
  if (towards.dot(-left_side.top_mm) < 0.0) towards = -towards;
  // Each side's angle from `towards`, positive when it leans inwards (towards the other side)
  // on its way to the camera, and how far its direction is uncertain: its ends moved across it
  // by the edge uncertainty.
  const auto leanAndSlack = [&](const Side& s, double inwards) {
    const cv::Point2d run_mm = s.bottom_mm - s.top_mm;
    const double length_mm = std::hypot(run_mm.x, run_mm.y);
    const double lean = std::atan2(inwards * run_mm.dot(along), run_mm.dot(towards));
    cv::Point2d across_px(-(s.bottom_px.y - s.top_px.y), s.bottom_px.x - s.top_px.x);
    across_px *=
        params_.green_edge_uncertainty_px / std::max(1e-9, std::hypot(across_px.x, across_px.y));
    const cv::Point2d top_moved = floorFromLensMm(camera, s.top_px + across_px) - s.top_mm;
    const cv::Point2d bottom_moved = floorFromLensMm(camera, s.bottom_px + across_px) - s.bottom_mm;
    const double moved_mm =
        std::hypot(top_moved.x, top_moved.y) + std::hypot(bottom_moved.x, bottom_moved.y);
    return std::pair{lean, std::atan2(moved_mm, std::max(length_mm, 1e-9))};
  };
  const auto [left_lean, left_slack] = leanAndSlack(left_side, 1.0);
  const auto [right_lean, right_slack] = leanAndSlack(right_side, -1.0);
  if (right_side.bottom_mm.dot(towards) - right_side.top_mm.dot(towards) <= 0.0 ||
      left_side.bottom_mm.dot(towards) - left_side.top_mm.dot(towards) <= 0.0) {
    return false;  // a side that does not come towards the camera: no such reading
  }
  // The angle at which the sides spread away from the camera: 0 for parallel sides, negative when
  // they meet beyond the border, 90 deg when they meet at a near corner of a rectangle.
  const double spread = left_lean + right_lean;
  const double slack = left_slack + right_slack;
  return spread - slack > 0.0 && spread + slack < CV_PI / 2.0;
}

bool LandmarkDetector::showsTwoFaces(const std::vector<cv::Point>& contour) const {
  // The outline's lowest corner, where two sides climbing one to each side meet (a V): the near
  // corner of a turned floor rectangle, or the foot of the edge between two faces of a box.
  std::vector<cv::Point> hull, corners;
  cv::convexHull(contour, hull);
  cv::approxPolyDP(hull, corners, 1.0, true);
  const int n = static_cast<int>(corners.size());
  if (n < 3) return false;
  int lowest = 0;
  for (int i = 1; i < n; ++i) {
    if (corners[i].y > corners[lowest].y) lowest = i;
  }
  const cv::Point& apex_half = corners[lowest];
  const cv::Point& previous = corners[(lowest + n - 1) % n];
  const cv::Point& next = corners[(lowest + 1) % n];
  constexpr int kMinClimbHalfPx = 2;  // a V, not a flat foot's staircase
  if (apex_half.y - previous.y < kMinClimbHalfPx || apex_half.y - next.y < kMinClimbHalfPx ||
      (previous.x - apex_half.x) * (next.x - apex_half.x) >= 0) {
    return false;
  }
  const cv::Point2d apex(2.0 * apex_half.x + 0.5, 2.0 * apex_half.y + 0.5);
  const std::optional<Eigen::Vector2d> foot = params_.camera.floorPointAt({apex.x, apex.y});
  if (!foot) return false;
  constexpr double kProbeHeightMm = 100.0;
  const std::optional<Eigen::Vector2d> above =
      params_.camera.pixelOf({foot->x(), foot->y(), kProbeHeightMm});
  if (!above) return false;
  cv::Point2d up(above->x() - apex.x, above->y() - apex.y);
  const double up_px = std::hypot(up.x, up.y);
  if (up_px < 1e-9 || up.y >= 0.0) return false;
  up /= up_px;
  const cv::Point2d across(-up.y, up.x);
  const double line_px = apex.y / -up.y;  // from the apex up to the top border

  // Levels (white-balanced b + g + r) of the pixels inside the blob -- their half-resolution
  // neighbourhood all green, so no pixel of the blob's own edge -- on lines parallel to that
  // vertical: near (kNearPx..kNearPx + 1 to each side) and far (kFarPx - 1..kFarPx), each near
  // side also split into the lower and upper half of the line.
  constexpr int kNearPx = 2, kFarPx = 6;
  struct Sums {
    double sum = 0.0, sum_sq = 0.0;
    int count = 0;
    void add(double level) {
      sum += level;
      sum_sq += level * level;
      ++count;
    }
    double mean() const { return count > 0 ? sum / count : 0.0; }
    double variance() const {
      return count > 0 ? std::max(0.0, sum_sq / count - mean() * mean()) : 0.0;
    }
  };
  Sums near[2], far[2], near_half[2][2];  // [side][half]
  const cv::Mat& image = *frame_bgr_;
  const auto insideBlob = [&](int x, int y) {
    const int hx = x / 2, hy = y / 2;
    for (int qy = hy - 1; qy <= hy + 1; ++qy) {
      for (int qx = hx - 1; qx <= hx + 1; ++qx) {
        if (qx < 0 || qx >= kHalfWidthPx || qy >= kHalfHeightPx) return false;
        if (qy >= 0 && green_mask_.at<uchar>(qy, qx) == 0) return false;
      }
    }
    return true;
  };
  // From a blur's width above the apex, where the two sides' edges have parted.
  for (double t = 1.5 * params_.green_edge_uncertainty_px; t <= line_px; t += 1.0) {
    const cv::Point2d on = apex + t * up;
    for (int side = 0; side < 2; ++side) {
      for (int d = kNearPx; d <= kFarPx; ++d) {
        if (d > kNearPx + 1 && d < kFarPx - 1) continue;
        const cv::Point2d p = on + (side == 0 ? -d : d) * across;
        const int x = static_cast<int>(std::floor(p.x)), y = static_cast<int>(std::floor(p.y));
        if (x < 0 || y < 0 || x >= kFullWidthPx || y >= kFullHeightPx || !insideBlob(x, y)) {
          continue;
        }
        const cv::Vec3b& px = image.at<cv::Vec3b>(y, x);
        const double level = px[0] * gains_bgr_[0] + px[1] * gains_bgr_[1] + px[2] * gains_bgr_[2];
        if (d <= kNearPx + 1) {
          near[side].add(level);
          near_half[side][t < line_px / 2.0 ? 0 : 1].add(level);
        } else {
          far[side].add(level);
        }
      }
    }
  }
  constexpr int kMinPixels = 6;  // per side and distance: enough for a mean and its spread
  for (int side = 0; side < 2; ++side) {
    if (near[side].count < kMinPixels || far[side].count < kMinPixels) return false;
  }
  // Two faces: a step across the line that is significant, at least the configured share of the
  // level, flat on either side (each face evenly lit over a few pixels), and the same along the
  // line's lower and upper half (a shadow's edge or a scuff on the tape is local).
  const double step = near[1].mean() - near[0].mean();
  const double standard_error =
      std::sqrt(near[0].variance() / near[0].count + near[1].variance() / near[1].count);
  const double level = (near[0].mean() + near[1].mean()) / 2.0;
  const double drift =
      std::max(std::abs(near[0].mean() - far[0].mean()), std::abs(near[1].mean() - far[1].mean()));
  constexpr double kMinStepStandardErrors = 5.0;
  constexpr double kMaxDriftShareOfStep = 0.25;
  if (std::abs(step) < kMinStepStandardErrors * standard_error ||
      std::abs(step) < params_.green_face_min_step_share * level ||
      drift > kMaxDriftShareOfStep * std::abs(step)) {
    return false;
  }
  for (int half = 0; half < 2; ++half) {
    if (near_half[0][half].count == 0 || near_half[1][half].count == 0) return false;
    const double half_step = near_half[1][half].mean() - near_half[0][half].mean();
    if (half_step * step <= 0.0 || std::abs(half_step) < std::abs(step) / 2.0) return false;
  }
  return true;
}

bool LandmarkDetector::touchesGreenAbove(const cv::Rect& full_box) const {
  // The half-resolution rows just above the blob, over its columns, in the green mask.
  constexpr int kRowsAbove = 3;
  const int top = std::max(0, full_box.y / 2 - kRowsAbove);
  const cv::Rect above(full_box.x / 2, top, std::max(1, full_box.width / 2),
                       std::max(1, full_box.y / 2 - top + 1));
  const cv::Rect inside = above & cv::Rect(0, 0, green_mask_.cols, green_mask_.rows);
  return !inside.empty() && cv::countNonZero(green_mask_(inside)) > 0;
}

cv::Matx34d LandmarkDetector::yellowTests() const {
  // Three tests on (b, g, r, 1) with the gains folded in, each to be passed by the margin:
  //   p (r' + g') / 2 - b' , g' - a r' , r' - c g'.
  const double p = gates_.yellow_max_blue_to_red_green;
  const double a = gates_.yellow_min_green_to_red;
  const double c = gates_.yellow_min_red_to_green;
  const double gb = gains_bgr_[0], gg = gains_bgr_[1], gr = gains_bgr_[2];
  return {-gb, p * gg / 2.0, p * gr / 2.0, 0.0, 0.0, gg, -a * gr, 0.0, 0.0, -c * gg, gr, 0.0};
}

Observation LandmarkDetector::findYellow(const cv::Mat& image_bgr, double taken_at_s) {
  const cv::Matx34d tests = yellowTests();
  const double margin = params_.colour_margin_levels;

  // The band at full resolution, for the midpoint.
  const int band_top = kFullHeightPx - kBottomBandRows;
  const FixedPointTests fixed_tests = fixedPointTests(tests, margin);
  splitToPlanes(image_bgr.rowRange(band_top, kFullHeightPx), band_planes_);
  const cv::Rect band_box =
      colourTestMask(band_planes_, 0, kBottomBandRows, fixed_tests, yellow_raw_mask_);
  std::vector<std::vector<cv::Point>> contours;
  openBlobs(yellow_raw_mask_, band_box, yellow_mask_, contours);
  if (contours.empty()) return Observation::notSeen(taken_at_s);

  // The rows above it at half resolution, for the strip's shape on the floor: made when the first
  // band blob big enough to be the strip asks for them.
  const int context_rows = std::clamp(params_.yellow_context_rows, kBottomBandRows, kFullHeightPx);
  const int context_top = kFullHeightPx - context_rows;
  std::vector<std::vector<cv::Point>> context_contours;
  bool context_made = false;
  const auto contextContours = [&]() -> const std::vector<std::vector<cv::Point>>& {
    if (!context_made) {
      const cv::Rect context_box = colourTestMask(half_planes_, context_top / 2, kHalfHeightPx,
                                                  fixed_tests, context_raw_mask_);
      openBlobs(context_raw_mask_, context_box, context_mask_, context_contours);
      context_made = true;
    }
    return context_contours;
  };

  const int min_rows =
      static_cast<int>(std::ceil(params_.yellow_min_band_rows_fraction * kBottomBandRows));
  Observation best = Observation::notSeen(taken_at_s);
  double best_area = 0.0;
  std::size_t best_report = 0;
  for (const auto& contour : contours) {
    const cv::Rect box = cv::boundingRect(contour);
    if (box.height < min_rows || box.width < params_.yellow_min_width_px) continue;
    const BlobMoments blob = blobMoments(yellow_mask_, contour, box, blob_scratch_);
    if (blob.area_px < params_.yellow_min_area_px) continue;
    BlobReport report{Landmark::kYellow,
                      box + cv::Point(0, band_top),
                      static_cast<int>(blob.area_px),
                      0.0,
                      0.0,
                      0.0,
                      ""};
    // The context blob this band blob belongs to: the one containing the band blob's centroid
    // (or its nearest edge when the opening split them).
    const cv::Point2f probe(
        static_cast<float>((blob.centroid_x - 0.5) / 2.0),
        static_cast<float>((blob.centroid_y + band_top - context_top - 0.5) / 2.0));
    const std::vector<cv::Point>* context = nullptr;
    double nearest = 1e9;
    for (const auto& candidate : contextContours()) {
      const double distance = -cv::pointPolygonTest(candidate, probe, true);
      if (distance < nearest) {
        nearest = distance;
        context = &candidate;
      }
    }
    if (context == nullptr || nearest > 2.0) {
      report.verdict = "no shape above the band";
    } else {
      const Footprint floor = footprint(*context, 2.0, context_top, params_.camera);
      report.floor_long_mm = floor.long_mm;
      report.floor_short_mm = floor.short_mm;
      report.floor_area_mm2 = floor.area_mm2;
      const double widest_mm = params_.yellow_width_mm + params_.yellow_width_margin_mm;
      const double narrowest_mm = params_.yellow_min_width_share * params_.yellow_width_mm;
      // As for green: too wide (narrow) only if also through the camera that shows the floor
      // smallest (largest).
      if (floor.short_mm > widest_mm &&
          footprint(*context, 2.0, context_top, smallest_camera_).short_mm > widest_mm) {
        report.verdict = "wider on the floor than the tape";
      } else if (floor.short_mm < narrowest_mm &&
                 footprint(*context, 2.0, context_top, largest_camera_).short_mm < narrowest_mm &&
                 !touchesGreenAbove(box + cv::Point(0, band_top))) {
        report.verdict = "thinner on the floor than the tape";
      }
    }
    blobs_.push_back(report);
    if (*report.verdict != '\0') continue;
    blobs_.back().verdict = "strip, smaller than another";
    if (blob.area_px <= best_area) continue;
    best_report = blobs_.size() - 1;
    best_area = blob.area_px;
    best.x = yellowUnitsFromPixelX(blob.centroid_x);
    best.y = kYellowReportedY;
    best.pixel_count = static_cast<int>(std::lround(blob.area_px));
    // Confidence: how completely the strip fills its box across the band.
    best.confidence = std::min(1.0, blob.area_px / static_cast<double>(box.area())) *
                      std::min(1.0, box.height / static_cast<double>(kBottomBandRows));
  }
  if (best.seen()) blobs_[best_report].verdict = "landmark";
  return best;
}

}  // namespace speedy::controller::vision
