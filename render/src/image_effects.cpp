#include "image_effects.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <immintrin.h>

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

// The first bytes of `data` with their noise, 32 at a time: a level less 128 is a signed byte, to
// which the noise is added with signed saturation (-128..127) and 128 given back, which is the
// sum clamped to 0..255. Returns how many bytes it did (a multiple of 32; the caller does the
// rest).
__attribute__((target("avx2"))) std::size_t addSaturatingNoiseAvx2(std::uint8_t* data,
                                                                   const std::int8_t* noise,
                                                                   std::size_t count) {
  const __m256i offset = _mm256_set1_epi8(static_cast<char>(0x80));
  std::size_t i = 0;
  for (; i + 32 <= count; i += 32) {
    auto* const block = reinterpret_cast<__m256i*>(data + i);
    const __m256i level = _mm256_xor_si256(_mm256_loadu_si256(block), offset);
    const __m256i added =
        _mm256_adds_epi8(level, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(noise + i)));
    _mm256_storeu_si256(block, _mm256_xor_si256(added, offset));
  }
  return i;
}

}  // namespace

bool hasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

void addSaturatingNoise(std::uint8_t* data, const std::int8_t* noise, std::size_t count,
                        bool wide_vectors) {
  std::size_t i = 0;
  if (wide_vectors && hasAvx2()) {
    i = addSaturatingNoiseAvx2(data, noise, count);
  }
  for (; i + kBlock <= count; i += kBlock) {
    addBlock(data + i, noise + i);
  }
  for (; i < count; ++i) {
    data[i] = saturate(data[i] + noise[i]);
  }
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
  addSaturatingNoise(image.data, pool_.data() + offset, count);
}

namespace {

using ChannelTables = std::array<std::array<std::uint8_t, 256>, 3>;

bool hasAvx512Vbmi() {
  static const bool has =
      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vbmi");
  return has;
}

// The tables applied to the first bytes of `data` (BGR, `count` bytes), 192 bytes (64 pixels) at a
// time: each byte looked up in all three tables (vpermi2b over each table's two halves, the
// level's top bit choosing the half) and the one of its channel kept. Returns how many bytes it
// did (a multiple of 192; the caller does the rest).
__attribute__((target("avx512f,avx512bw,avx512vbmi"))) std::size_t channelGainsAvx512(
    std::uint8_t* data, std::size_t count, const ChannelTables& table) {
  // Each table in quarters of 64 levels.
  __m512i quarter[3][4];
  for (int channel = 0; channel < 3; ++channel) {
    for (int part = 0; part < 4; ++part) {
      quarter[channel][part] =
          _mm512_loadu_si512(table[static_cast<std::size_t>(channel)].data() + 64 * part);
    }
  }
  // Which bytes of a 64-byte block are of channel c, for the blocks starting at channel 0, 1, 2
  // of a pixel (64 = 1 mod 3: the three blocks of 192 bytes start at channels 0, 1, 2).
  __mmask64 of_channel[3][3];
  for (int phase = 0; phase < 3; ++phase) {
    for (int channel = 0; channel < 3; ++channel) {
      std::uint64_t mask = 0;
      for (int j = 0; j < 64; ++j) {
        if ((phase + j) % 3 == channel) mask |= std::uint64_t{1} << j;
      }
      of_channel[phase][channel] = mask;
    }
  }
  std::size_t i = 0;
  for (; i + 192 <= count; i += 192) {
    for (int phase = 0; phase < 3; ++phase) {
      std::uint8_t* const block = data + i + 64 * phase;
      const __m512i levels = _mm512_loadu_si512(block);
      const __mmask64 upper = _mm512_movepi8_mask(levels);
      __m512i result = levels;
      for (int channel = 0; channel < 3; ++channel) {
        const __m512i below =
            _mm512_permutex2var_epi8(quarter[channel][0], levels, quarter[channel][1]);
        const __m512i above =
            _mm512_permutex2var_epi8(quarter[channel][2], levels, quarter[channel][3]);
        result = _mm512_mask_mov_epi8(result, of_channel[phase][channel],
                                      _mm512_mask_mov_epi8(below, upper, above));
      }
      _mm512_storeu_si512(block, result);
    }
  }
  return i;
}

}  // namespace

void applyChannelGains(cv::Mat& image_bgr, const std::array<double, 3>& gains_bgr,
                       bool wide_vectors) {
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
  ChannelTables table{};
  for (int level = 0; level < 256; ++level) {
    for (int channel = 0; channel < 3; ++channel) {
      table[channel][level] = gained.at<cv::Vec3b>(0, level)[channel];
    }
  }
  std::uint8_t* const data = image_bgr.data;
  const std::size_t count = image_bgr.total() * 3;
  std::size_t i = 0;
  if (wide_vectors && hasAvx512Vbmi()) {
    i = channelGainsAvx512(data, count, table);
  }
  for (; i < count; i += 3) {
    data[i] = table[0][data[i]];
    data[i + 1] = table[1][data[i + 1]];
    data[i + 2] = table[2][data[i + 2]];
  }
}

