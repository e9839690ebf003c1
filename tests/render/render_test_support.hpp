#pragma once
// Shared pieces of the render tests: one renderer of the test lab for the whole test binary (the
// renderer is built to be reused: making one compiles its shaders), and pixel-colour helpers.

#include <cstdint>
#include <cstdlib>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "speedy/render/lab_renderer.hpp"
#include "test_lab.hpp"

namespace speedy::render::testlab {

inline LabRenderer& testLabRenderer() {
  static LabRenderer renderer(testLab());
  return renderer;
}

// Pixels whose colour is within `tolerance` levels of `color` on every channel (a mask of one
// pure surface colour, as a no-effects render shows a horizontal surface).
inline cv::Mat colorMask(const cv::Mat& image_bgr, world::RgbColor color, int tolerance = 2) {
  cv::Mat mask;
  cv::inRange(image_bgr, cv::Scalar(color.b - tolerance, color.g - tolerance, color.r - tolerance),
              cv::Scalar(color.b + tolerance, color.g + tolerance, color.r + tolerance), mask);
  return mask;
}

// True when the two images differ anywhere.
inline bool differ(const cv::Mat& a, const cv::Mat& b) {
  return a.size() != b.size() || a.type() != b.type() || cv::norm(a, b, cv::NORM_INF) > 0.0;
}

}  // namespace speedy::render::testlab
