#pragma once
// Finds the two floor-tape landmarks in one webcam image and reports them in the original vision
// program's conventions (SPEC section 2):
//   green  = centroid of the visible part of the green rectangle, x 0..320, y 0..240 (pixels);
//   yellow = midpoint of the yellow strip inside the bottom band (the bottom 20 rows), x mapped to
//            -50..50 by round((x_px - 160) * 50 / 160), y the constant kYellowReportedY;
//   999 999 = not seen.
//
// How (all OpenCV operations, no per-pixel loops):
//   1. The frame is averaged down to 160x120 (the green search works there; the bottom band is kept
//      at full resolution for the yellow midpoint).
//   2. The illuminant is estimated by a grey world over the near-neutral pixels of a 40x30 thumbnail,
//      so a colour-temperature shift or a tinted lamp is undone before any colour test.
//   3. Each pixel is classified by homogeneous linear tests on the white-balanced channels (for
//      green: red and blue both below a fraction of green). A test of that form does not change when
//      the whole pixel is scaled, so the classification survives brightness changes; a margin in
//      8-bit levels keeps sensor noise on the grey floor out. The white balance is folded into the
//      coefficients of one cv::transform.
//   4. A morphological opening removes speckle; contours give candidate blobs.
//   5. Size and shape checks reject distractors: a green blob that does not touch the image border
//      must be as large as a whole landmark ever looks (it cannot be a partial view), every green
//      blob must be convex-ish (a rectangle on the floor stays convex in perspective and when clipped
//      by the image border), and a yellow blob must cross the band with a tape-like width.

#include <opencv2/core/mat.hpp>

#include "speedy/controller/observation.hpp"

namespace speedy::controller::vision {

inline constexpr int kBottomBandRows = 20;
// The y of every seen yellow observation: the centre row of the bottom band. It carries no meaning
// (the original sent a constant) but must differ from 999 so that Observation::seen() holds.
inline constexpr int kYellowReportedY = 230;

// round((x_px - 160) * 50 / 160), clamped to -50..50. x_px is a column in 0..320.
int yellowUnitsFromPixelX(double x_px);

struct DetectorParams {
  // --- Colour tests, on white-balanced channels (ratios are brightness-invariant) ---
  // Green: red and blue each at most this fraction of green.
  double green_max_other_to_green = 0.72;
  // Green: the green level at least this fraction of the frame's mean level (deep-shadow noise).
  double green_min_level_fraction = 0.12;
  // Yellow: blue at most this fraction of mean(red, green).
  double yellow_max_blue_to_red_green = 0.6;
  // Yellow: green at least this fraction of red (not orange), red at least this fraction of green
  // (not yellow-green).
  double yellow_min_green_to_red = 0.55;
  double yellow_min_red_to_green = 0.6;
  // Every colour test must be passed by this many 8-bit levels (keeps floor noise out).
  double colour_margin_levels = 4.0;

  // --- White balance ---
  // Gains are clamped to [1/max, max] so a frame filled by one colour cannot be "balanced" to grey.
  double max_white_balance_gain = 2.0;

  // --- Green size and shape (areas in full-resolution pixels) ---
  // Smallest blob taken for a partial view of the landmark cut by the image border.
  int green_min_area_px = 48;
  // Smallest blob taken when it touches no border: then it is the whole landmark (or a partly
  // hidden one), and the landmark never looks smaller than this within the camera's 1.4 m.
  int green_min_isolated_area_px = 700;
  // ... and at least this thick (the shorter side of its minimum-area rectangle): the rectangle's
  // 18 cm depth never shrinks below it, so long thin things (cables, box edges) are refused.
  int green_min_isolated_thickness_px = 10;
  // Area / convex-hull area; a floor rectangle stays convex in perspective and under clipping.
  double green_min_solidity = 0.8;

  // --- Yellow in the bottom band (full-resolution pixels) ---
  int yellow_min_width_px = 8;
  int yellow_max_width_px = 170;
  // The strip must cross at least this fraction of the band's rows (a blob sitting in a corner of
  // the band is not the strip).
  double yellow_min_band_rows_fraction = 0.3;
  int yellow_min_area_px = 120;
};

struct LandmarkDetection {
  Observation green;
  Observation yellow;
};

// Not thread-safe: a detector reuses its buffers between frames; give each thread its own.
class LandmarkDetector {
 public:
  explicit LandmarkDetector(DetectorParams params = {});

  // image_bgr: 320x240 CV_8UC3 in BGR order; anything else throws std::invalid_argument naming the
  // size and type received. Both observations carry `taken_at_s`. Takes about 0.1 ms on one core.
  LandmarkDetection detect(const cv::Mat& image_bgr, double taken_at_s = 0.0);

  const DetectorParams& params() const { return params_; }
  // The colour masks of the last detect() after the opening, for tools and tests: green at 160x120,
  // yellow for the bottom band at 320x20.
  const cv::Mat& lastGreenMask() const { return green_mask_; }
  const cv::Mat& lastYellowBandMask() const { return yellow_mask_; }
  // The white-balance gains (B, G, R) applied to the last frame.
  cv::Vec3d lastWhiteBalanceGains() const { return gains_bgr_; }

 private:
  void estimateWhiteBalance();
  Observation findGreen(double taken_at_s);
  Observation findYellow(const cv::Mat& image_bgr, double taken_at_s);

  DetectorParams params_;
  cv::Vec3d gains_bgr_{1.0, 1.0, 1.0};
  double mean_level_ = 0.0;
  // Buffers reused across frames.
  cv::Mat half_bgr_, thumb_bgr_, thumb_balanced_, thumb_hsv_, thumb_neutral_;
  cv::Mat green_forms_, green_raw_mask_, green_mask_, blob_scratch_;
  cv::Mat yellow_forms_, yellow_raw_mask_, yellow_mask_;
  cv::Mat open_kernel_;
};

}  // namespace speedy::controller::vision