namespace {

// OpenCV's fixed-point BGR <-> YCrCb for 8-bit images (cv::COLOR_BGR2YCrCb and back): 14-bit
// integer coefficients of the BT.601 matrix, each product rounded half up by CV_DESCALE.
constexpr int kYcrcbShift = 14;
constexpr int kYcrcbHalf = 1 << (kYcrcbShift - 1);
constexpr int kChromaZero = 128;  // the chroma of a grey
constexpr int kBlueToY = 1868;
constexpr int kGreenToY = 9617;
constexpr int kRedToY = 4899;
constexpr int kRedMinusYToCr = 11682;
constexpr int kBlueMinusYToCb = 9241;
constexpr int kCrToRed = 22987;
constexpr int kCrToGreen = -11698;
constexpr int kCbToGreen = -5636;
constexpr int kCbToBlue = 29049;
// Pixels per block of the row pass (an even number: the block holds whole column pairs).
constexpr int kYuyvBlock = 128;

int descale(int value) { return (value + kYcrcbHalf) >> kYcrcbShift; }
int clampToByte(int value) { return value < 0 ? 0 : (value > 255 ? 255 : value); }

// kYuyvBlock pixels of a BGR row in place: to YCrCb, each pair's chroma the rounded-up mean of
// its two, back to BGR. Planar arrays of fixed length, so that the compiler vectorises each step.
__attribute__((target_clones("avx2", "default"))) void yuyvBlock(std::uint8_t* __restrict bgr) {
  int luma[kYuyvBlock];
  int red_chroma[kYuyvBlock];
  int blue_chroma[kYuyvBlock];
  for (int i = 0; i < kYuyvBlock; ++i) {
    const int blue = bgr[3 * i];
    const int green = bgr[3 * i + 1];
    const int red = bgr[3 * i + 2];
    const int y = descale(blue * kBlueToY + green * kGreenToY + red * kRedToY);
    luma[i] = y;
    red_chroma[i] = clampToByte(descale((red - y) * kRedMinusYToCr + (kChromaZero << kYcrcbShift)));
    blue_chroma[i] =
        clampToByte(descale((blue - y) * kBlueMinusYToCb + (kChromaZero << kYcrcbShift)));
  }
  for (int i = 0; i < kYuyvBlock; i += 2) {
    const int red_mean = (red_chroma[i] + red_chroma[i + 1] + 1) >> 1;
    const int blue_mean = (blue_chroma[i] + blue_chroma[i + 1] + 1) >> 1;
    red_chroma[i] = red_mean;
    red_chroma[i + 1] = red_mean;
    blue_chroma[i] = blue_mean;
    blue_chroma[i + 1] = blue_mean;
  }
  for (int i = 0; i < kYuyvBlock; ++i) {
    const int cr = red_chroma[i] - kChromaZero;
    const int cb = blue_chroma[i] - kChromaZero;
    bgr[3 * i] = static_cast<std::uint8_t>(clampToByte(luma[i] + descale(cb * kCbToBlue)));
    bgr[3 * i + 1] = static_cast<std::uint8_t>(
        clampToByte(luma[i] + descale(cb * kCbToGreen + cr * kCrToGreen)));
    bgr[3 * i + 2] = static_cast<std::uint8_t>(clampToByte(luma[i] + descale(cr * kCrToRed)));
  }
}

}  // namespace

