#include "image_effects.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "speedy/robot/random_stream.hpp"

namespace speedy::render {

namespace {

// wyrand (Wang Yi): a counter-based 64-bit generator, one multiply per output.
std::uint64_t wyrand(std::uint64_t& state) {
  state += 0xa0761d6478bd642fULL;
  const __uint128_t product = static_cast<__uint128_t>(state) * (state ^ 0xe7037ed1a0b428dbULL);
  return static_cast<std::uint64_t>(product) ^ static_cast<std::uint64_t>(product >> 64);
}

// A sum of four uniform bytes (Irwin-Hall, n = 4) is close to Gaussian: mean 510, standard
// deviation sqrt(4 * (256^2 - 1) / 12) = 147.8.
constexpr int kByteSumMax = 1020;
constexpr int kByteSumMean = 510;
constexpr double kByteSumSigma = 147.80;

std::uint8_t saturate(int value) {
  return static_cast<std::uint8_t>(value < 0 ? 0 : (value > 255 ? 255 : value));
}

// A block of fixed length with non-aliasing pointers, which the compiler vectorises at -O2.
constexpr std::size_t kBlock = 64;
void addBlock(std::uint8_t* __restrict data, const std::int8_t* __restrict noise) {
  for (std::size_t i = 0; i < kBlock; ++i) {
    data[i] = saturate(data[i] + noise[i]);
  }
}

}  // namespace

void applyBlur(cv::Mat& image_bgr, double sigma_px) {
  if (sigma_px <= 0.0) {
    return;
  }
  // A kernel of +-3 sigma, odd.
  const int size = 2 * static_cast<int>(std::ceil(3.0 * sigma_px)) + 1;
  cv::GaussianBlur(image_bgr, image_bgr, cv::Size(size, size), sigma_px, sigma_px,
                   cv::BORDER_REPLICATE);
}

void SensorNoise::fillPool(double sigma, std::uint64_t seed) {
  // Noise level for each possible byte sum, rounded to whole levels, within an int8.
  std::int8_t noise_of_sum[kByteSumMax + 1];
  for (int sum = 0; sum <= kByteSumMax; ++sum) {
    const long level = std::lround((sum - kByteSumMean) * sigma / kByteSumSigma);
    noise_of_sum[sum] = static_cast<std::int8_t>(std::clamp(level, -127L, 127L));
  }
  pool_.resize(kPoolSamples);
  std::uint64_t state = robot::deriveSeed(seed, "sensor-noise-pool");
  for (std::size_t i = 0; i < kPoolSamples; i += 2) {
    // Two samples per draw: the sums of bytes 0..3 and 4..7, added pairwise in parallel.
    const std::uint64_t bits = wyrand(state);
    const std::uint64_t pairs =
        (bits & 0x00ff00ff00ff00ffULL) + ((bits >> 8) & 0x00ff00ff00ff00ffULL);
    const std::uint64_t sums =
        (pairs & 0x0000ffff0000ffffULL) + ((pairs >> 16) & 0x0000ffff0000ffffULL);
    pool_[i] = noise_of_sum[sums & 0xffffffffULL];
    pool_[i + 1] = noise_of_sum[sums >> 32];
  }
  pool_sigma_ = sigma;
  pool_seed_ = seed;
}

void SensorNoise::apply(cv::Mat& image, double sigma, std::uint64_t seed,
                        std::uint64_t frame_index) {
  const std::size_t count = image.total() * image.channels();
  if (image.depth() != CV_8U || !image.isContinuous() || count > kPoolSamples) {
    throw std::invalid_argument(
        "sensor noise needs a continuous 8-bit image of at most 2^20 values");
  }
  if (pool_.empty() || pool_sigma_ != sigma || pool_seed_ != seed) {
    fillPool(sigma, seed);
  }
  const std::uint64_t offset =
      robot::deriveSeed(seed, "sensor-noise", frame_index) % (kPoolSamples - count + 1);
  std::uint8_t* data = image.data;
  const std::int8_t* noise = pool_.data() + offset;
  std::size_t i = 0;
  for (; i + kBlock <= count; i += kBlock) {
    addBlock(data + i, noise + i);
  }
  for (; i < count; ++i) {
    data[i] = saturate(data[i] + noise[i]);
  }
}

void applyChannelGains(cv::Mat& image_bgr, const std::array<double, 3>& gains_bgr) {
  if (image_bgr.type() != CV_8UC3 || !image_bgr.isContinuous()) {
    throw std::invalid_argument("applyChannelGains needs a continuous 8-bit BGR image");
  }
  cv::Mat levels(1, 256, CV_8UC3);
  for (int level = 0; level < 256; ++level) {
    const auto value = static_cast<std::uint8_t>(level);
    levels.at<cv::Vec3b>(0, level) = cv::Vec3b(value, value, value);
  }
  cv::Mat gained;
  cv::multiply(levels, cv::Scalar(gains_bgr[0], gains_bgr[1], gains_bgr[2]), gained);
  // One table per channel (cv::LUT with a three-channel table is slower than cv::multiply).
  std::array<std::array<std::uint8_t, 256>, 3> table{};
  for (int level = 0; level < 256; ++level) {
    for (int channel = 0; channel < 3; ++channel) {
      table[channel][level] = gained.at<cv::Vec3b>(0, level)[channel];
    }
  }
  std::uint8_t* const data = image_bgr.data;
  const std::size_t count = image_bgr.total() * 3;
  for (std::size_t i = 0; i < count; i += 3) {
    data[i] = table[0][data[i]];
    data[i + 1] = table[1][data[i + 1]];
    data[i + 2] = table[2][data[i + 2]];
  }
}

void applyYuyvChroma(cv::Mat& image_bgr, cv::Mat& ycrcb) {
  cv::cvtColor(image_bgr, ycrcb, cv::COLOR_BGR2YCrCb);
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
  cv::cvtColor(ycrcb, image_bgr, cv::COLOR_YCrCb2BGR);
}

void applyJpeg(cv::Mat& image_bgr, int quality, std::vector<std::uint8_t>& encoded) {
  if (quality < 1 || quality > 100) {
    throw std::invalid_argument("applyJpeg: quality must be in 1..100");
  }
  if (!cv::imencode(".jpg", image_bgr, encoded, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    throw std::runtime_error("applyJpeg: JPEG encoding failed");
  }
  const cv::Size size = image_bgr.size();
  const int type = image_bgr.type();
  // A buffer another cv::Mat shares is not written over: the image gets one of its own.
  if (image_bgr.u != nullptr && image_bgr.u->refcount > 1) image_bgr.release();
  cv::imdecode(encoded, cv::IMREAD_COLOR, &image_bgr);
  if (image_bgr.size() != size || image_bgr.type() != type) {
    throw std::runtime_error("applyJpeg: JPEG decoding failed");
  }
}

namespace {
// cv::remap's INTER_BITS: positions in 1/32 pixel.
constexpr int kRemapBits = 5;
constexpr int kRemapSteps = 1 << kRemapBits;
}  // namespace

void FixedPointMaps::create(int rows, int cols) {
  xy.create(rows, cols, CV_16SC2);
  fraction.create(rows, cols, CV_16UC1);
}

void FixedPointMaps::set(int row, int col, float x, float y) {
  // As cv::remap and cv::convertMaps: the float product, rounded by the current (nearest, ties to
  // even) mode, then the integer part by an arithmetic shift (floor) and the low bits.
  const auto fixed_x = static_cast<int>(std::lrint(x * static_cast<float>(kRemapSteps)));
  const auto fixed_y = static_cast<int>(std::lrint(y * static_cast<float>(kRemapSteps)));
  const auto clamp_short = [](int value) {
    return static_cast<std::int16_t>(std::clamp(value, -32768, 32767));
  };
  auto* const integer = xy.ptr<std::int16_t>(row) + 2 * col;
  integer[0] = clamp_short(fixed_x >> kRemapBits);
  integer[1] = clamp_short(fixed_y >> kRemapBits);
  fraction.ptr<std::uint16_t>(row)[col] = static_cast<std::uint16_t>(
      (fixed_y & (kRemapSteps - 1)) * kRemapSteps + (fixed_x & (kRemapSteps - 1)));
}

TurnWarp::TurnWarp(const robot::CameraModel& camera)
    : width_px_(camera.intrinsics().width_px),
      height_px_(camera.intrinsics().height_px),
      pixels_per_rad_(camera.intrinsics().fx_px) {
  const cv::Size size(width_px_, height_px_);
  first_x_.create(size, CV_32F);
  first_y_.create(size, CV_32F);
  second_x_.create(size, CV_32F);
  second_y_.create(size, CV_32F);
  const Eigen::Matrix3d robot_from_camera = camera.robotFromCamera().linear();
  // Where the ray of `pixel` at a heading turned by `turn_rad` lies in the reference image.
  const auto source = [&](const Eigen::Vector2d& ideal, double turn_rad) -> Eigen::Vector2d {
    const Eigen::Vector3d ray = robot_from_camera.transpose() *
                                (Eigen::AngleAxisd(turn_rad, Eigen::Vector3d::UnitZ()) *
                                 (robot_from_camera * Eigen::Vector3d(ideal.x(), ideal.y(), 1.0)));
    return camera.pixelFromNormalised(ray.head<2>() / ray.z());
  };
  const double h = kFitTurnRad;
  for (int row = 0; row < height_px_; ++row) {
    for (int col = 0; col < width_px_; ++col) {
      const Eigen::Vector2d pixel(col, row);
      const Eigen::Vector2d ideal = camera.normalisedFromPixel(pixel);
      const Eigen::Vector2d ahead = source(ideal, h);
      const Eigen::Vector2d behind = source(ideal, -h);
      const Eigen::Vector2d first = (ahead - behind) / (2.0 * h);
      const Eigen::Vector2d second = (ahead - 2.0 * pixel + behind) / (h * h);
      first_x_.at<float>(row, col) = static_cast<float>(first.x());
      first_y_.at<float>(row, col) = static_cast<float>(first.y());
      second_x_.at<float>(row, col) = static_cast<float>(second.x());
      second_y_.at<float>(row, col) = static_cast<float>(second.y());
    }
  }
}

void TurnWarp::apply(cv::Mat& image_bgr, const std::vector<double>& turn_rad, int samples) {
  if (image_bgr.cols != width_px_ || image_bgr.rows != height_px_ || image_bgr.type() != CV_8UC3) {
    throw std::invalid_argument("TurnWarp: the image is not the camera's size or not 8-bit BGR");
  }
  if (samples < 1 || turn_rad.size() != static_cast<std::size_t>(samples * height_px_)) {
    throw std::invalid_argument("TurnWarp: need samples >= 1 turns for each row");
  }
  map_x_.create(height_px_, width_px_, CV_32F);
  map_y_.create(height_px_, width_px_, CV_32F);
  if (samples > 1) sum_ = cv::Mat::zeros(height_px_, width_px_, CV_32FC3);
  for (int sample = 0; sample < samples; ++sample) {
    for (int row = 0; row < height_px_; ++row) {
      const auto turn =
          static_cast<float>(turn_rad[static_cast<std::size_t>(sample * height_px_ + row)]);
      const float half_square = 0.5f * turn * turn;
      const float* first_x = first_x_.ptr<float>(row);
      const float* first_y = first_y_.ptr<float>(row);
      const float* second_x = second_x_.ptr<float>(row);
      const float* second_y = second_y_.ptr<float>(row);
      float* map_x = map_x_.ptr<float>(row);
      float* map_y = map_y_.ptr<float>(row);
      const auto row_f = static_cast<float>(row);
      for (int col = 0; col < width_px_; ++col) {
        map_x[col] = static_cast<float>(col) + turn * first_x[col] + half_square * second_x[col];
        map_y[col] = row_f + turn * first_y[col] + half_square * second_y[col];
      }
    }
    cv::remap(image_bgr, warped_, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    if (samples == 1) {
      warped_.copyTo(image_bgr);
      return;
    }
    cv::accumulate(warped_, sum_);
  }
  sum_.convertTo(image_bgr, CV_8UC3, 1.0 / samples);
}

}  // namespace speedy::render
