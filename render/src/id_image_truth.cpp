#include "id_image_truth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <immintrin.h>

#include "image_effects.hpp"
#include "scene_mesh.hpp"
#include "speedy/robot/vision_conventions.hpp"

namespace speedy::render {

namespace {

constexpr auto kGreenId = static_cast<std::uint8_t>(ObjectId::kGreenTape);
constexpr auto kYellowId = static_cast<std::uint8_t>(ObjectId::kYellowTape);
constexpr auto kDistractorId = static_cast<std::uint8_t>(ObjectId::kDistractor);

struct Counts {
  std::int64_t green = 0;
  std::int64_t green_sum_x = 0;
  std::int64_t green_sum_y = 0;
  double green_area_mm2_seen = 0.0;
  std::int64_t yellow = 0;
  std::int64_t yellow_sum_x = 0;
  std::int64_t distractor = 0;
};

// Columns [begin, end) of one row, pixel by pixel; returns the row's green pixels.
std::int64_t countColumns(const std::uint8_t* row_ids, int pixel_bytes, const double* row_area_mm2,
                          bool in_band, int begin, int end, Counts& counts) {
  std::int64_t row_green = 0;
  for (int col = begin; col < end; ++col) {
    const std::uint8_t id = row_ids[static_cast<std::size_t>(col) * pixel_bytes];
    if (id == kGreenId) {
      ++row_green;
      counts.green_sum_x += col;
      counts.green_area_mm2_seen += row_area_mm2[col];
    } else if (id == kYellowId) {
      if (in_band) {
        ++counts.yellow;
        counts.yellow_sum_x += col;
      }
    } else if (id == kDistractorId) {
      ++counts.distractor;
    }
  }
  return row_green;
}

// One row with AVX2: each vector of pixels (32 ids, or 8 BGRA pixels) that shows none of the
// counted ids is skipped, the others and the tail go through countColumns in column order.
__attribute__((target("avx2"))) std::int64_t countRowAvx2(const std::uint8_t* row_ids,
                                                          int pixel_bytes,
                                                          const double* row_area_mm2, bool in_band,
                                                          int width, Counts& counts) {
  const int per_vector = pixel_bytes == 4 ? 8 : 32;
  // In BGRA the id is byte 2 of each pixel: the vectors are loaded from the pixel's first byte
  // (so that none reads past the row) and the id taken out of each 32-bit lane.
  const std::uint8_t* const first_byte = row_ids - (pixel_bytes == 4 ? 2 : 0);
  const __m256i green = pixel_bytes == 4 ? _mm256_set1_epi32(kGreenId) : _mm256_set1_epi8(kGreenId);
  const __m256i yellow =
      pixel_bytes == 4 ? _mm256_set1_epi32(kYellowId) : _mm256_set1_epi8(kYellowId);
  const __m256i distractor =
      pixel_bytes == 4 ? _mm256_set1_epi32(kDistractorId) : _mm256_set1_epi8(kDistractorId);
  const __m256i id_byte = _mm256_set1_epi32(0xff);
  std::int64_t row_green = 0;
  int col = 0;
  for (; col + per_vector <= width; col += per_vector) {
    __m256i ids = _mm256_loadu_si256(
        reinterpret_cast<const __m256i*>(first_byte + static_cast<std::size_t>(col) * pixel_bytes));
    __m256i counted;
    if (pixel_bytes == 4) {
      ids = _mm256_and_si256(_mm256_srli_epi32(ids, 16), id_byte);
      counted =
          _mm256_or_si256(_mm256_cmpeq_epi32(ids, green), _mm256_cmpeq_epi32(ids, distractor));
      if (in_band) counted = _mm256_or_si256(counted, _mm256_cmpeq_epi32(ids, yellow));
    } else {
      counted = _mm256_or_si256(_mm256_cmpeq_epi8(ids, green), _mm256_cmpeq_epi8(ids, distractor));
      if (in_band) counted = _mm256_or_si256(counted, _mm256_cmpeq_epi8(ids, yellow));
    }
    if (_mm256_testz_si256(counted, counted)) continue;
    row_green +=
        countColumns(row_ids, pixel_bytes, row_area_mm2, in_band, col, col + per_vector, counts);
  }
  return row_green + countColumns(row_ids, pixel_bytes, row_area_mm2, in_band, col, width, counts);
}

}  // namespace

GroundTruth truthFromIdImage(const IdImage& image, const cv::Mat& pixel_area_mm2,
                             double green_area_mm2, bool wide_vectors) {
  if (image.pixel_bytes != 1 && image.pixel_bytes != 4) {
    throw std::invalid_argument("truthFromIdImage: pixel_bytes must be 1 or 4");
  }
  if (pixel_area_mm2.type() != CV_64FC1 || pixel_area_mm2.rows != image.height_px ||
      pixel_area_mm2.cols != image.width_px) {
    throw std::invalid_argument(
        "truthFromIdImage: the area image is not CV_64FC1 of the ids' size");
  }
  const int band_begin = std::max(0, image.height_px - robot::kBottomBandRows);
  const bool avx2 = wide_vectors && hasAvx2();
  Counts counts;
  for (int row = 0; row < image.height_px; ++row) {
    const std::uint8_t* row_ids = image.ids + static_cast<std::size_t>(row) * image.row_step_bytes;
    const double* row_area_mm2 = pixel_area_mm2.ptr<double>(row);
    const bool in_band = row >= band_begin;
    const std::int64_t row_green = avx2 ? countRowAvx2(row_ids, image.pixel_bytes, row_area_mm2,
                                                       in_band, image.width_px, counts)
                                        : countColumns(row_ids, image.pixel_bytes, row_area_mm2,
                                                       in_band, 0, image.width_px, counts);
    counts.green += row_green;
    counts.green_sum_y += row_green * row;
  }
  GroundTruth truth;
  if (counts.green > 0) {
    truth.green.x =
        static_cast<int>(std::lround(static_cast<double>(counts.green_sum_x) / counts.green));
    truth.green.y =
        static_cast<int>(std::lround(static_cast<double>(counts.green_sum_y) / counts.green));
    truth.green.pixels = static_cast<int>(counts.green);
    truth.green.visible_fraction =
        green_area_mm2 > 0.0 ? std::min(1.0, counts.green_area_mm2_seen / green_area_mm2) : 0.0;
  }
  if (counts.yellow > 0) {
    const double mean_x = static_cast<double>(counts.yellow_sum_x) / counts.yellow;
    truth.yellow.x = robot::yellowUnitsFromPixelX(mean_x, image.width_px);
    truth.yellow.y = robot::kYellowReportedY;
    truth.yellow.pixels = static_cast<int>(counts.yellow);
  }
  truth.distractor_pixels = static_cast<int>(counts.distractor);
  return truth;
}

}  // namespace speedy::render
