// The detector's one-pass colour masks (colour_pass.hpp) stand for chains of OpenCV calls; each must
// give what its chain gives, to the last pixel, on random images and random colour tests -- pixels
// near every test's threshold included (the tests are drawn so that a good share of pixels pass).

#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "speedy/controller/vision/colour_pass.hpp"

namespace speedy::controller::vision {
namespace {

// The reference: the chain the detector ran before (each test scaled to saturate at a pass by
// cv::transform, combined by the grey conversion, kept above 254).
cv::Mat referenceMask(const cv::Mat& bgr, const cv::Matx34d& tests, double margin_levels) {
  constexpr double kPassGain = 16.0;
  cv::Matx34d scaled = tests * kPassGain;
  for (int row = 0; row < 3; ++row) scaled(row, 3) += 255.0 - kPassGain * margin_levels;
  cv::Mat forms, grey, mask;
  cv::transform(bgr, forms, scaled);
  cv::cvtColor(forms, grey, cv::COLOR_BGR2GRAY);
  cv::threshold(grey, mask, 254.0, 255.0, cv::THRESH_BINARY);
  return mask;
}

// Random tests of the detector's kinds: a channel against a fraction of another, with gains.
cv::Matx34d randomTests(cv::RNG& rng) {
  cv::Matx34d tests;
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) tests(k, j) = rng.uniform(-1.45, 1.45);
    tests(k, 3) = rng.uniform(-40.0, 40.0);
  }
  return tests;
}

// Pixels spread over the cube, many of them close to grey and to the tests' planes.
cv::Mat randomImage(cv::RNG& rng, int rows, int cols) {
  cv::Mat image(rows, cols, CV_8UC3);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::Mat smooth;
  cv::GaussianBlur(image, smooth, cv::Size(0, 0), rng.uniform(0.0, 3.0));
  return smooth;
}

cv::Rect nonZeroBox(const cv::Mat& mask) { return cv::boundingRect(mask); }

// Every pass is run with the widest vectors the CPU has, with 256-bit ones and with 128-bit ones
// at most.
constexpr VectorWidth kVectorWidths[] = {VectorWidth::widest, VectorWidth::at_most_256_bits,
                                         VectorWidth::at_most_128_bits};
const char* widthName(VectorWidth vectors) {
  switch (vectors) {
    case VectorWidth::widest: return "widest vectors";
    case VectorWidth::at_most_256_bits: return "256-bit vectors";
    case VectorWidth::at_most_128_bits: return "128-bit vectors";
  }
  return "?";
}

// A test's pass rate near 50 % makes its threshold matter: pick tests that pass some pixels.
cv::Matx34d testsPassingSome(cv::RNG& rng, const cv::Mat& image) {
  for (;;) {
    const cv::Matx34d tests = randomTests(rng);
    const auto passing =
        static_cast<std::size_t>(cv::countNonZero(referenceMask(image, tests, 4.0)));
    if (passing > image.total() / 20 && passing < image.total() * 19 / 20) return tests;
  }
}

TEST(ColourPass, PixelTestIsTheTransformGreyThresholdChain) {
  cv::RNG rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const cv::Mat image = randomImage(rng, 64, 64);
    const cv::Matx34d tests = testsPassingSome(rng, image);
    const cv::Mat expected = referenceMask(image, tests, 4.0);
    const FixedPointTests fixed = fixedPointTests(tests, 4.0);
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
        ASSERT_EQ(passesColourTests(fixed, p[0], p[1], p[2]), expected.at<uchar>(y, x) == 255)
            << "trial " << trial << " pixel " << x << "," << y;
      }
    }
  }
}

