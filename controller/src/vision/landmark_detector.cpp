#include "speedy/controller/vision/landmark_detector.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "speedy/robot/camera.hpp"

namespace speedy::controller::vision {
namespace {

constexpr int kFullWidthPx = robot::kImageWidthPx;
constexpr int kFullHeightPx = robot::kImageHeightPx;
constexpr int kHalfWidthPx = kFullWidthPx / 2;
constexpr int kHalfHeightPx = kFullHeightPx / 2;
constexpr int kThumbWidthPx = 40;
constexpr int kThumbHeightPx = 30;
// The colour tests' outputs are scaled by this before the 8-bit rounding of cv::transform, so the
// margin is resolved to half a level.
constexpr double kFormScale = 2.0;
// A thumbnail pixel is "near-neutral" for the white balance when its saturation (0..255) is at most
// this after the first balance, and it is not black.
constexpr int kNeutralMaxSaturation = 64;
constexpr int kNeutralMinValue = 12;
// At least this share of the thumbnail must be near-neutral for the refined estimate to be used.
constexpr double kNeutralMinShare = 0.2;
// A green blob next to the landmark joins it as a piece cut off by an occluder when it holds at
// least this share of the landmark's main blob.
constexpr double kMinPieceShare = 0.15;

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
  scratch.setTo(0);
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

}  // namespace

int yellowUnitsFromPixelX(double x_px) {
  const double units = std::round((x_px - 160.0) * 50.0 / 160.0);
  return static_cast<int>(std::clamp(units, -50.0, 50.0));
}

LandmarkDetector::LandmarkDetector(DetectorParams params)
    : params_(params), open_kernel_(cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3))) {}

LandmarkDetection LandmarkDetector::detect(const cv::Mat& image_bgr, double taken_at_s) {
  if (image_bgr.type() != CV_8UC3 || image_bgr.cols != kFullWidthPx ||
      image_bgr.rows != kFullHeightPx) {
    throw std::invalid_argument("LandmarkDetector::detect needs a 320x240 8-bit BGR image, got " +
                                describeMat(image_bgr));
  }
  cv::resize(image_bgr, half_bgr_, cv::Size(kHalfWidthPx, kHalfHeightPx), 0, 0, cv::INTER_AREA);
  estimateWhiteBalance();
  LandmarkDetection detection;
  detection.green = findGreen(taken_at_s);
  detection.yellow = findYellow(image_bgr, taken_at_s);
  return detection;
}

void LandmarkDetector::estimateWhiteBalance() {
  cv::resize(half_bgr_, thumb_bgr_, cv::Size(kThumbWidthPx, kThumbHeightPx), 0, 0,
             cv::INTER_NEAREST);
  cv::Scalar mean_bgr = cv::mean(thumb_bgr_);
  gains_bgr_ = greyWorldGains(mean_bgr, params_.max_white_balance_gain);

  // Refine on the pixels that look neutral after the first balance: the tape, distractors and a
  // landmark filling much of the view would otherwise pull the estimate towards their colour.
  const cv::Matx33d balance(gains_bgr_[0], 0, 0, 0, gains_bgr_[1], 0, 0, 0, gains_bgr_[2]);
  cv::transform(thumb_bgr_, thumb_balanced_, balance);
  cv::cvtColor(thumb_balanced_, thumb_hsv_, cv::COLOR_BGR2HSV);
  cv::inRange(thumb_hsv_, cv::Scalar(0, 0, kNeutralMinValue),
              cv::Scalar(180, kNeutralMaxSaturation, 255), thumb_neutral_);
  const int neutral_count = cv::countNonZero(thumb_neutral_);
  if (neutral_count >= kNeutralMinShare * kThumbWidthPx * kThumbHeightPx) {
    mean_bgr = cv::mean(thumb_bgr_, thumb_neutral_);
    gains_bgr_ = greyWorldGains(mean_bgr, params_.max_white_balance_gain);
  }
  mean_level_ = (mean_bgr[0] * gains_bgr_[0] + mean_bgr[1] * gains_bgr_[1] +
                 mean_bgr[2] * gains_bgr_[2]) / 3.0;
}