void applyYuyvChroma(cv::Mat& image_bgr) {
  if (image_bgr.type() != CV_8UC3) {
    throw std::invalid_argument("applyYuyvChroma needs an 8-bit BGR image");
  }
  const int width = image_bgr.cols;
  const int whole_blocks = width / kYuyvBlock * kYuyvBlock;
  std::array<std::uint8_t, 3 * kYuyvBlock> tail{};
  for (int row = 0; row < image_bgr.rows; ++row) {
    std::uint8_t* const pixels = image_bgr.ptr<std::uint8_t>(row);
    for (int col = 0; col < whole_blocks; col += kYuyvBlock) {
      yuyvBlock(pixels + 3 * col);
    }
    if (whole_blocks == width) continue;
    // The rest in a block of its own; an odd last pixel paired with a copy of itself keeps its
    // own chroma (the mean of two equal values is the value).
    const int rest = width - whole_blocks;
    std::copy(pixels + 3 * whole_blocks, pixels + 3 * width, tail.begin());
    if (rest % 2 == 1) {
      std::copy(pixels + 3 * (width - 1), pixels + 3 * width, tail.begin() + 3 * rest);
    }
    yuyvBlock(tail.data());
    std::copy(tail.begin(), tail.begin() + 3 * rest, pixels + 3 * whole_blocks);
  }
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

namespace {

// TurnWarp's fitted source position (one coordinate) of a pixel at `at` seen turned by `turn`.
float turnedSource(float at, float turn, float half_square, float first, float second) {
  return at + turn * first + half_square * second;
}

// One row of one copy of TurnWarp::apply: cv::remap's bilinear interpolation at the positions
// fixed_x, fixed_y (1/32 pixel, as cv::remap rounds them) of the padded image `source` (a
// row to spare after `height`), edges replicated, rounded as cv::remap rounds, added to `sum`
// (four int32 per column: blue, green, red, unused). Its result is
// (sum of pixel x weight + 512) >> 10, where the weights are the products of the 1/32 fractions'
// complements (cv::remap's 1/32768 weights over 32); interpolated across first and then down, which
// is the same sum in integers.
struct RowWarp {
  // The row's fit (TurnWarp's per-pixel derivatives), its index and the copy's turn.
  const float* first_x;
  const float* first_y;
  const float* second_x;
  const float* second_y;
  float row;
  float turn;
  float half_square;
  // The positions in 1/32 pixel (scratch of a row's length).
  std::int32_t* fixed_x;
  std::int32_t* fixed_y;
  int width;
  int height;
  const std::uint8_t* source;
  int source_step;
  int source_pixel_bytes;  // 3 (BGR, with a row to spare) or 4 (BGRA, the fourth byte unused)
  std::int32_t* sum;
};

// The positions of columns [from, width) in 1/32 pixel, as cv::remap rounds them (four
// at a time: the same float operations in the same order, and cvtps2dq rounds as lrint).
void fixedPositions(const RowWarp& row, int from) {
  const __m128 steps = _mm_set1_ps(static_cast<float>(kRemapSteps));
  const __m128 turn = _mm_set1_ps(row.turn);
  const __m128 half_square = _mm_set1_ps(row.half_square);
  const __m128 row4 = _mm_set1_ps(row.row);
  int col = from;
  for (; col + 4 <= row.width; col += 4) {
    const __m128 col4 = _mm_setr_ps(static_cast<float>(col), static_cast<float>(col + 1),
                                    static_cast<float>(col + 2), static_cast<float>(col + 3));
    const __m128 x = _mm_add_ps(_mm_add_ps(col4, _mm_mul_ps(turn, _mm_loadu_ps(row.first_x + col))),
                                _mm_mul_ps(half_square, _mm_loadu_ps(row.second_x + col)));
    const __m128 y = _mm_add_ps(_mm_add_ps(row4, _mm_mul_ps(turn, _mm_loadu_ps(row.first_y + col))),
                                _mm_mul_ps(half_square, _mm_loadu_ps(row.second_y + col)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(row.fixed_x + col),
                     _mm_cvtps_epi32(_mm_mul_ps(x, steps)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(row.fixed_y + col),
                     _mm_cvtps_epi32(_mm_mul_ps(y, steps)));
  }
  for (; col < row.width; ++col) {
    const float x = turnedSource(static_cast<float>(col), row.turn, row.half_square,
                                 row.first_x[col], row.second_x[col]);
    const float y =
        turnedSource(row.row, row.turn, row.half_square, row.first_y[col], row.second_y[col]);
    row.fixed_x[col] = static_cast<int>(std::lrint(x * static_cast<float>(kRemapSteps)));
    row.fixed_y[col] = static_cast<int>(std::lrint(y * static_cast<float>(kRemapSteps)));
  }
}

// Columns [from, width) one at a time.
void warpColumns(const RowWarp& row, int from) {
  for (int col = from; col < row.width; ++col) {
    const int fixed_x = row.fixed_x[col];
    const int fixed_y = row.fixed_y[col];
    // Clamping to the image makes cv::remap's saturation to int16 of the integer part moot.
    const int source_x = fixed_x >> kRemapBits;
    const int source_y = fixed_y >> kRemapBits;
    const int fraction_x = fixed_x & (kRemapSteps - 1);
    const int fraction_y = fixed_y & (kRemapSteps - 1);
    const int x0 = row.source_pixel_bytes * std::clamp(source_x, 0, row.width - 1);
    const int x1 = row.source_pixel_bytes * std::clamp(source_x + 1, 0, row.width - 1);
    const std::uint8_t* const top =
        row.source +
        static_cast<std::ptrdiff_t>(std::clamp(source_y, 0, row.height - 1)) * row.source_step;
    const std::uint8_t* const bottom =
        row.source +
        static_cast<std::ptrdiff_t>(std::clamp(source_y + 1, 0, row.height - 1)) * row.source_step;
    for (int channel = 0; channel < 3; ++channel) {
      const int across_top =
          top[x0 + channel] * (kRemapSteps - fraction_x) + top[x1 + channel] * fraction_x;
      const int across_bottom =
          bottom[x0 + channel] * (kRemapSteps - fraction_x) + bottom[x1 + channel] * fraction_x;
      row.sum[4 * col + channel] += (across_top * (kRemapSteps - fraction_y) +
                                     across_bottom * fraction_y + (1 << (2 * kRemapBits - 1))) >>
                                    (2 * kRemapBits);
    }
  }
}

// Eight columns at a time with AVX2 (loads of each pixel's four bytes), the rest by
// warpColumns. The same integer arithmetic, so the same result. (The pragma, unlike a target
// attribute, reaches the lambdas.)
#pragma GCC push_options
#pragma GCC target("avx2")
// The lambdas pass AVX vectors only among themselves, within this function: no ABI to keep.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
// Eight columns from `col` at the positions fixed_x, fixed_y (1/32 pixel): their interpolated
// pixels added to the row's sums or, with `out_bgr`, stored as BGR bytes at out_bgr + 3 col (32
// bytes written: the caller leaves room for the 8 past the 24 of the pixels).
__attribute__((always_inline)) inline void interpolateEightAvx2(const RowWarp& row, int col,
                                                                __m256i fixed_x, __m256i fixed_y,
                                                                std::uint8_t* out_bgr = nullptr) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256i low_bits = _mm256_set1_epi32(kRemapSteps - 1);
  const __m256i steps = _mm256_set1_epi32(kRemapSteps);
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i last_x = _mm256_set1_epi32(row.width - 1);
  const __m256i last_y = _mm256_set1_epi32(row.height - 1);
  const __m256i row_step = _mm256_set1_epi32(row.source_step);
  const __m256i half = _mm256_set1_epi32(1 << (2 * kRemapBits - 1));
  const auto clamp = [&](__m256i value, __m256i last) {
    return _mm256_min_epi32(_mm256_max_epi32(value, zero), last);
  };
  const int pixel_bytes = row.source_pixel_bytes;
  const auto byte_offset = [pixel_bytes](__m256i value) {
    return pixel_bytes == 4 ? _mm256_slli_epi32(value, 2)
                            : _mm256_add_epi32(value, _mm256_slli_epi32(value, 1));
  };
  // An int32 weight per pixel as int16 in each of its four channel lanes, for pixels (0 1 | 4 5)
  // and (2 3 | 6 7), the order of the byte unpacks.
  const auto spread_low = [](__m256i weight) {
    const __m256i pairs = _mm256_unpacklo_epi32(weight, weight);
    return _mm256_or_si256(pairs, _mm256_slli_epi32(pairs, 16));
  };
  const auto spread_high = [](__m256i weight) {
    const __m256i pairs = _mm256_unpackhi_epi32(weight, weight);
    return _mm256_or_si256(pairs, _mm256_slli_epi32(pairs, 16));
  };
  const auto* const base = reinterpret_cast<const int*>(row.source);
  const __m256i source_x = _mm256_srai_epi32(fixed_x, kRemapBits);
  const __m256i source_y = _mm256_srai_epi32(fixed_y, kRemapBits);
  const __m256i fraction_x = _mm256_and_si256(fixed_x, low_bits);
  const __m256i fraction_y = _mm256_and_si256(fixed_y, low_bits);
  const __m256i x0 = byte_offset(clamp(source_x, last_x));
  const __m256i x1 = byte_offset(clamp(_mm256_add_epi32(source_x, one), last_x));
  const __m256i top = _mm256_mullo_epi32(clamp(source_y, last_y), row_step);
  const __m256i bottom =
      _mm256_mullo_epi32(clamp(_mm256_add_epi32(source_y, one), last_y), row_step);
  // Each pixel's blue, green, red and one byte more (the padding row covers the last).
  __m256i top_left, top_right, bottom_left, bottom_right;
  const __m256i at_edge =
      _mm256_or_si256(_mm256_cmpgt_epi32(zero, source_x),
                      _mm256_cmpgt_epi32(source_x, _mm256_sub_epi32(last_x, one)));
  if (_mm256_testz_si256(at_edge, at_edge)) {
    // No column clamped: each pixel's right neighbour follows it, so one 8-byte load holds both,
    // eight scalar loads a row where the gathers loaded sixteen values (and gathers are slow on
    // some CPUs: 2.0 against 2.5 ms for an 8-copy warp of 320x240 here); the pairs split into
    // left and right in the pixels' order. The 8 bytes stay within the source: a BGRA pixel
    // before the last column ends 8 bytes before the row's end, a BGR one 2 bytes after it,
    // within the next row or the padding row.
    const __m256i split =
        pixel_bytes == 4 ? _mm256_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 0,
                                            1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
                         : _mm256_setr_epi8(0, 1, 2, -1, 3, 4, 5, -1, 8, 9, 10, -1, 11, 12, 13, -1,
                                            0, 1, 2, -1, 3, 4, 5, -1, 8, 9, 10, -1, 11, 12, 13, -1);
    const auto pairs = [&](__m256i row_offset, __m256i& left, __m256i& right) {
      alignas(32) std::int32_t at[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(at), _mm256_add_epi32(row_offset, x0));
      const auto load = [&](int i) {
        long long value;
        std::memcpy(&value, row.source + at[i], sizeof(value));
        return value;
      };
      const __m256i first =
          _mm256_shuffle_epi8(_mm256_setr_epi64x(load(0), load(1), load(2), load(3)), split);
      const __m256i second =
          _mm256_shuffle_epi8(_mm256_setr_epi64x(load(4), load(5), load(6), load(7)), split);
      left = _mm256_permute4x64_epi64(
          _mm256_castps_si256(
              _mm256_shuffle_ps(_mm256_castsi256_ps(first), _mm256_castsi256_ps(second), 0x88)),
          0xd8);
      right = _mm256_permute4x64_epi64(
          _mm256_castps_si256(
              _mm256_shuffle_ps(_mm256_castsi256_ps(first), _mm256_castsi256_ps(second), 0xdd)),
          0xd8);
    };
    pairs(top, top_left, top_right);
    pairs(bottom, bottom_left, bottom_right);
  } else {
    top_left = _mm256_i32gather_epi32(base, _mm256_add_epi32(top, x0), 1);
    top_right = _mm256_i32gather_epi32(base, _mm256_add_epi32(top, x1), 1);
    bottom_left = _mm256_i32gather_epi32(base, _mm256_add_epi32(bottom, x0), 1);
    bottom_right = _mm256_i32gather_epi32(base, _mm256_add_epi32(bottom, x1), 1);
  }
  const __m256i right_weight = fraction_x;
  const __m256i left_weight = _mm256_sub_epi32(steps, fraction_x);
  // Across: left x (32 - fx) + right x fx, at most 255 x 32, in int16 lanes.
  const auto across = [&](__m256i left, __m256i right, bool high) {
    const __m256i left16 =
        high ? _mm256_unpackhi_epi8(left, zero) : _mm256_unpacklo_epi8(left, zero);
    const __m256i right16 =
        high ? _mm256_unpackhi_epi8(right, zero) : _mm256_unpacklo_epi8(right, zero);
    const __m256i left_w = high ? spread_high(left_weight) : spread_low(left_weight);
    const __m256i right_w = high ? spread_high(right_weight) : spread_low(right_weight);
    return _mm256_add_epi16(_mm256_mullo_epi16(left16, left_w),
                            _mm256_mullo_epi16(right16, right_w));
  };
  const __m256i top_low = across(top_left, top_right, false);  // pixels 0 1 | 4 5
  const __m256i top_high = across(top_left, top_right, true);  // pixels 2 3 | 6 7
  const __m256i bottom_low = across(bottom_left, bottom_right, false);
  const __m256i bottom_high = across(bottom_left, bottom_right, true);
  // Down: top x (32 - fy) + bottom x fy by pmaddwd on (top, bottom) pairs; the weight pair of
  // each pixel as one int32.
  const __m256i down_weights =
      _mm256_or_si256(_mm256_sub_epi32(steps, fraction_y), _mm256_slli_epi32(fraction_y, 16));
  const auto down = [&](__m256i pairs, int pixel_in_lane) {
    __m256i weights;
    switch (pixel_in_lane) {
      case 0: weights = _mm256_shuffle_epi32(down_weights, 0x00); break;
      case 1: weights = _mm256_shuffle_epi32(down_weights, 0x55); break;
      case 2: weights = _mm256_shuffle_epi32(down_weights, 0xaa); break;
      default: weights = _mm256_shuffle_epi32(down_weights, 0xff); break;
    }
    return _mm256_srai_epi32(_mm256_add_epi32(_mm256_madd_epi16(pairs, weights), half),
                             2 * kRemapBits);
  };
  const __m256i p0_p4 = down(_mm256_unpacklo_epi16(top_low, bottom_low), 0);
  const __m256i p1_p5 = down(_mm256_unpackhi_epi16(top_low, bottom_low), 1);
  const __m256i p2_p6 = down(_mm256_unpacklo_epi16(top_high, bottom_high), 2);
  const __m256i p3_p7 = down(_mm256_unpackhi_epi16(top_high, bottom_high), 3);
  if (out_bgr != nullptr) {
    // Each lane's four pixels as bytes (B, G, R, unused), in column order; then the unused bytes
    // dropped as bgrFromBgra drops alpha.
    const __m256i bytes =
        _mm256_packus_epi16(_mm256_packs_epi32(p0_p4, p1_p5), _mm256_packs_epi32(p2_p6, p3_p7));
    const __m256i compact =
        _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1, 0, 1, 2, 4, 5, 6,
                         8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out_bgr + 3 * col),
                        _mm256_permutevar8x32_epi32(_mm256_shuffle_epi8(bytes, compact),
                                                    _mm256_setr_epi32(0, 1, 2, 4, 5, 6, 3, 7)));
    return;
  }
  const auto add = [&](int offset, __m256i value) {
    auto* const at = reinterpret_cast<__m256i*>(row.sum + 4 * col + offset);
    _mm256_storeu_si256(at, _mm256_add_epi32(_mm256_loadu_si256(at), value));
  };
  add(0, _mm256_permute2x128_si256(p0_p4, p1_p5, 0x20));
  add(8, _mm256_permute2x128_si256(p2_p6, p3_p7, 0x20));
  add(16, _mm256_permute2x128_si256(p0_p4, p1_p5, 0x31));
  add(24, _mm256_permute2x128_si256(p2_p6, p3_p7, 0x31));
}

void warpRowAvx2(const RowWarp& row) {
  const __m256 position_steps = _mm256_set1_ps(static_cast<float>(kRemapSteps));
  const __m256 turn = _mm256_set1_ps(row.turn);
  const __m256 half_square = _mm256_set1_ps(row.half_square);
  const __m256 row8 = _mm256_set1_ps(row.row);
  const __m256 eight = _mm256_set1_ps(8.0f);
  __m256 col8 = _mm256_setr_ps(0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f);
  int col = 0;
  for (; col + 8 <= row.width; col += 8, col8 = _mm256_add_ps(col8, eight)) {
    // As fixedPositions, eight at a time.
    const __m256 x =
        _mm256_add_ps(_mm256_add_ps(col8, _mm256_mul_ps(turn, _mm256_loadu_ps(row.first_x + col))),
                      _mm256_mul_ps(half_square, _mm256_loadu_ps(row.second_x + col)));
    const __m256 y =
        _mm256_add_ps(_mm256_add_ps(row8, _mm256_mul_ps(turn, _mm256_loadu_ps(row.first_y + col))),
                      _mm256_mul_ps(half_square, _mm256_loadu_ps(row.second_y + col)));
    interpolateEightAvx2(row, col, _mm256_cvtps_epi32(_mm256_mul_ps(x, position_steps)),
                         _mm256_cvtps_epi32(_mm256_mul_ps(y, position_steps)));
  }
  fixedPositions(row, col);
  warpColumns(row, col);
}

// A row at the positions already in fixed_x, fixed_y.
// A row at the positions already in fixed_x, fixed_y, as BGR bytes into `out`: eight columns at a
// time stored directly while a 32-byte store stays within the row, the rest through the row's
// sums (what packRow gives of one copy is the interpolated pixel itself).
void remapRowAvx2(const RowWarp& row, std::uint8_t* out) {
  constexpr int kStoreColumns = 11;  // 3 x 11 bytes cover a 32-byte store
  int col = 0;
  for (; col + kStoreColumns <= row.width; col += 8) {
    interpolateEightAvx2(
        row, col, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row.fixed_x + col)),
        _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row.fixed_y + col)), out);
  }
  std::fill(row.sum + 4 * col, row.sum + 4 * row.width, 0);
  warpColumns(row, col);
  for (; col < row.width; ++col) {
    for (int channel = 0; channel < 3; ++channel) {
      out[3 * col + channel] = static_cast<std::uint8_t>(row.sum[4 * col + channel]);
    }
  }
}