TEST(ColourPass, MaskOfRowsIsTheReferenceMask) {
  cv::RNG rng(12);
  for (int trial = 0; trial < 60; ++trial) {
    // Widths that are whole vectors of either width and widths that leave a tail for the narrower
    // vectors and for scalar code.
    const int cols = trial % 3 == 0 ? 160 : (trial % 3 == 1 ? 37 : 61);
    const cv::Mat image = randomImage(rng, 48, cols);
    const cv::Matx34d tests = testsPassingSome(rng, image);
    Planes planes;
    splitToPlanes(image, planes);
    const int begin = rng.uniform(0, 24), end = rng.uniform(25, 49);
    const cv::Mat expected = referenceMask(image.rowRange(begin, end), tests, 4.0);
    for (const VectorWidth vectors : kVectorWidths) {
      cv::Mat mask(3, 3, CV_8UC1, cv::Scalar(7));  // a stale buffer of another size
      const cv::Rect box =
          colourTestMask(planes, begin, end, fixedPointTests(tests, 4.0), mask, vectors);
      ASSERT_EQ(mask.size(), expected.size()) << "trial " << trial << ", " << widthName(vectors);
      EXPECT_EQ(cv::countNonZero(mask != expected), 0)
          << "trial " << trial << ", " << widthName(vectors);
      EXPECT_EQ(box, nonZeroBox(expected)) << "trial " << trial << ", " << widthName(vectors);
    }
  }
}

TEST(ColourPass, HalvedPlanesAreResizeAreaSplit) {
  cv::RNG rng(13);
  // Widths of whole 32-, 16- and 8-pixel groups and with a tail of 16, of 8 and of fewer.
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(384, 4), cv::Size(352, 6),
                              cv::Size(304, 4), cv::Size(86, 6), cv::Size(38, 6), cv::Size(2, 2)}) {
    const cv::Mat image = randomImage(rng, size.height, size.width);
    cv::Mat half;
    cv::resize(image, half, cv::Size(size.width / 2, size.height / 2), 0, 0, cv::INTER_AREA);
    cv::Mat expected[3];
    cv::split(half, expected);
    for (const VectorWidth vectors : kVectorWidths) {
      Planes planes;
      halveToPlanes(image, planes, vectors);
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(planes[c].size(), expected[c].size());
        EXPECT_EQ(cv::countNonZero(planes[c] != expected[c]), 0)
            << size << " channel " << c << ", " << widthName(vectors);
      }
    }
  }
  EXPECT_THROW(halveToPlanes(cv::Mat(5, 4, CV_8UC3), *std::make_unique<Planes>()),
               std::invalid_argument);
}

TEST(ColourPass, SmoothedGreenMaskIsBlurThenMaskWithoutStrip) {
  cv::RNG rng(14);
  for (int trial = 0; trial < 40; ++trial) {
    const int cols = trial % 3 == 0 ? 160 : (trial % 3 == 1 ? 45 : 61);
    const cv::Mat image = randomImage(rng, trial % 3 == 0 ? 120 : 7, cols);
    const cv::Matx34d green = testsPassingSome(rng, image);
    const cv::Matx34d strip = testsPassingSome(rng, image);
    cv::Mat smooth;
    cv::GaussianBlur(image, smooth, cv::Size(3, 3), 0);
    cv::Mat expected = referenceMask(smooth, green, 4.0);
    expected.setTo(0, referenceMask(smooth, strip, 4.0));
    Planes planes;
    splitToPlanes(image, planes);
    for (const VectorWidth vectors : kVectorWidths) {
      cv::Mat mask;
      const cv::Rect box = smoothedGreenMask(planes, fixedPointTests(green, 4.0),
                                             fixedPointTests(strip, 4.0), mask, vectors);
      ASSERT_EQ(mask.size(), expected.size()) << "trial " << trial << ", " << widthName(vectors);
      EXPECT_EQ(cv::countNonZero(mask != expected), 0)
          << "trial " << trial << ", " << widthName(vectors);
      EXPECT_EQ(box, nonZeroBox(expected)) << "trial " << trial << ", " << widthName(vectors);
    }
  }
}