Observation LandmarkDetector::findGreen(double taken_at_s) {
  // Three tests, each "form >= margin", on (b, g, r, 1) with the gains folded in:
  //   q g' - r' , q g' - b' , g' - level.
  const double s = kFormScale;
  const double q = params_.green_max_other_to_green;
  const double gb = gains_bgr_[0], gg = gains_bgr_[1], gr = gains_bgr_[2];
  const double level = params_.green_min_level_fraction * mean_level_;
  const cv::Matx34d forms(0.0, s * q * gg, -s * gr, 0.0,
                          -s * gb, s * q * gg, 0.0, 0.0,
                          0.0, s * gg, 0.0, -s * level);
  cv::transform(half_bgr_, green_forms_, forms);
  const double lower = s * params_.colour_margin_levels;
  cv::inRange(green_forms_, cv::Scalar(lower, lower, 1.0), cv::Scalar(255, 255, 255),
              green_raw_mask_);
  cv::morphologyEx(green_raw_mask_, green_mask_, cv::MORPH_OPEN, open_kernel_);

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(green_mask_, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  // Areas below are in half-resolution pixels; one is four full-resolution pixels.
  const double min_border_area = params_.green_min_area_px / 4.0;
  const double min_isolated_area = params_.green_min_isolated_area_px / 4.0;

  // Every blob big enough to be a piece of the landmark, and whether it could be the landmark.
  struct Candidate {
    std::size_t contour_index = 0;
    cv::Rect box;
    BlobMoments blob;
    double required_area = 0.0;
    double solidity = 0.0;
    bool plausible = false;
  };
  std::vector<Candidate> candidates;
  std::vector<cv::Point> hull;
  for (std::size_t index = 0; index < contours.size(); ++index) {
    const auto& contour = contours[index];
    Candidate candidate;
    candidate.contour_index = index;
    candidate.box = cv::boundingRect(contour);
    if (candidate.box.area() < min_border_area) continue;
    candidate.blob = blobMoments(green_mask_, contour, candidate.box, blob_scratch_);
    if (candidate.blob.area_px < min_border_area) continue;
    const bool at_border = touchesBorder(candidate.box, kHalfWidthPx, kHalfHeightPx);
    candidate.required_area = at_border ? min_border_area : min_isolated_area;
    // Solidity on the pixel area against the hull of the pixel centres, grown by the half pixel
    // the contour runs inside the blob's outline (about perimeter / 2 + 1 pixels).
    cv::convexHull(contour, hull);
    const double hull_area = cv::contourArea(hull) + cv::arcLength(hull, true) / 2.0 + 1.0;
    candidate.solidity = std::min(1.0, candidate.blob.area_px / hull_area);
    candidate.plausible = candidate.blob.area_px >= candidate.required_area &&
                          candidate.solidity >= params_.green_min_solidity;
    if (candidate.plausible && !at_border) {
      const cv::Size2f fitted = cv::minAreaRect(contour).size;
      const double thickness_px = 2.0 * (std::min(fitted.width, fitted.height) + 1.0);
      candidate.plausible = thickness_px >= params_.green_min_isolated_thickness_px;
    }
    candidates.push_back(candidate);
  }

  // The landmark is the largest plausible blob...
  const Candidate* main = nullptr;
  for (const auto& candidate : candidates) {
    if (candidate.plausible && (main == nullptr || candidate.blob.area_px > main->blob.area_px)) {
      main = &candidate;
    }
  }
  if (main == nullptr) return Observation::notSeen(taken_at_s);
  // ... together with the pieces an occluder cut off it: blobs that continue the main blob's
  // rectangle (their centre lies within its minimum-area rectangle stretched to three times its length,
  // at most a little wider), or sizeable blobs right next to it. Small things elsewhere nearby are
  // more likely distractors. The reported centroid is that of all visible landmark pixels.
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
    const cv::Point2d offset(candidate.blob.centroid_x - fitted.center.x,
                             candidate.blob.centroid_y - fitted.center.y);
    const double along = std::abs(offset.dot(long_axis));
    const double across = std::abs(offset.cross(long_axis));
    const bool continues_it = along <= 3.0 * long_half && across <= 1.25 * short_half + 1.0;
    const bool big_neighbour = !(candidate.box & neighbourhood).empty() &&
                               candidate.blob.area_px >= kMinPieceShare * main->blob.area_px;
    return continues_it || big_neighbour;
  };
  double area = 0.0, sum_x = 0.0, sum_y = 0.0;
  for (const auto& candidate : candidates) {
    if (&candidate != main && !isPiece(candidate)) continue;
    area += candidate.blob.area_px;
    sum_x += candidate.blob.area_px * candidate.blob.centroid_x;
    sum_y += candidate.blob.area_px * candidate.blob.centroid_y;
  }
  Observation green;
  green.taken_at_s = taken_at_s;
  green.x = static_cast<int>(std::lround(2.0 * sum_x / area + 0.5));
  green.y = static_cast<int>(std::lround(2.0 * sum_y / area + 0.5));
  green.pixel_count = static_cast<int>(std::lround(4.0 * area));
  // Confidence grows with size up to twice the required area, scaled by how convex it is.
  green.confidence =
      std::min(1.0, main->blob.area_px / (2.0 * main->required_area)) * main->solidity;
  return green;
}

