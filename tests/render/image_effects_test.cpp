// The webcam's CPU effects in their faster formulations give, bit for bit, what the plain OpenCV
// calls they replace give (the records of randomized trials depend on it), on rendered frames.

#include "../../render/src/image_effects.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render_test_support.hpp"
#include "speedy/render/lighting.hpp"

namespace speedy::render {
namespace {

using testlab::differ;
using testlab::testLabRenderer;

// Rendered frames under a few lightings (lamp, shadows, noise, dark and bright), and one of every
// level on every channel.
std::vector<cv::Mat> frames() {
  std::vector<cv::Mat> images;
  const std::array<robot::Pose2D, 2> poses = {
      robot::Pose2D{testlab::kGreenCenterX, testlab::kGreenCenterY - 1000.0, 90.0},
      robot::Pose2D{testlab::kGreenCenterX - 600.0, 1400.0, 60.0}};
  for (int index = 0; index < 4; ++index) {
    const Lighting lighting = randomLighting(7, static_cast<std::uint64_t>(index));
    images.push_back(testLabRenderer().render(poses[index % 2], lighting, 3, false).image_bgr);
  }
  cv::Mat ramp(16, 48, CV_8UC3);
  for (int i = 0; i < 16 * 48 * 3; ++i) ramp.data[i] = static_cast<std::uint8_t>((i * 7) % 256);
  images.push_back(ramp);
  return images;
}

// frames(), and an image of uniform random pixels of each of `sizes`, drawn in turn from `seed`.
std::vector<cv::Mat> framesAndNoise(std::initializer_list<cv::Size> sizes, std::uint64_t seed) {
  std::vector<cv::Mat> images = frames();
  cv::RNG random(seed);
  for (const cv::Size size : sizes) {
    cv::Mat noise(size, CV_8UC3);
    random.fill(noise, cv::RNG::UNIFORM, 0, 256);
    images.push_back(noise);
  }
  return images;
}

TEST(ImageEffects, ChannelGainsAreOpenCvsMultiplyBitForBit) {
  // Gains that round to ties (1.5 of an odd level), clip (2.0), darken and barely change.
  const std::vector<std::array<double, 3>> gains = {
      {1.5, 1.0, 0.5}, {2.0, 1.0, 1.7321}, {0.61803, 1.0, 1.004}, {1.25, 0.75, 1.0 / 3.0}};
  // The frames, and random pixels in images shorter and longer than a 192-byte block (whole and
  // not), plain and with AVX-512.
  const std::vector<cv::Mat> images =
      framesAndNoise({{1, 3}, {63, 3}, {64, 3}, {65, 3}, {130, 3}, {320, 3}}, 15);
  for (const cv::Mat& frame : images) {
    for (const std::array<double, 3>& gain : gains) {
      cv::Mat expected;
      cv::multiply(frame, cv::Scalar(gain[0], gain[1], gain[2]), expected);
      for (const bool wide : {true, false}) {
        cv::Mat image = frame.clone();
        applyChannelGains(image, gain, wide);
        EXPECT_FALSE(differ(image, expected))
            << gain[0] << " " << gain[1] << " " << gain[2] << " " << frame.size() << " " << wide;
      }
    }
  }
}

TEST(ImageEffects, SaturatingNoiseIsTheSumClampedToBytes) {
  // Every level with every noise value (both saturations and everything between), then random
  // bytes in lengths below, at and above the 32 bytes of a vector and the 64 of a plain block,
  // from an offset that leaves the vectors unaligned; plain and with AVX2.
  std::vector<std::uint8_t> levels;
  std::vector<std::int8_t> noise;
  for (int level = 0; level < 256; ++level) {
    for (int value = -128; value < 128; ++value) {
      levels.push_back(static_cast<std::uint8_t>(level));
      noise.push_back(static_cast<std::int8_t>(value));
    }
  }
  cv::RNG random(16);
  std::vector<std::pair<std::vector<std::uint8_t>, std::vector<std::int8_t>>> cases = {
      {levels, noise}};
  for (const std::size_t count : {1, 31, 32, 33, 63, 64, 65, 97, 320 * 240 * 3 + 5}) {
    std::vector<std::uint8_t> data(count);
    std::vector<std::int8_t> added(count);
    for (std::size_t i = 0; i < count; ++i) {
      data[i] = static_cast<std::uint8_t>(random.uniform(0, 256));
      added[i] = static_cast<std::int8_t>(random.uniform(-128, 128));
    }
    cases.emplace_back(data, added);
  }
  for (const auto& [data, added] : cases) {
    std::vector<std::uint8_t> expected(data.size());
    for (std::size_t i = 0; i < data.size(); ++i) {
      expected[i] = static_cast<std::uint8_t>(std::clamp(data[i] + added[i], 0, 255));
    }
    for (const std::size_t offset : {std::size_t{0}, std::size_t{1}}) {
      if (offset >= data.size()) continue;
      for (const bool wide : {true, false}) {
        std::vector<std::uint8_t> image = data;
        addSaturatingNoise(image.data() + offset, added.data() + offset, data.size() - offset,
                           wide);
        std::vector<std::uint8_t> want = data;
        std::copy(expected.begin() + static_cast<std::ptrdiff_t>(offset), expected.end(),
                  want.begin() + static_cast<std::ptrdiff_t>(offset));
        EXPECT_EQ(image, want) << data.size() << " bytes from " << offset << ", wide " << wide;
      }
    }
  }
}

TEST(ImageEffects, BgrFromBgraIsCvtColorBitForBit) {
  // Sizes below, at and above the eight pixels of a store and the eleven it needs, and a frame's;
  // random bytes, so that every channel of every pixel is checked to land in its place.
  cv::RNG random(15);
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(7, 1), cv::Size(8, 1), cv::Size(11, 1),
                              cv::Size(12, 3), cv::Size(19, 5), cv::Size(320, 240)}) {
    cv::Mat bgra(size, CV_8UC4);
    random.fill(bgra, cv::RNG::UNIFORM, 0, 256);
    cv::Mat expected;
    cv::cvtColor(bgra, expected, cv::COLOR_BGRA2BGR);
    for (const bool wide : {true, false}) {
      cv::Mat image;
      bgrFromBgra(bgra, image, wide);
      EXPECT_FALSE(differ(image, expected)) << size << " wide vectors " << wide;
    }
  }
  cv::Mat image;
  EXPECT_THROW(bgrFromBgra(cv::Mat(4, 4, CV_8UC3), image), std::invalid_argument);
}

