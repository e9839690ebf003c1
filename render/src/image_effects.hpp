#pragma once
// The webcam's own effects, applied to the rendered image on the CPU: lens blur and sensor noise
// (LabRenderer), and the sensor and driver effects SimCamera adds (SensorEffects).

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "speedy/robot/camera_model.hpp"

namespace speedy::render {

// Gaussian lens blur, in place: bit for bit what cv::GaussianBlur(image, image, n x n, sigma,
// sigma, BORDER_REPLICATE) gives with n = 2 ceil(3 sigma) + 1, at up to twice its speed (AVX2).
// OpenCV blurs 8-bit images with its bit-exact fixed-point filter: a kernel of weights in 1/256
// summing to 256, a horizontal pass exact in 16 bits, a vertical pass exact in 32 bits, and one
// rounding ((sum + 2^15) >> 16). GaussianLensBlur does the same arithmetic with the same kernel,
// which it reads from OpenCV's own result on an impulse when sigma changes (as applyChannelGains
// reads its table from cv::multiply): the weights beside the centre are below 128, where that
// result is the weight itself, and the centre's is what the others leave of 256.
class GaussianLensBlur {
 public:
  // The widest kernel: radius 3 sigma for the largest sigma validate(Lighting) accepts (3 px).
  static constexpr int kMaxRadiusPx = 9;

  // `image_bgr`: continuous CV_8UC3. No-op for sigma_px <= 0; throws std::invalid_argument for
  // another image type or a sigma whose kernel is wider than kMaxRadiusPx.
  void apply(cv::Mat& image_bgr, double sigma_px);

  // With false, apply() keeps to plain code even where the CPU has AVX2 (for tests).
  void useWideVectors(bool use) { wide_vectors_ = use; }

 private:
  void readKernel(double sigma_px);

  double kernel_sigma_px_ = 0.0;
  int radius_px_ = 0;
  std::array<std::uint16_t, kMaxRadiusPx + 1> weights_{};  // centre, then 1, 2, ... px out
  bool wide_vectors_ = true;
  std::vector<std::uint8_t> padded_row_;  // scratch: one row with its replicated border
  std::vector<std::uint16_t> rows_;       // scratch: the horizontal pass's rows
};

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

// Whether the CPU has AVX2, which the wide paths here and in the renderer need.
bool hasAvx2();

// data[i] = clamp(data[i] + noise[i], 0, 255) for the `count` bytes (SensorNoise's sum), 32 bytes at
// a time with AVX2 where the CPU has it (`wide_vectors` false: plain code, for tests).
void addSaturatingNoise(std::uint8_t* data, const std::int8_t* noise, std::size_t count,
                        bool wide_vectors = true);

// Multiplies the blue, green and red channels of an 8-bit BGR image by `gains`, saturating: what
// cv::multiply(image, cv::Scalar(gains)) gives, bit for bit, through a lookup table per channel
// (the table is cv::multiply's own result on the 256 levels; 60 % of its cost per frame), 64
// bytes at a time with AVX-512 VBMI byte permutes where the CPU has them (`wide_vectors` false:
// plain code, for tests). Throws std::invalid_argument unless the image is continuous CV_8UC3.
void applyChannelGains(cv::Mat& image_bgr, const std::array<double, 3>& gains_bgr,
                       bool wide_vectors = true);

// YUYV 4:2:2: converts to YCrCb, gives each pair of columns (0-1, 2-3, ...) the mean of their two
// chroma samples (rounded up) and converts back. An odd last column keeps its own chroma. Bit for
// bit what cv::cvtColor to cv::COLOR_BGR2YCrCb, the means and cv::COLOR_YCrCb2BGR give, in one
// integer pass with OpenCV's fixed-point coefficients (AVX2 where the CPU has it). Throws
// std::invalid_argument unless the image is CV_8UC3.
void applyYuyvChroma(cv::Mat& image_bgr);

// Encodes the image as JPEG at `quality` (1..100) and decodes it again (OpenCV's libjpeg, 4:2:0
// chroma, as an MJPEG webcam's frames), into the image's own buffer when no other cv::Mat shares
// it. `encoded` is scratch space, reused from frame to frame.
void applyJpeg(cv::Mat& image_bgr, int quality, std::vector<std::uint8_t>& encoded);

// `image_bgr` (made CV_8UC3 of the source's size) from `source_bgra` (continuous CV_8UC4) with the
// fourth channel dropped: what cv::cvtColor(source_bgra, image_bgr, cv::COLOR_BGRA2BGR) gives, at
// twice its speed with AVX2 (a byte shuffle of eight pixels at a time). Throws
// std::invalid_argument for a source of another type.
void bgrFromBgra(const cv::Mat& source_bgra, cv::Mat& image_bgr, bool wide_vectors = true);

// cv::remap (INTER_LINEAR, BORDER_REPLICATE) of an image through fixed float maps, bit for bit,
// from a BGRA source (as the renderer reads frames back) straight to BGR, where cvtColor to BGR
// and cv::remap cost twice as much. cv::remap rounds each position times 32 to an integer (to
// nearest, ties to even: 1/32 pixel) and interpolates between the four pixels around its integer
// part with integer weights of the 1/32 fractions; FixedRemap rounds the positions so once, when
// it is made, and interpolates with TurnWarp's row kernel (AVX2 where the CPU has it).
class FixedRemap {
 public:
  // `map_x`, `map_y` (CV_32FC1, the output's size): each output pixel's source position, in a
  // source of the same size. Throws std::invalid_argument for maps of another type or two sizes.
  FixedRemap(const cv::Mat& map_x, const cv::Mat& map_y);

  // `image_bgr` (made CV_8UC3 of the maps' size) from `source_bgra` (CV_8UC4, the maps' size; its
  // fourth channel unused). Throws std::invalid_argument for a source of another type or size.
  void apply(const cv::Mat& source_bgra, cv::Mat& image_bgr);

  // With false, apply() keeps to plain code even where the CPU has AVX2 (for tests).
  void useWideVectors(bool use) { wide_vectors_ = use; }

 private:
  int width_px_;
  int height_px_;
  bool wide_vectors_ = true;
  std::vector<std::int32_t> fixed_x_, fixed_y_;  // per pixel, in 1/32 pixel
  std::vector<std::int32_t> row_sum_;            // scratch: one row's four int32 per column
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
  // (as FixedRemap), interpolated with its integer weights and summed in integers, and the sum
  // is scaled and rounded as convertTo does (its float product, four pixels at a time with AVX2;
  // else through a table of that rounding).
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
