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

// The HSV saturation of an 8-bit BGR pixel as cv::cvtColor(COLOR_BGR2HSV) gives it (its value is
// the largest channel): 255 (max - min) / max in OpenCV's 12-bit fixed point, 0 for black.
std::uint8_t hsvSaturation(std::uint8_t b, std::uint8_t g, std::uint8_t r);

// Rows and columns `roi` of `mask` (CV_8UC1, 0 or 255) opened by the 3x3 square (an erosion, then a
// dilation), into the same place of `opened` (made the mask's size; the rest left as it is), as
// cv::morphologyEx(MORPH_OPEN) gives it where what lies beyond the image is ignored. Pixels of
// `mask` within two of `roi` must be 0 (it is the bounding box of the non-zero pixels grown by
// two, clipped to the image): the opening then gives 0 outside `roi`.
void openMask3x3(const cv::Mat& mask, const cv::Rect& roi, cv::Mat& opened);

// Three 8-bit planes (CV_8UC1, one size) of a BGR image.
using Planes = std::array<cv::Mat, 3>;

// Which vector instructions a pass may use: the widest the CPU has, or none wider than 128 bits
// (SSE). Every path gives the same bytes; tests run both.
enum class VectorWidth { widest, at_most_128_bits };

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

// The 3x3 Gaussian of `planes`, ((p[-1] + 2 p + p[+1]) across and down, + 8) / 16 with the border
// reflected about its edge pixel, tested by `green`; a pixel passing `strip` too is not green.
// Into `mask` (made the planes' size); returns the bounding box of the green pixels.
cv::Rect smoothedGreenMask(const Planes& planes, const FixedPointTests& green,
                           const FixedPointTests& strip, cv::Mat& mask,
                           VectorWidth vectors = VectorWidth::widest);

}  // namespace speedy::controller::vision