TEST(ColourPass, MaskedPlaneSumsAreMeanAndMinMaxLocWithTheMask) {
  cv::RNG rng(15);
  for (int trial = 0; trial < 60; ++trial) {
    const cv::Mat image = randomImage(rng, 40, 57);
    Planes planes;
    splitToPlanes(image, planes);
    const int x = rng.uniform(0, 50), y = rng.uniform(0, 35);
    const cv::Rect box(x, y, rng.uniform(1, 58 - x), rng.uniform(1, 41 - y));
    // A mask of 0 and assorted non-zero values, empty in some trials.
    cv::Mat mask(box.size(), CV_8UC1);
    rng.fill(mask, cv::RNG::UNIFORM, 0, 256);
    mask.setTo(0, mask < (trial % 5 == 0 ? 256 : rng.uniform(0, 256)));
    const MaskedPlaneSums sums = maskedPlaneSums(planes, box, mask);
    EXPECT_EQ(sums.count, cv::countNonZero(mask)) << "trial " << trial;
    cv::Mat box_bgr;
    image(box).copyTo(box_bgr);
    const cv::Scalar expected_mean = cv::mean(box_bgr, mask);
    const std::array<double, 3> mean = sums.mean();
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(mean[c], expected_mean[c]) << "trial " << trial << " channel " << c;
      double expected_max = 0.0;
      cv::minMaxLoc(planes[c](box), nullptr, &expected_max, nullptr, nullptr, mask);
      EXPECT_EQ(sums.max[c], expected_max) << "trial " << trial << " channel " << c;
    }
  }
  EXPECT_THROW(maskedPlaneSums(
                   Planes{cv::Mat(4, 4, CV_8UC1), cv::Mat(4, 4, CV_8UC1), cv::Mat(4, 4, CV_8UC1)},
                   cv::Rect(2, 2, 3, 2), cv::Mat(2, 3, CV_8UC1)),
               std::invalid_argument);
}

TEST(ColourPass, SaturationIsCvtColorsOnEveryColour) {
  // All 2^24 colours in one 4096 x 4096 image, and each one's saturation from cv::cvtColor.
  cv::Mat every(4096, 4096, CV_8UC3);
  for (int y = 0; y < every.rows; ++y) {
    auto* row = every.ptr<cv::Vec3b>(y);
    for (int x = 0; x < every.cols; ++x) {
      const int colour = y * every.cols + x;
      row[x] =
          cv::Vec3b(static_cast<uchar>(colour & 0xff), static_cast<uchar>((colour >> 8) & 0xff),
                    static_cast<uchar>(colour >> 16));
    }
  }
  cv::Mat hsv;
  cv::cvtColor(every, hsv, cv::COLOR_BGR2HSV);
  int differing = 0;
  for (int y = 0; y < every.rows; ++y) {
    const auto* colours = every.ptr<cv::Vec3b>(y);
    const auto* expected = hsv.ptr<cv::Vec3b>(y);
    for (int x = 0; x < every.cols; ++x) {
      const cv::Vec3b& p = colours[x];
      if (hsvSaturation(p[0], p[1], p[2]) != expected[x][1] && ++differing <= 5) {
        ADD_FAILURE() << "BGR " << int(p[0]) << "," << int(p[1]) << "," << int(p[2])
                      << ": saturation " << int(hsvSaturation(p[0], p[1], p[2])) << ", cvtColor "
                      << int(expected[x][1]);
      }
    }
  }
  EXPECT_EQ(differing, 0);
}

TEST(ColourPass, RefusesTestsOutsideTheFixedPointRange) {
  cv::Matx34d tests = cv::Matx34d::zeros();
  tests(1, 2) = 2.5;  // 16 x 2.5 = 40: beyond cv::transform's fixed-point coefficients
  EXPECT_THROW(fixedPointTests(tests, 4.0), std::invalid_argument);
}

}  // namespace
}  // namespace speedy::controller::vision
