#pragma once
// The webcam's own effects, applied to the rendered image on the CPU: lens blur and sensor noise
// (LabRenderer), and the sensor and driver effects SimCamera adds (SensorEffects).

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "speedy/robot/camera_model.hpp"

namespace speedy::render {

// Gaussian blur of `sigma_px` (no-op for 0), in place.
void applyBlur(cv::Mat& image_bgr, double sigma_px);

// Additive, approximately Gaussian sensor noise, new every frame.
//
// Drawing 230 400 fresh Gaussian samples per frame would cost more than rendering the frame, so the
// samples are drawn once per (seed, sigma) into a pool of kPoolSamples, and each frame adds a
// window of the pool starting at an offset drawn from (seed, frame index). Within a frame the noise
// is independent from pixel to pixel and channel to channel; from frame to frame a pixel gets an
// unrelated sample (the window moves by a random amount), which is all a vision test can observe.
class SensorNoise {
 public:
  static constexpr std::size_t kPoolSamples = std::size_t{1} << 20;

  // Adds noise of `sigma` 8-bit levels (> 0) to every channel of every pixel of `image` (8-bit,
  // continuous, at most kPoolSamples values), saturating at 0 and 255. A pure function of
  // (seed, sigma, frame_index) and the image; allocates only when (seed, sigma) changes.
  void apply(cv::Mat& image, double sigma, std::uint64_t seed, std::uint64_t frame_index);

 private:
  void fillPool(double sigma, std::uint64_t seed);

  std::vector<std::int8_t> pool_;
  double pool_sigma_ = 0.0;
  std::uint64_t pool_seed_ = 0;
};

// Multiplies the blue, green and red channels of an 8-bit BGR image by `gains`, saturating: what
// cv::multiply(image, cv::Scalar(gains)) gives, bit for bit, through a lookup table per channel
// (the table is cv::multiply's own result on the 256 levels; 60 % of its cost per frame). Throws
// std::invalid_argument unless the image is continuous CV_8UC3.
void applyChannelGains(cv::Mat& image_bgr, const std::array<double, 3>& gains_bgr);

// YUYV 4:2:2: converts to YCrCb, gives each pair of columns (0-1, 2-3, ...) the mean of their two
// chroma samples and converts back. An odd last column keeps its own chroma. `ycrcb` is scratch
// space, reused from frame to frame.
void applyYuyvChroma(cv::Mat& image_bgr, cv::Mat& ycrcb);

// Encodes the image as JPEG at `quality` (1..100) and decodes it again (OpenCV's libjpeg, 4:2:0
// chroma, as an MJPEG webcam's frames), into the image's own buffer when no other cv::Mat shares
// it. `encoded` is scratch space, reused from frame to frame.
void applyJpeg(cv::Mat& image_bgr, int quality, std::vector<std::uint8_t>& encoded);

// cv::remap's own fixed-point form of a source position (x, y): with INTER_LINEAR it rounds
// x and y times 32 to integers (to nearest, ties to even) and interpolates between the four pixels
// around the integer part with weights of the 1/32 fractions. Filling maps of this form (CV_16SC2
// integer parts, CV_16UC1 fractions) gives cv::remap's result for float maps bit for bit, without
// its converting them again for every frame.
struct FixedPointMaps {
  cv::Mat xy;        // CV_16SC2
  cv::Mat fraction;  // CV_16UC1: 32 * (y fraction) + (x fraction), in 1/32
  void create(int rows, int cols);
  void set(int row, int col, float x, float y);
};

// The image of a camera whose robot turns about its vertical axis (through the robot's centre)
// while the image is exposed. The turn is modelled as a pure rotation of the camera: its
// translation (the lens is 220 mm ahead of the centre, so a few mm over an exposure) is neglected.
// Each output pixel looks, through the lens, along the ray it would at the reference heading
// rotated by the turn; its colour is read from the rendered reference image by bilinear
// interpolation (edges replicated). For speed the source position is a quadratic in the turn,
// fitted per pixel once through the exact rotation at 0 and +-kFitTurnRad. Measured against the
// exact rotation at the image's corners and centre lines: within 0.03 px for a pinhole and 0.09 px
// with k1 = -0.3 for turns up to 0.07 rad; 0.06 / 0.18 px at 0.1 rad (the Pioneer's 100 deg/s
// over a 30 ms readout and a 33 ms exposure is 0.11 rad).
class TurnWarp {
 public:
  static constexpr double kFitTurnRad = 0.08;

  explicit TurnWarp(const robot::CameraModel& camera);

  // Replaces `image_bgr` (the camera's size) by the mean of `samples` warped copies; in copy k,
  // row v is seen turned by turn_rad[k * rows + v] (radians, positive to the left) from the
  // reference heading. One sample: no blur, only the per-row shift (a rolling shutter).
  //
  // Bit for bit what cv::remap (INTER_LINEAR, BORDER_REPLICATE) of each copy through sampleMaps(),
  // cv::accumulate of the copies in float and convertTo(CV_8UC3, 1.0 / samples) give, in one pass
  // over the image: per row and copy the source positions are rounded to cv::remap's 1/32 pixel
  // (FixedPointMaps), interpolated with its integer weights and summed in integers, and the sum
  // goes through a table of convertTo's own rounding (a quarter of the cost at 2-5 copies).
  void apply(cv::Mat& image_bgr, const std::vector<double>& turn_rad, int samples);

  // With false, apply() keeps to SSE2 even where the CPU has AVX2 (for tests: both give the
  // same bits).
  void useWideVectors(bool use) { wide_vectors_ = use; }

  // Copy `sample`'s source positions (CV_32FC1, the camera's size) for apply()'s turns.
  void sampleMaps(const std::vector<double>& turn_rad, int sample, cv::Mat& map_x,
                  cv::Mat& map_y) const;

  // The focal length (px) that turns a turn (rad) into an approximate image shift (px).
  double pixelsPerRad() const { return pixels_per_rad_; }

 private:
  int width_px_;
  int height_px_;
  double pixels_per_rad_;
  // Per pixel: d(source)/d(turn) and d2(source)/d(turn)^2, x and y.
  cv::Mat first_x_, first_y_, second_x_, second_y_;
  // Scratch, kept from frame to frame: the image as rendered, one row's positions in 1/32 pixel,
  // its sums over the copies, and the mean's table for mean_table_samples_ copies.
  bool wide_vectors_ = true;
  cv::Mat padded_;  // the image as rendered, with a row to spare for 4-byte loads
  std::vector<std::int32_t> fixed_x_, fixed_y_, row_sum_;
  std::vector<std::uint8_t> mean_table_;
  int mean_table_samples_ = 0;
};

}  // namespace speedy::render