TEST(ImageEffects, JpegRoundTripIsADecodeOfTheEncodingAndLeavesSharedImagesAlone) {
  std::vector<std::uint8_t> scratch;
  for (const cv::Mat& frame : frames()) {
    for (const int quality : {50, 90}) {
      std::vector<std::uint8_t> encoded;
      ASSERT_TRUE(cv::imencode(".jpg", frame, encoded, {cv::IMWRITE_JPEG_QUALITY, quality}));
      const cv::Mat expected = cv::imdecode(encoded, cv::IMREAD_COLOR);
      cv::Mat image = frame.clone();
      const cv::Mat shared = image;  // another holder of the same pixels
      const cv::Mat before = image.clone();
      applyJpeg(image, quality, scratch);
      EXPECT_FALSE(differ(image, expected));
      EXPECT_FALSE(differ(shared, before));
    }
  }
  // An unshared image is decoded into its own buffer.
  cv::Mat image = frames().front();
  const std::uint8_t* const pixels = image.data;
  applyJpeg(image, 70, scratch);
  EXPECT_EQ(image.data, pixels);
}

TEST(ImageEffects, FixedRemapOfBgraIsCvtColorAndCvRemapBitForBit) {
  // Positions over and beyond the frame (the border is replicated), on the 1/64 grid where
  // rounding to 1/32 ties, and in between.
  for (const cv::Mat& frame : frames()) {
    cv::Mat map_x(frame.rows, frame.cols, CV_32FC1);
    cv::Mat map_y(frame.rows, frame.cols, CV_32FC1);
    cv::RNG random(static_cast<std::uint64_t>(frame.cols) * 31 + frame.rows);
    for (int row = 0; row < frame.rows; ++row) {
      for (int col = 0; col < frame.cols; ++col) {
        const bool tie = (row + col) % 3 == 0;
        map_x.at<float>(row, col) =
            tie ? static_cast<float>(random.uniform(-256, 64 * (frame.cols + 4))) / 64.0f
                : random.uniform(-3.0f, frame.cols + 3.0f);
        map_y.at<float>(row, col) =
            tie ? static_cast<float>(random.uniform(-256, 64 * (frame.rows + 4))) / 64.0f
                : random.uniform(-3.0f, frame.rows + 3.0f);
      }
    }
    cv::Mat bgra;
    cv::cvtColor(frame, bgra, cv::COLOR_BGR2BGRA);
    // An alpha that is not all 255, as it is ignored.
    cv::randu(bgra.reshape(1, static_cast<int>(bgra.total())).col(3), 0, 256);
    cv::Mat expected;
    cv::remap(frame, expected, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    FixedRemap remap(map_x, map_y);
    for (const bool wide : {true, false}) {
      remap.useWideVectors(wide);
      cv::Mat image;
      remap.apply(bgra, image);
      EXPECT_FALSE(differ(image, expected)) << frame.size() << ", wide vectors " << wide;
    }
  }
  EXPECT_THROW(FixedRemap(cv::Mat(4, 4, CV_32FC1), cv::Mat(4, 5, CV_32FC1)), std::invalid_argument);
  cv::Mat wrong_size(3, 3, CV_8UC4);
  cv::Mat image;
  FixedRemap remap(cv::Mat::zeros(4, 4, CV_32FC1), cv::Mat::zeros(4, 4, CV_32FC1));
  EXPECT_THROW(remap.apply(wrong_size, image), std::invalid_argument);
}

// What TurnWarp::apply replaces: each copy through cv::remap of its float maps, the copies summed
// by cv::accumulate and scaled back by convertTo.
cv::Mat turnWarpByOpenCv(const TurnWarp& warp, const cv::Mat& image,
                         const std::vector<double>& turn_rad, int samples) {
  cv::Mat map_x;
  cv::Mat map_y;
  cv::Mat warped;
  cv::Mat sum = cv::Mat::zeros(image.rows, image.cols, CV_32FC3);
  for (int sample = 0; sample < samples; ++sample) {
    warp.sampleMaps(turn_rad, sample, map_x, map_y);
    cv::remap(image, warped, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    if (samples == 1) return warped;
    cv::accumulate(warped, sum);
  }
  cv::Mat mean;
  sum.convertTo(mean, CV_8UC3, 1.0 / samples);
  return mean;
}

TEST(ImageEffects, TurnWarpIsCvRemapAccumulateAndConvertBitForBit) {
  // A pinhole and a strongly barrel-distorted lens; every number of copies a frame can get; turns
  // of a rolling shutter and a blur (rows apart, copies apart) up to well beyond the image's edge.
  robot::CameraParams barrel = testLabRenderer().camera().params();
  barrel.distortion.k1 = -0.3;
  barrel.distortion.k2 = 0.05;
  const std::array<robot::CameraModel, 2> cameras = {testLabRenderer().camera(),
                                                     robot::CameraModel(barrel)};
  std::vector<cv::Mat> images;
  for (const cv::Mat& frame : frames()) {
    if (frame.size() ==
        cv::Size(cameras[0].intrinsics().width_px, cameras[0].intrinsics().height_px)) {
      images.push_back(frame);
    }
  }
  ASSERT_FALSE(images.empty());
  cv::RNG random(15);
  for (const robot::CameraModel& camera : cameras) {
    TurnWarp warp(camera);
    const int rows = camera.intrinsics().height_px;
    for (int samples = 1; samples <= 16; ++samples) {
      for (const double largest_rad : {0.004, 0.03, 0.11, 0.6}) {
        const cv::Mat& frame = images[static_cast<std::size_t>(samples) % images.size()];
        std::vector<double> turn_rad(static_cast<std::size_t>(samples * rows));
        const double offset = random.uniform(-largest_rad, largest_rad);
        for (int sample = 0; sample < samples; ++sample) {
          for (int row = 0; row < rows; ++row) {
            turn_rad[static_cast<std::size_t>(sample * rows + row)] =
                offset * (1.0 - static_cast<double>(row) / rows) +
                largest_rad * (static_cast<double>(sample) / std::max(1, samples - 1) - 0.5);
          }
        }
        const cv::Mat expected = turnWarpByOpenCv(warp, frame, turn_rad, samples);
        for (const bool wide : {true, false}) {
          warp.useWideVectors(wide);
          cv::Mat image = frame.clone();
          warp.apply(image, turn_rad, samples);
          EXPECT_FALSE(differ(image, expected))
              << samples << " copies, " << largest_rad << " rad, wide vectors " << wide;
          EXPECT_TRUE(differ(image, frame)) << samples << " copies, " << largest_rad << " rad";
        }
      }
    }
  }
}

// What applyYuyvChroma replaces: OpenCV's conversion to YCrCb, each pair of columns given the
// rounded-up mean of its chroma, and OpenCV's conversion back.
cv::Mat yuyvChromaByOpenCv(const cv::Mat& image) {
  cv::Mat ycrcb;
  cv::cvtColor(image, ycrcb, cv::COLOR_BGR2YCrCb);
  for (int row = 0; row < ycrcb.rows; ++row) {
    auto* pixel = ycrcb.ptr<cv::Vec3b>(row);
    for (int col = 0; col + 1 < ycrcb.cols; col += 2) {
      for (int channel = 1; channel < 3; ++channel) {
        const int mean = (pixel[col][channel] + pixel[col + 1][channel] + 1) / 2;
        pixel[col][channel] = static_cast<std::uint8_t>(mean);
        pixel[col + 1][channel] = static_cast<std::uint8_t>(mean);
      }
    }
  }
  cv::Mat result;
  cv::cvtColor(ycrcb, result, cv::COLOR_YCrCb2BGR);
  return result;
}

TEST(ImageEffects, YuyvChromaIsOpenCvsConversionsAndMeansBitForBit) {
  // The frames, random pixels in rows of odd and even lengths (an odd last column keeps its own
  // chroma) and shorter than a vector, and every one of the 2^24 colours, 2^20 at a time.
  const std::vector<cv::Mat> images =
      framesAndNoise({{1, 5}, {2, 5}, {7, 5}, {33, 5}, {257, 5}, {320, 5}}, 15);
  for (const cv::Mat& image : images) {
    cv::Mat fused = image.clone();
    applyYuyvChroma(fused);
    EXPECT_FALSE(differ(fused, yuyvChromaByOpenCv(image))) << image.cols << " x " << image.rows;
  }
  cv::Mat colours(256, 4096, CV_8UC3);
  for (std::uint32_t first = 0; first < (1U << 24); first += 1U << 20) {
    for (std::uint32_t i = 0; i < (1U << 20); ++i) {
      const std::uint32_t colour = first + i;
      colours.data[3 * i] = static_cast<std::uint8_t>(colour);
      colours.data[3 * i + 1] = static_cast<std::uint8_t>(colour >> 8);
      colours.data[3 * i + 2] = static_cast<std::uint8_t>(colour >> 16);
    }
    cv::Mat fused = colours.clone();
    applyYuyvChroma(fused);
    ASSERT_FALSE(differ(fused, yuyvChromaByOpenCv(colours))) << "colours from " << first;
  }
  cv::Mat grey(2, 2, CV_8UC1);
  EXPECT_THROW(applyYuyvChroma(grey), std::invalid_argument);
}

TEST(ImageEffects, LensBlurIsOpenCvsGaussianBlurBitForBit) {
  // Every kernel radius (1 .. 9 px), where 3 sigma is just above and below a whole pixel, on the
  // frames and on images smaller than the kernel (the border is replicated), white ones included
  // (the largest sums), with one blur reused across sigmas and sizes, plain and with AVX2.
  const std::vector<double> sigmas = {0.01, 0.3, 0.34, 0.5, 0.6667, 0.8, 1.0,
                                      1.2,  1.5, 1.9,  2.2, 2.5,    2.9, 3.0};
  std::vector<cv::Mat> images =
      framesAndNoise({{1, 1}, {7, 1}, {1, 9}, {5, 4}, {33, 21}, {70, 3}}, 5);
  images.push_back(cv::Mat(24, 40, CV_8UC3, cv::Scalar(255, 255, 255)));
  for (const bool wide : {false, true}) {
    GaussianLensBlur blur;
    blur.useWideVectors(wide);
    for (const double sigma : sigmas) {
      const int size = 2 * static_cast<int>(std::ceil(3.0 * sigma)) + 1;
      for (const cv::Mat& frame : images) {
        cv::Mat expected;
        cv::GaussianBlur(frame, expected, cv::Size(size, size), sigma, sigma, cv::BORDER_REPLICATE);
        cv::Mat image = frame.clone();
        blur.apply(image, sigma);
        EXPECT_FALSE(differ(image, expected))
            << "sigma " << sigma << ", " << frame.cols << "x" << frame.rows << ", wide " << wide;
      }
    }
  }
}

TEST(ImageEffects, LensBlurOfNoSigmaLeavesTheImageAndRefusesOtherImages) {
  GaussianLensBlur blur;
  const cv::Mat frame = frames().front();
  cv::Mat image = frame.clone();
  blur.apply(image, 0.0);
  EXPECT_FALSE(differ(image, frame));
  cv::Mat bgra(4, 4, CV_8UC4, cv::Scalar::all(9));
  EXPECT_THROW(blur.apply(bgra, 1.0), std::invalid_argument);
  EXPECT_THROW(blur.apply(image, 3.5), std::invalid_argument);
}

}  // namespace
}  // namespace speedy::render
