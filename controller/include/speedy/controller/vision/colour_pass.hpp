#pragma once
// The detector's per-pixel passes over a frame, in one pass each and in integer arithmetic (AVX2
// or SSE where the CPU has them, the same arithmetic in scalar code otherwise), giving bit for bit what
// the OpenCV calls they replace give: those dispatched each small image to OpenCV's thread pool
// and went over it once per call.
//   halveToPlanes      = cv::resize(INTER_AREA) to half size, then cv::split;
//   colourTestMask     = cv::transform by the tests scaled to saturate at a pass, cv::cvtColor to
//                        grey and cv::threshold above 254 (the detector's colour mask);
//   smoothedGreenMask  = cv::GaussianBlur 3x3 (sigma 0, BORDER_REFLECT_101), then the green mask
//                        with the pixels that also pass the strip tests cleared.

#include <algorithm>
#include <array>
#include <cstdint>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

namespace speedy::controller::vision {

// Three colour tests, each a linear form on (b, g, r, 1) that must reach `margin_levels`, as
// cv::transform's fixed-point path evaluates the forms scaled to saturate at a pass (colourMask in
// landmark_detector.cpp): form k is coefficients[k] . (b, g, r) + bias[k] in 1/1024 levels.
struct FixedPointTests {
  std::array<std::array<std::int32_t, 3>, 3> coefficients{};
  std::array<std::int32_t, 3> bias{};
};
FixedPointTests fixedPointTests(const cv::Matx34d& tests, double margin_levels);

// Whether one pixel passes all of `tests` as the colour mask decides it: each form rounded and
// saturated to 8 bits, the three combined by the grey conversion's weights, kept above 254.
bool passesColourTests(const FixedPointTests& tests, int b, int g, int r);

// cv::cvtColor's 8-bit HSV path: 255 / max in 1/4096 (kHsvShift), rounded to the nearest, for every
// max (0 for black). 255 * 4096 / v is never an exact half (255 * 8192 / v is odd only for v a
// multiple of 8192), so rounding half up gives cvRound's result.
inline constexpr int kHsvShift = 12;
inline constexpr std::array<int, 256> kHsvReciprocal = [] {
  std::array<int, 256> table{};
  for (int v = 1; v < 256; ++v) table[v] = (2 * (255 << kHsvShift) + v) / (2 * v);
  return table;
}();

// The HSV saturation of an 8-bit BGR pixel as cv::cvtColor(COLOR_BGR2HSV) gives it (its value is
// the largest channel): 255 (max - min) / max in OpenCV's 12-bit fixed point, 0 for black.
// Inline: the white balance calls it for each pixel of its thumbnail.
inline std::uint8_t hsvSaturation(std::uint8_t b, std::uint8_t g, std::uint8_t r) {
  const int high = std::max(b, std::max(g, r)), low = std::min(b, std::min(g, r));
  return static_cast<std::uint8_t>(((high - low) * kHsvReciprocal[high] + (1 << (kHsvShift - 1))) >>
                                   kHsvShift);
}

// Rows and columns `roi` of `mask` (CV_8UC1, 0 or 255) opened by the 3x3 square (an erosion, then a
// dilation), into the same place of `opened` (made the mask's size; the rest left as it is), as
// cv::morphologyEx(MORPH_OPEN) gives it where what lies beyond the image is ignored. Pixels of
// `mask` within two of `roi` must be 0 (it is the bounding box of the non-zero pixels grown by
// two, clipped to the image): the opening then gives 0 outside `roi`.
void openMask3x3(const cv::Mat& mask, const cv::Rect& roi, cv::Mat& opened);

// Three 8-bit planes (CV_8UC1, one size) of a BGR image.
using Planes = std::array<cv::Mat, 3>;

// Which vector instructions a pass may use: the widest the CPU has (AVX-512 for the halving), none
// wider than 256 bits (AVX2), or none wider than 128 bits (SSE). Every path gives the same bytes;
// tests run each.
enum class VectorWidth { widest, at_most_256_bits, at_most_128_bits };

// `full_bgr` (CV_8UC3, even width and height) averaged over 2x2 blocks, rounded to the nearest
// ((sum + 2) / 4), into the planes of `half` (made width/2 x height/2, reused when already so).
void halveToPlanes(const cv::Mat& full_bgr, Planes& half,
                   VectorWidth vectors = VectorWidth::widest);

// `bgr` (CV_8UC3) split into the planes of `planes` (made its size, reused when already so).
void splitToPlanes(const cv::Mat& bgr, Planes& planes);

// The mask (CV_8UC1, 255 where a pixel passes every test, else 0) of rows [row_begin, row_end) of
// `planes`, into `mask` (made that many rows, reused when already so). Returns the bounding box of
// the passing pixels in the mask (empty when none).
cv::Rect colourTestMask(const Planes& planes, int row_begin, int row_end,
                        const FixedPointTests& tests, cv::Mat& mask,
                        VectorWidth vectors = VectorWidth::widest);

// Over the pixels of rows and columns `box` of `planes` where `mask` (CV_8UC1, the box's size) is
// non-zero: how many, and each plane's sum and largest value (0 where there are none), in one pass.
// cv::mean of the box's merged planes with that mask is sum * (1.0 / count) (mean()), and
// cv::minMaxLoc's maximum with it the largest.
struct MaskedPlaneSums {
  int count = 0;
  std::array<std::int64_t, 3> sum{};
  std::array<int, 3> max{};
  std::array<double, 3> mean() const;
};
MaskedPlaneSums maskedPlaneSums(const Planes& planes, const cv::Rect& box, const cv::Mat& mask);

// The 3x3 Gaussian of `planes`, ((p[-1] + 2 p + p[+1]) across and down, + 8) / 16 with the border
// reflected about its edge pixel, tested by `green`; a pixel passing `strip` too is not green.
// Into `mask` (made the planes' size); returns the bounding box of the green pixels.
cv::Rect smoothedGreenMask(const Planes& planes, const FixedPointTests& green,
                           const FixedPointTests& strip, cv::Mat& mask,
                           VectorWidth vectors = VectorWidth::widest);

}  // namespace speedy::controller::vision