// A row's sums (four int32 per column, the fourth unused) as BGR bytes: each sum times `scale`,
// a float product rounded to nearest (ties to even) and saturated, which is what the mean's table
// holds (convertTo's rounding) and, at scale 1, the sum itself. Four columns at a time while a
// 16-byte store stays within the row, the rest one at a time.
void packRowAvx2(const std::int32_t* sum, std::uint8_t* out, int width, float scale) {
  const __m128 scale4 = _mm_set1_ps(scale);
  const __m128i compact = _mm_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
  const auto scaled = [&](int col) {
    const __m128i value = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sum + 4 * col));
    return _mm_cvtps_epi32(_mm_mul_ps(_mm_cvtepi32_ps(value), scale4));
  };
  int col = 0;
  for (; col + 6 <= width; col += 4) {
    const __m128i first = _mm_packs_epi32(scaled(col), scaled(col + 1));
    const __m128i second = _mm_packs_epi32(scaled(col + 2), scaled(col + 3));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 3 * col),
                     _mm_shuffle_epi8(_mm_packus_epi16(first, second), compact));
  }
  for (; col < width; ++col) {
    for (int channel = 0; channel < 3; ++channel) {
      out[3 * col + channel] =
          cv::saturate_cast<std::uint8_t>(static_cast<float>(sum[4 * col + channel]) * scale);
    }
  }
}
#pragma GCC diagnostic pop
#pragma GCC pop_options

