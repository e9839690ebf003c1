#include "image_effects.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

}  // namespace speedy::render
