#pragma once
// The webcam's own effects, applied to the rendered image on the CPU: lens blur, then sensor noise.

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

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

}  // namespace speedy::render