// `pixels` BGRA pixels to BGR: eight at a time while a 32-byte store stays within the output, the
// rest one at a time.
__attribute__((target("avx2"))) void dropAlphaAvx2(const std::uint8_t* bgra, std::uint8_t* bgr,
                                                   std::size_t pixels) {
  // Within each 128-bit lane: four pixels' first three bytes to the lane's first twelve; then the
  // two lanes' twelve bytes side by side.
  const __m256i compact = _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1,
                                           0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
  const __m256i join = _mm256_setr_epi32(0, 1, 2, 4, 5, 6, 3, 7);
  constexpr std::size_t kStorePixels = 11;  // 3 x 11 bytes cover a 32-byte store
  std::size_t i = 0;
  for (; i + kStorePixels <= pixels; i += 8) {
    const __m256i four_bytes = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bgra + 4 * i));
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(bgr + 3 * i),
        _mm256_permutevar8x32_epi32(_mm256_shuffle_epi8(four_bytes, compact), join));
  }
  for (; i < pixels; ++i) {
    bgr[3 * i] = bgra[4 * i];
    bgr[3 * i + 1] = bgra[4 * i + 1];
    bgr[3 * i + 2] = bgra[4 * i + 2];
  }
}

// The warp of rows of `source` (`pixel_bytes` 3: BGR with a row to spare, 4: BGRA) into `sum`;
// the caller sets the positions (and TurnWarp the row's fit).
RowWarp rowWarpOf(const std::uint8_t* source, int source_step, int source_pixel_bytes, int width,
                  int height, std::int32_t* sum) {
  RowWarp warp{};
  warp.width = width;
  warp.height = height;
  warp.source = source;
  warp.source_step = source_step;
  warp.source_pixel_bytes = source_pixel_bytes;
  warp.sum = sum;
  return warp;
}