Observation LandmarkDetector::findYellow(const cv::Mat& image_bgr, double taken_at_s) {
  // Three tests on the full-resolution bottom band, on (b, g, r, 1) with the gains folded in:
  //   p (r' + g') / 2 - b' , g' - a r' , r' - c g'.
  const double s = kFormScale;
  const double p = params_.yellow_max_blue_to_red_green;
  const double a = params_.yellow_min_green_to_red;
  const double c = params_.yellow_min_red_to_green;
  const double gb = gains_bgr_[0], gg = gains_bgr_[1], gr = gains_bgr_[2];
  const cv::Matx34d forms(-s * gb, s * p * gg / 2.0, s * p * gr / 2.0, 0.0,
                          0.0, s * gg, -s * a * gr, 0.0,
                          0.0, -s * c * gg, s * gr, 0.0);
  const cv::Mat band = image_bgr.rowRange(kFullHeightPx - kBottomBandRows, kFullHeightPx);
  cv::transform(band, yellow_forms_, forms);
  const double lower = s * params_.colour_margin_levels;
  cv::inRange(yellow_forms_, cv::Scalar(lower, lower, lower), cv::Scalar(255, 255, 255),
              yellow_raw_mask_);
  cv::morphologyEx(yellow_raw_mask_, yellow_mask_, cv::MORPH_OPEN, open_kernel_);

  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(yellow_mask_, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const int min_rows = static_cast<int>(
      std::ceil(params_.yellow_min_band_rows_fraction * kBottomBandRows));
  Observation best = Observation::notSeen(taken_at_s);
  double best_area = 0.0;
  for (const auto& contour : contours) {
    const cv::Rect box = cv::boundingRect(contour);
    if (box.height < min_rows || box.width < params_.yellow_min_width_px ||
        box.width > params_.yellow_max_width_px) {
      continue;
    }
    const BlobMoments blob = blobMoments(yellow_mask_, contour, box, blob_scratch_);
    if (blob.area_px < params_.yellow_min_area_px || blob.area_px <= best_area) continue;
    best_area = blob.area_px;
    best.x = yellowUnitsFromPixelX(blob.centroid_x);
    best.y = kYellowReportedY;
    best.pixel_count = static_cast<int>(std::lround(blob.area_px));
    // Confidence: how completely the strip fills its box across the band.
    best.confidence = std::min(1.0, blob.area_px / static_cast<double>(box.area())) *
                      std::min(1.0, box.height / static_cast<double>(kBottomBandRows));
  }
  return best;
}

}  // namespace speedy::controller::vision