// A row's sums as BGR bytes: the mean of `samples` (mean_table) or, of one, the sum itself;
// packRowAvx2 with `avx2` (the same bytes).
void packRow(const std::int32_t* sum, std::uint8_t* out, int width, int samples,
             const std::uint8_t* mean_table, float mean_scale, bool avx2) {
  if (avx2) {
    packRowAvx2(sum, out, width, mean_scale);
    return;
  }
  for (int col = 0; col < width; ++col) {
    for (int channel = 0; channel < 3; ++channel) {
      const std::int32_t value = sum[4 * col + channel];
      out[3 * col + channel] = samples == 1 ? static_cast<std::uint8_t>(value) : mean_table[value];
    }
  }
}

}  // namespace

void TurnWarp::sampleMaps(const std::vector<double>& turn_rad, int sample, cv::Mat& map_x,
                          cv::Mat& map_y) const {
  map_x.create(height_px_, width_px_, CV_32F);
  map_y.create(height_px_, width_px_, CV_32F);
  for (int row = 0; row < height_px_; ++row) {
    const auto turn =
        static_cast<float>(turn_rad.at(static_cast<std::size_t>(sample * height_px_ + row)));
    const float half_square = 0.5f * turn * turn;
    const auto row_f = static_cast<float>(row);
    for (int col = 0; col < width_px_; ++col) {
      map_x.at<float>(row, col) =
          turnedSource(static_cast<float>(col), turn, half_square, first_x_.at<float>(row, col),
                       second_x_.at<float>(row, col));
      map_y.at<float>(row, col) = turnedSource(
          row_f, turn, half_square, first_y_.at<float>(row, col), second_y_.at<float>(row, col));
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
  const int width = width_px_;
  const int height = height_px_;
  // convertTo's rounding of the float sum times its scale, which it takes as a float.
  const auto mean_scale = static_cast<float>(1.0 / samples);
  if (samples > 1 && mean_table_samples_ != samples) {
    mean_table_.resize(static_cast<std::size_t>(255 * samples + 1));
    for (int sum = 0; sum <= 255 * samples; ++sum) {
      mean_table_[static_cast<std::size_t>(sum)] =
          cv::saturate_cast<std::uint8_t>(static_cast<float>(sum) * mean_scale);
    }
    mean_table_samples_ = samples;
  }
  // The warp reads the image as rendered while it writes the result over it.
  padded_.create(height + 1, width, CV_8UC3);
  cv::Mat rendered = padded_.rowRange(0, height);
  image_bgr.copyTo(rendered);
  fixed_x_.resize(static_cast<std::size_t>(width));
  fixed_y_.resize(static_cast<std::size_t>(width));
  row_sum_.resize(static_cast<std::size_t>(width) * 4);
  RowWarp warp =
      rowWarpOf(padded_.data, static_cast<int>(padded_.step), 3, width, height, row_sum_.data());
  warp.fixed_x = fixed_x_.data();
  warp.fixed_y = fixed_y_.data();
  const bool avx2 = wide_vectors_ && hasAvx2();
  for (int row = 0; row < height; ++row) {
    warp.first_x = first_x_.ptr<float>(row);
    warp.first_y = first_y_.ptr<float>(row);
    warp.second_x = second_x_.ptr<float>(row);
    warp.second_y = second_y_.ptr<float>(row);
    warp.row = static_cast<float>(row);
    std::fill(row_sum_.begin(), row_sum_.end(), 0);
    for (int sample = 0; sample < samples; ++sample) {
      warp.turn = static_cast<float>(turn_rad[static_cast<std::size_t>(sample * height + row)]);
      warp.half_square = 0.5f * warp.turn * warp.turn;
      if (avx2) {
        warpRowAvx2(warp);
      } else {
        fixedPositions(warp, 0);
        warpColumns(warp, 0);
      }
    }
    packRow(row_sum_.data(), image_bgr.ptr<std::uint8_t>(row), width, samples, mean_table_.data(),
            mean_scale, avx2);
  }
}

namespace {

using BlurWeights = std::array<std::uint16_t, GaussianLensBlur::kMaxRadiusPx + 1>;
constexpr int kBlurChannels = 3;

// `count` (kBlock when positive, else `tail`) values of the horizontal pass from `centre` (a row
// with its border): the centre weight times the value plus each other weight times the sum of
// the two values its distance away, exact in 16 bits (the weights sum to 256).
template <int kRadius, int kCount>
[[gnu::always_inline]] inline void blurAcross(std::uint16_t* __restrict out,
                                              const std::uint8_t* __restrict centre,
                                              const BlurWeights& weights, int tail = 0) {
  for (int i = 0; i < (kCount > 0 ? kCount : tail); ++i) {
    auto sum = static_cast<std::uint16_t>(weights[0] * centre[i]);
#pragma GCC unroll 16
    for (int d = 1; d <= kRadius; ++d) {
      sum = static_cast<std::uint16_t>(
          sum + weights[d] * static_cast<std::uint16_t>(centre[i - kBlurChannels * d] +
                                                        centre[i + kBlurChannels * d]));
    }
    out[i] = sum;
  }
}

// The vertical pass over `rows` (rows[-d] .. rows[d], the border's rows repeated) from `offset`,
// exact in 32 bits, rounded once to bytes.
template <int kRadius, int kCount>
[[gnu::always_inline]] inline void blurDown(std::uint8_t* __restrict out,
                                            const std::uint16_t* const* rows,
                                            const BlurWeights& weights, int offset, int tail = 0) {
  for (int i = 0; i < (kCount > 0 ? kCount : tail); ++i) {
    std::uint32_t sum = std::uint32_t{weights[0]} * rows[0][offset + i] + (1U << 15);
#pragma GCC unroll 16
    for (int d = 1; d <= kRadius; ++d) {
      sum += std::uint32_t{weights[d]} *
             (std::uint32_t{rows[-d][offset + i]} + std::uint32_t{rows[d][offset + i]});
    }
    out[i] = static_cast<std::uint8_t>(sum >> 16);
  }
}

// Whole rows of `count` values, in fixed-length blocks (which the compiler vectorises) and a tail.
template <int kRadius>
[[gnu::always_inline]] inline void blurRowAcross(std::uint16_t* out, const std::uint8_t* centre,
                                                 const BlurWeights& weights, int count) {
  int i = 0;
  for (; i + static_cast<int>(kBlock) <= count; i += static_cast<int>(kBlock)) {
    blurAcross<kRadius, static_cast<int>(kBlock)>(out + i, centre + i, weights);
  }
  blurAcross<kRadius, 0>(out + i, centre + i, weights, count - i);
}

template <int kRadius>
[[gnu::always_inline]] inline void blurRowDown(std::uint8_t* out, const std::uint16_t* const* rows,
                                               const BlurWeights& weights, int count) {
  int i = 0;
  for (; i + static_cast<int>(kBlock) <= count; i += static_cast<int>(kBlock)) {
    blurDown<kRadius, static_cast<int>(kBlock)>(out + i, rows, weights, i);
  }
  blurDown<kRadius, 0>(out + i, rows, weights, i, count - i);
}

template <int kRadius>
void blurRowAcrossPlain(std::uint16_t* out, const std::uint8_t* centre, const BlurWeights& weights,
                        int count) {
  blurRowAcross<kRadius>(out, centre, weights, count);
}
template <int kRadius>
void blurRowDownPlain(std::uint8_t* out, const std::uint16_t* const* rows,
                      const BlurWeights& weights, int count) {
  blurRowDown<kRadius>(out, rows, weights, count);
}
#pragma GCC push_options
#pragma GCC target("avx2")
template <int kRadius>
void blurRowAcrossAvx2(std::uint16_t* out, const std::uint8_t* centre, const BlurWeights& weights,
                       int count) {
  blurRowAcross<kRadius>(out, centre, weights, count);
}
template <int kRadius>
void blurRowDownAvx2(std::uint8_t* out, const std::uint16_t* const* rows,
                     const BlurWeights& weights, int count) {
  // Sixteen values at a time by pmaddwd, two products and their sum per 32-bit lane: the values
  // (at most 255 x 256) less 2^15 fit in int16, and the weights (at most 256) do. The pairs are
  // each distance's two rows (weight w, w) and the centre row with a zero (w0, 0); the sum of
  // the biased products plus 2^15 times the weights' 256 is blurDown's exact sum.
  const __m256i bias = _mm256_set1_epi16(static_cast<short>(0x8000));
  const __m256i unbias_and_round = _mm256_set1_epi32((1 << 15) * 256 + (1 << 15));
  const __m256i zero = _mm256_setzero_si256();
  __m256i pair_weights[kRadius + 1];
  pair_weights[0] = _mm256_set1_epi32(weights[0]);
  for (int d = 1; d <= kRadius; ++d) {
    pair_weights[d] = _mm256_set1_epi32(weights[static_cast<std::size_t>(d)] * 0x10001);
  }
  const auto biased = [&](const std::uint16_t* at) {
    return _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(at)), bias);
  };
  int i = 0;
  for (; i + 16 <= count; i += 16) {
    const __m256i centre = biased(rows[0] + i);
    // Values 0-3 and 8-11 in `low`, 4-7 and 12-15 in `high` (the unpacks work within lanes).
    __m256i low = _mm256_madd_epi16(_mm256_unpacklo_epi16(centre, zero), pair_weights[0]);
    __m256i high = _mm256_madd_epi16(_mm256_unpackhi_epi16(centre, zero), pair_weights[0]);
#pragma GCC unroll 16
    for (int d = 1; d <= kRadius; ++d) {
      const __m256i before = biased(rows[-d] + i);
      const __m256i after = biased(rows[d] + i);
      low = _mm256_add_epi32(
          low, _mm256_madd_epi16(_mm256_unpacklo_epi16(before, after), pair_weights[d]));
      high = _mm256_add_epi32(
          high, _mm256_madd_epi16(_mm256_unpackhi_epi16(before, after), pair_weights[d]));
    }
    low = _mm256_srli_epi32(_mm256_add_epi32(low, unbias_and_round), 16);
    high = _mm256_srli_epi32(_mm256_add_epi32(high, unbias_and_round), 16);
    // Back in order within each lane (0-7 | 8-15), as bytes in the lanes' first eight.
    const __m256i words = _mm256_packus_epi32(low, high);
    const __m256i bytes = _mm256_permute4x64_epi64(_mm256_packus_epi16(words, words), 0x08);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), _mm256_castsi256_si128(bytes));
  }
  blurDown<kRadius, 0>(out + i, rows, weights, i, count - i);
}
#pragma GCC pop_options

using BlurAcrossRow = void (*)(std::uint16_t*, const std::uint8_t*, const BlurWeights&, int);
using BlurDownRow = void (*)(std::uint8_t*, const std::uint16_t* const*, const BlurWeights&, int);

// The row functions of each radius (1 .. kMaxRadiusPx), plain and AVX2.
template <int... kRadii>
constexpr std::array<std::array<BlurAcrossRow, sizeof...(kRadii)>, 2> acrossRows(
    std::integer_sequence<int, kRadii...>) {
  return {{{blurRowAcrossPlain<kRadii + 1>...}, {blurRowAcrossAvx2<kRadii + 1>...}}};
}
template <int... kRadii>
constexpr std::array<std::array<BlurDownRow, sizeof...(kRadii)>, 2> downRows(
    std::integer_sequence<int, kRadii...>) {
  return {{{blurRowDownPlain<kRadii + 1>...}, {blurRowDownAvx2<kRadii + 1>...}}};
}
constexpr auto kBlurAcrossRows =
    acrossRows(std::make_integer_sequence<int, GaussianLensBlur::kMaxRadiusPx>{});
constexpr auto kBlurDownRows =
    downRows(std::make_integer_sequence<int, GaussianLensBlur::kMaxRadiusPx>{});

// The kernel size for a sigma: +-3 sigma, odd.
int blurKernelSize(double sigma_px) { return 2 * static_cast<int>(std::ceil(3.0 * sigma_px)) + 1; }

}  // namespace

void GaussianLensBlur::readKernel(double sigma_px) {
  const int size = blurKernelSize(sigma_px);
  if (size / 2 > kMaxRadiusPx) {
    throw std::invalid_argument("GaussianLensBlur: sigma too large for the widest kernel");
  }
  // A row with room for the kernel on both sides of an impulse of 255 (the second size of 1 keeps
  // the vertical kernel at exactly 256).
  cv::Mat impulse = cv::Mat::zeros(1, 2 * size + 1, CV_8UC1);
  impulse.at<std::uint8_t>(0, size) = 255;
  cv::Mat response;
  cv::GaussianBlur(impulse, response, cv::Size(size, 1), sigma_px, sigma_px, cv::BORDER_REPLICATE);
  // (255 w + 128) >> 8 is w for w <= 128.
  weights_.fill(0);
  int others = 0;
  radius_px_ = size / 2;
  for (int d = 1; d <= radius_px_; ++d) {
    weights_[static_cast<std::size_t>(d)] = response.at<std::uint8_t>(0, size + d);
    others += 2 * weights_[static_cast<std::size_t>(d)];
  }
  weights_[0] = static_cast<std::uint16_t>(256 - others);
  kernel_sigma_px_ = sigma_px;
}

void GaussianLensBlur::apply(cv::Mat& image_bgr, double sigma_px) {
  if (sigma_px <= 0.0) {
    return;
  }
  if (image_bgr.type() != CV_8UC3 || !image_bgr.isContinuous()) {
    throw std::invalid_argument("GaussianLensBlur needs a continuous 8-bit BGR image");
  }
  if (sigma_px != kernel_sigma_px_) {
    readKernel(sigma_px);
  }
  const int width = image_bgr.cols;
  const int height = image_bgr.rows;
  const int count = width * kBlurChannels;
  const int radius = radius_px_;
  const std::size_t wide = wide_vectors_ && hasAvx2() ? 1 : 0;
  const BlurAcrossRow across = kBlurAcrossRows[wide][static_cast<std::size_t>(radius - 1)];
  const BlurDownRow down = kBlurDownRows[wide][static_cast<std::size_t>(radius - 1)];
  padded_row_.resize(static_cast<std::size_t>(width + 2 * radius) * kBlurChannels);
  rows_.resize(static_cast<std::size_t>(height) * count);
  std::uint8_t* const centre = padded_row_.data() + radius * kBlurChannels;
  for (int row = 0; row < height; ++row) {
    const std::uint8_t* const source = image_bgr.ptr<std::uint8_t>(row);
    std::copy(source, source + count, centre);
    for (int d = 1; d <= radius; ++d) {
      std::copy(source, source + kBlurChannels, centre - d * kBlurChannels);
      std::copy(source + count - kBlurChannels, source + count,
                centre + count + (d - 1) * kBlurChannels);
    }
    across(rows_.data() + static_cast<std::size_t>(row) * count, centre, weights_, count);
  }
  std::array<const std::uint16_t*, 2 * kMaxRadiusPx + 1> window{};
  for (int row = 0; row < height; ++row) {
    for (int d = -radius; d <= radius; ++d) {
      window[static_cast<std::size_t>(kMaxRadiusPx + d)] =
          rows_.data() + static_cast<std::size_t>(std::clamp(row + d, 0, height - 1)) * count;
    }
    down(image_bgr.ptr<std::uint8_t>(row), window.data() + kMaxRadiusPx, weights_, count);
  }
}

void bgrFromBgra(const cv::Mat& source_bgra, cv::Mat& image_bgr, bool wide_vectors) {
  if (source_bgra.type() != CV_8UC4 || !source_bgra.isContinuous()) {
    throw std::invalid_argument("bgrFromBgra needs a continuous 8-bit BGRA image");
  }
  if (!(wide_vectors && hasAvx2())) {
    cv::cvtColor(source_bgra, image_bgr, cv::COLOR_BGRA2BGR);
    return;
  }
  image_bgr.create(source_bgra.size(), CV_8UC3);
  dropAlphaAvx2(source_bgra.data, image_bgr.data, source_bgra.total());
}

FixedRemap::FixedRemap(const cv::Mat& map_x, const cv::Mat& map_y)
    : width_px_(map_x.cols), height_px_(map_x.rows) {
  if (map_x.type() != CV_32FC1 || map_y.type() != CV_32FC1 || map_x.size() != map_y.size()) {
    throw std::invalid_argument("FixedRemap: the maps must be two CV_32FC1 of one size");
  }
  const std::size_t count = map_x.total();
  fixed_x_.resize(count);
  fixed_y_.resize(count);
  for (int row = 0; row < height_px_; ++row) {
    for (int col = 0; col < width_px_; ++col) {
      // As cv::remap and cv::convertMaps: the float product, rounded by the current (nearest,
      // ties to even) mode; its integer part, an arithmetic shift (floor), and its saturation to
      // int16 are moot once clamped to the image.
      const std::size_t at = static_cast<std::size_t>(row) * width_px_ + col;
      fixed_x_[at] = static_cast<std::int32_t>(
          std::lrint(map_x.at<float>(row, col) * static_cast<float>(kRemapSteps)));
      fixed_y_[at] = static_cast<std::int32_t>(
          std::lrint(map_y.at<float>(row, col) * static_cast<float>(kRemapSteps)));
    }
  }
  row_sum_.resize(static_cast<std::size_t>(width_px_) * 4);
}

void FixedRemap::apply(const cv::Mat& source_bgra, cv::Mat& image_bgr) {
  if (source_bgra.type() != CV_8UC4 || source_bgra.cols != width_px_ ||
      source_bgra.rows != height_px_) {
    throw std::invalid_argument("FixedRemap: the source is not 8-bit BGRA of the maps' size");
  }
  image_bgr.create(height_px_, width_px_, CV_8UC3);
  RowWarp remap = rowWarpOf(source_bgra.data, static_cast<int>(source_bgra.step), 4, width_px_,
                            height_px_, row_sum_.data());
  const bool avx2 = wide_vectors_ && hasAvx2();
  for (int row = 0; row < height_px_; ++row) {
    remap.fixed_x = fixed_x_.data() + static_cast<std::size_t>(row) * width_px_;
    remap.fixed_y = fixed_y_.data() + static_cast<std::size_t>(row) * width_px_;
    if (avx2) {
      remapRowAvx2(remap, image_bgr.ptr<std::uint8_t>(row));
      continue;
    }
    std::fill(row_sum_.begin(), row_sum_.end(), 0);
    warpColumns(remap, 0);
    packRow(row_sum_.data(), image_bgr.ptr<std::uint8_t>(row), width_px_, 1, nullptr, 1.0f, false);
  }
}

}  // namespace speedy::render
