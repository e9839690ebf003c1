#include "speedy/controller/vision/colour_pass.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace speedy::controller::vision {
namespace {

// cv::transform's fixed-point path for 8-bit images: coefficients in 1/1024.
constexpr int kTransformBits = 10;
// The colour mask's pass gain (colourMask: a form reaching its margin saturates at 255, one level
// short of it stays 255 - kPassGain or below).
constexpr double kPassGain = 16.0;
// cv::cvtColor's BGR to grey weights for 8-bit images, in 1/2^14.
constexpr int kGreyShift = 14;
constexpr int kGreyWeightB = 1868, kGreyWeightG = 9617, kGreyWeightR = 4899;
constexpr int kPassingGrey = 255;  // cv::threshold above 254

// A pixel passes when the grey of its three saturated forms f0, f1, f2 (as blue, green, red) is 255:
// 1868 (255 - f0) + 9617 (255 - f1) + 4899 (255 - f2) <= 8192 (the grey conversion's rounding).
// With those weights that is f1 = 255 and either f2 = 255 and f0 >= 251 or f2 = 254 and f0 >= 254;
// and f >= t exactly when the form, in 1/1024 levels, reaches 1024 t - 512 (its rounding).
static_assert(kGreyWeightB + kGreyWeightG + kGreyWeightR == 1 << kGreyShift);
static_assert(kGreyWeightG > 1 << (kGreyShift - 1) && 2 * kGreyWeightR > 1 << (kGreyShift - 1) &&
              kGreyWeightR + 1 * kGreyWeightB <= 1 << (kGreyShift - 1) &&
              kGreyWeightR + 2 * kGreyWeightB > 1 << (kGreyShift - 1) &&
              4 * kGreyWeightB <= 1 << (kGreyShift - 1) &&
              5 * kGreyWeightB > 1 << (kGreyShift - 1));
constexpr std::int32_t formReaches(int level) {
  return (level << kTransformBits) - (1 << (kTransformBits - 1));
}
constexpr std::int32_t kReaches255 = formReaches(255);
constexpr std::int32_t kReaches254 = formReaches(254);
constexpr std::int32_t kReaches251 = formReaches(251);

// Bounding box of the passing pixels, grown row by row.
struct BoxGrower {
  int x_min = 1 << 30, x_max = -1, y_min = -1, y_max = -1;
  void addRow(int y, int first, int last) {
    if (first > last) return;
    if (y_min < 0) y_min = y;
    y_max = y;
    x_min = std::min(x_min, first);
    x_max = std::max(x_max, last);
  }
  cv::Rect box() const {
    if (y_min < 0) return {};
    return {x_min, y_min, x_max - x_min + 1, y_max - y_min + 1};
  }
};

// The forms' thresholds with the bias moved over: form k passes level t when
// coefficients[k] . (b, g, r) >= formReaches(t) - bias[k].
struct RowTests {
  std::array<std::array<std::int32_t, 3>, 3> c{};
  std::int32_t form1_255 = 0, form2_255 = 0, form2_254 = 0, form0_251 = 0, form0_254 = 0;
  explicit RowTests(const FixedPointTests& tests) : c(tests.coefficients) {
    form1_255 = kReaches255 - tests.bias[1];
    form2_255 = kReaches255 - tests.bias[2];
    form2_254 = kReaches254 - tests.bias[2];
    form0_251 = kReaches251 - tests.bias[0];
    form0_254 = kReaches254 - tests.bias[0];
  }
  std::int32_t form(int k, int b, int g, int r) const {
    return c[k][0] * b + c[k][1] * g + c[k][2] * r;
  }
  bool passes(int b, int g, int r) const {
    if (form(1, b, g, r) < form1_255) return false;
    const std::int32_t f2 = form(2, b, g, r);
    if (f2 < form2_254) return false;
    const std::int32_t f0 = form(0, b, g, r);
    return f2 >= form2_255 ? f0 >= form0_251 : f0 >= form0_254;
  }
};

#if defined(__SSE2__)
bool hasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

// Two 16-bit coefficients in one 32-bit lane, `low` first: a multiply-add's pair.
std::int32_t pairedCoefficients(std::int32_t low, std::int32_t high) {
  return static_cast<std::int32_t>((static_cast<std::uint32_t>(high) << 16) |
                                   (static_cast<std::uint32_t>(low) & 0xffffu));
}

// testRow's vector loop on sixteen pixels at a time with AVX2, from column `x` while sixteen
// remain: the same forms and comparisons, each 128-bit lane on eight of the pixels. Returns the
// column it stopped at; widens [first, last] to the passing columns.
__attribute__((target("avx2"))) int testRowAvx2(const RowTests& tests, const std::uint8_t* b,
                                                const std::uint8_t* g, const std::uint8_t* r, int x,
                                                int width, std::uint8_t* mask, int& first,
                                                int& last) {
  const __m256i bg0 = _mm256_set1_epi32(pairedCoefficients(tests.c[0][0], tests.c[0][1]));
  const __m256i bg1 = _mm256_set1_epi32(pairedCoefficients(tests.c[1][0], tests.c[1][1]));
  const __m256i bg2 = _mm256_set1_epi32(pairedCoefficients(tests.c[2][0], tests.c[2][1]));
  const __m256i r0 = _mm256_set1_epi32(tests.c[0][2]), r1 = _mm256_set1_epi32(tests.c[1][2]),
                r2 = _mm256_set1_epi32(tests.c[2][2]);
  const __m256i t1_255 = _mm256_set1_epi32(tests.form1_255 - 1);
  const __m256i t2_255 = _mm256_set1_epi32(tests.form2_255 - 1);
  const __m256i t2_254 = _mm256_set1_epi32(tests.form2_254 - 1);
  const __m256i t0_251 = _mm256_set1_epi32(tests.form0_251 - 1);
  const __m256i t0_254 = _mm256_set1_epi32(tests.form0_254 - 1);
  // (No lambdas here: GCC would compile them without the function's AVX2 target.)
  const __m256i zero = _mm256_setzero_si256();
  for (; x + 16 <= width; x += 16) {
    const __m256i vb =
        _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(b + x)));
    const __m256i vg =
        _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(g + x)));
    const __m256i vr =
        _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r + x)));
    // Lane by lane: pixels 0-3 and 8-11 in `low`, 4-7 and 12-15 in `high`; the packs put each
    // lane's eight in order, the permutation the two lanes' bytes next to each other.
    __m256i pass[2];
    for (int half = 0; half < 2; ++half) {
      const __m256i bg = half == 0 ? _mm256_unpacklo_epi16(vb, vg) : _mm256_unpackhi_epi16(vb, vg);
      const __m256i red =
          half == 0 ? _mm256_unpacklo_epi16(vr, zero) : _mm256_unpackhi_epi16(vr, zero);
      const __m256i f1 = _mm256_add_epi32(_mm256_madd_epi16(bg, bg1), _mm256_madd_epi16(red, r1));
      const __m256i f2 = _mm256_add_epi32(_mm256_madd_epi16(bg, bg2), _mm256_madd_epi16(red, r2));
      const __m256i f0 = _mm256_add_epi32(_mm256_madd_epi16(bg, bg0), _mm256_madd_epi16(red, r0));
      const __m256i pass2_255 =
          _mm256_and_si256(_mm256_cmpgt_epi32(f2, t2_255), _mm256_cmpgt_epi32(f0, t0_251));
      const __m256i pass2_254 =
          _mm256_and_si256(_mm256_cmpgt_epi32(f2, t2_254), _mm256_cmpgt_epi32(f0, t0_254));
      pass[half] =
          _mm256_and_si256(_mm256_cmpgt_epi32(f1, t1_255), _mm256_or_si256(pass2_255, pass2_254));
    }
    const __m256i low = pass[0], high = pass[1];
    const __m256i packed = _mm256_packs_epi16(_mm256_packs_epi32(low, high), zero);
    const __m128i bytes = _mm256_castsi256_si128(_mm256_permute4x64_epi64(packed, 0b1000));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(mask + x), bytes);
    const int bits = _mm_movemask_epi8(bytes);
    if (bits != 0) {
      first = std::min(first, x + __builtin_ctz(static_cast<unsigned>(bits)));
      last = x + 31 - __builtin_clz(static_cast<unsigned>(bits));
    }
  }
  return x;
}
#endif

// One row of the mask: 255 where the pixel passes. Returns the first and last passing column
// (first > last when none).
std::pair<int, int> testRow(const RowTests& tests, const std::uint8_t* b, const std::uint8_t* g,
                            const std::uint8_t* r, int width, std::uint8_t* mask,
                            VectorWidth vectors) {
  int first = width, last = -1;
  int x = 0;
#if defined(__SSE2__)
  if (vectors != VectorWidth::at_most_128_bits && hasAvx2()) {
    x = testRowAvx2(tests, b, g, r, x, width, mask, first, last);
  }
  // Eight pixels at a time: each form as two 32-bit dot products (blue and green in pairs, red
  // paired with zero), compared with the thresholds.
  const __m128i zero = _mm_setzero_si128();
  const auto pair = [](std::int32_t low, std::int32_t high) {
    return _mm_set1_epi32(static_cast<std::int32_t>((static_cast<std::uint32_t>(high) << 16) |
                                                    (static_cast<std::uint32_t>(low) & 0xffffu)));
  };
  const __m128i bg0 = pair(tests.c[0][0], tests.c[0][1]), r0 = _mm_set1_epi32(tests.c[0][2]);
  const __m128i bg1 = pair(tests.c[1][0], tests.c[1][1]), r1 = _mm_set1_epi32(tests.c[1][2]);
  const __m128i bg2 = pair(tests.c[2][0], tests.c[2][1]), r2 = _mm_set1_epi32(tests.c[2][2]);
  // a >= t as a > t - 1.
  const __m128i t1_255 = _mm_set1_epi32(tests.form1_255 - 1);
  const __m128i t2_255 = _mm_set1_epi32(tests.form2_255 - 1);
  const __m128i t2_254 = _mm_set1_epi32(tests.form2_254 - 1);
  const __m128i t0_251 = _mm_set1_epi32(tests.form0_251 - 1);
  const __m128i t0_254 = _mm_set1_epi32(tests.form0_254 - 1);
  const auto passFour = [&](__m128i bg, __m128i red) {
    const __m128i f1 = _mm_add_epi32(_mm_madd_epi16(bg, bg1), _mm_madd_epi16(red, r1));
    const __m128i f2 = _mm_add_epi32(_mm_madd_epi16(bg, bg2), _mm_madd_epi16(red, r2));
    const __m128i f0 = _mm_add_epi32(_mm_madd_epi16(bg, bg0), _mm_madd_epi16(red, r0));
    const __m128i pass2_255 =
        _mm_and_si128(_mm_cmpgt_epi32(f2, t2_255), _mm_cmpgt_epi32(f0, t0_251));
    const __m128i pass2_254 =
        _mm_and_si128(_mm_cmpgt_epi32(f2, t2_254), _mm_cmpgt_epi32(f0, t0_254));
    return _mm_and_si128(_mm_cmpgt_epi32(f1, t1_255), _mm_or_si128(pass2_255, pass2_254));
  };
  for (; x + 8 <= width; x += 8) {
    const __m128i vb =
        _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(b + x)), zero);
    const __m128i vg =
        _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(g + x)), zero);
    const __m128i vr =
        _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(r + x)), zero);
    const __m128i low = passFour(_mm_unpacklo_epi16(vb, vg), _mm_unpacklo_epi16(vr, zero));
    const __m128i high = passFour(_mm_unpackhi_epi16(vb, vg), _mm_unpackhi_epi16(vr, zero));
    const __m128i bytes = _mm_packs_epi16(_mm_packs_epi32(low, high), zero);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(mask + x), bytes);
    const int bits = _mm_movemask_epi8(bytes) & 0xff;
    if (bits != 0) {
      first = std::min(first, x + __builtin_ctz(static_cast<unsigned>(bits)));
      last = x + 31 - __builtin_clz(static_cast<unsigned>(bits));
    }
  }
#endif
  for (; x < width; ++x) {
    const bool pass = tests.passes(b[x], g[x], r[x]);
    mask[x] = pass ? 255 : 0;
    if (pass) {
      first = std::min(first, x);
      last = x;
    }
  }
  return {first, last};
}

// Half-resolution pixels [x_begin, width) of one row pair, scalar.
void halveRowsScalar(const std::uint8_t* top, const std::uint8_t* bottom, int x_begin, int width,
                     std::uint8_t* const out[3]) {
  for (int x = x_begin; x < width; ++x) {
    const int i = 6 * x;
    for (int c = 0; c < 3; ++c) {
      out[c][x] = static_cast<std::uint8_t>(
          (top[i + c] + top[i + 3 + c] + bottom[i + c] + bottom[i + 3 + c] + 2) >> 2);
    }
  }
}

#if defined(__SSE2__)
// The byte shuffles that pick channel `c` of sixteen full-resolution pixels (48 bytes in three
// blocks of 16): every third byte of each block, in place, the other places zero.
template <int c>
struct ChannelShuffles {
  // Of the 48 bytes, channel c's are c, c + 3, ...: in block a those below 16, then b's, then d's.
  static constexpr int a_count = (16 - c + 2) / 3, b_first = (3 - (16 - c) % 3) % 3,
                       b_count = (16 - b_first + 2) / 3, d_first = (b_first + 3 * b_count) - 16;
  alignas(16) static constexpr std::array<std::array<char, 16>, 3> masks = [] {
    constexpr char kZero = -1;  // a shuffle index giving a zero byte
    std::array<std::array<char, 16>, 3> m{};
    for (auto& block : m) block.fill(kZero);
    for (int i = 0; i < a_count; ++i) m[0][i] = static_cast<char>(c + 3 * i);
    for (int i = 0; i < b_count; ++i) m[1][a_count + i] = static_cast<char>(b_first + 3 * i);
    for (int i = 0; a_count + b_count + i < 16; ++i) {
      m[2][a_count + b_count + i] = static_cast<char>(d_first + 3 * i);
    }
    return m;
  }();
  static __m128i mask(int block) {
    return _mm_load_si128(reinterpret_cast<const __m128i*>(masks[block].data()));
  }
};

// Channel `c` of sixteen full-resolution pixels (48 bytes in three blocks).
template <int c>
__attribute__((target("ssse3"))) inline __m128i channelOfSixteen(__m128i a, __m128i b, __m128i d) {
  using Shuffles = ChannelShuffles<c>;
  return _mm_or_si128(
      _mm_or_si128(_mm_shuffle_epi8(a, Shuffles::mask(0)), _mm_shuffle_epi8(b, Shuffles::mask(1))),
      _mm_shuffle_epi8(d, Shuffles::mask(2)));
}

// The half-resolution channel c of eight pixels from the 16 pixels of two rows: pairs summed
// across (multiply-add by ones), the rows added, rounded.
template <int c>
__attribute__((target("ssse3"))) inline void halveChannel(__m128i ta, __m128i tb, __m128i td,
                                                          __m128i ba, __m128i bb, __m128i bd,
                                                          std::uint8_t* out) {
  const __m128i ones = _mm_set1_epi8(1);
  const __m128i sum =
      _mm_add_epi16(_mm_add_epi16(_mm_maddubs_epi16(channelOfSixteen<c>(ta, tb, td), ones),
                                  _mm_maddubs_epi16(channelOfSixteen<c>(ba, bb, bd), ones)),
                    _mm_set1_epi16(2));
  _mm_storel_epi64(reinterpret_cast<__m128i*>(out),
                   _mm_packus_epi16(_mm_srli_epi16(sum, 2), _mm_setzero_si128()));
}

// One row pair, eight half-resolution pixels at a time (the rest scalar).
__attribute__((target("ssse3"))) void halveRowsSsse3(const std::uint8_t* top,
                                                     const std::uint8_t* bottom, int x_begin,
                                                     int width, std::uint8_t* const out[3]) {
  int x = x_begin;
  const auto load = [](const std::uint8_t* at) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(at));
  };
  for (; x + 8 <= width; x += 8) {
    const std::uint8_t* t = top + 6 * x;
    const std::uint8_t* b = bottom + 6 * x;
    const __m128i ta = load(t), tb = load(t + 16), td = load(t + 32);
    const __m128i ba = load(b), bb = load(b + 16), bd = load(b + 32);
    halveChannel<0>(ta, tb, td, ba, bb, bd, out[0] + x);
    halveChannel<1>(ta, tb, td, ba, bb, bd, out[1] + x);
    halveChannel<2>(ta, tb, td, ba, bb, bd, out[2] + x);
  }
  halveRowsScalar(top, bottom, x, width, out);
}

// The byte shuffles that pick channel `c` of eight half-resolution pixels out of three blocks of
// 16 bytes holding, at byte 6 k + c of the 48, the k-th pixel's value (the 2x2 mean of channel c
// at full-resolution pixels 2k, 2k + 1 of two rows); the upper eight places zero.
template <int c>
struct MeanShuffles {
  alignas(16) static constexpr std::array<std::array<char, 16>, 3> masks = [] {
    constexpr char kZero = -1;  // a shuffle index giving a zero byte
    std::array<std::array<char, 16>, 3> m{};
    for (auto& block : m) block.fill(kZero);
    for (int k = 0; k < 8; ++k) {
      const int at = 6 * k + c;
      m[at / 16][k] = static_cast<char>(at % 16);
    }
    return m;
  }();
  __attribute__((target("avx2"))) static __m256i mask(int block) {
    return _mm256_broadcastsi128_si256(
        _mm_load_si128(reinterpret_cast<const __m128i*>(masks[block].data())));
  }
};

// Bytes [at, at + 16) in the low lane and [at + 48, at + 64) in the high one: the same block of
// the next group of sixteen full-resolution pixels.
__attribute__((target("avx2"))) inline __m256i loadBlockPair(const std::uint8_t* at) {
  return _mm256_loadu2_m128i(reinterpret_cast<const __m128i*>(at + 48),
                             reinterpret_cast<const __m128i*>(at));
}

// Byte by byte, the rounded mean (a + b + c + d + 2) / 4 of the four bytes at `top` and `bottom`
// and three bytes further along (the same channel of the next full-resolution pixel), for two
// blocks of 16 (loadBlockPair). From rounded pair means: m1 = avg(a, c), m2 = avg(b, d) round up
// by half a level when a + c, b + d are odd, and avg(m1, m2) is one level high exactly when the
// sum of the two halves' parities and the parity of m1 + m2 say so: when m1 + m2 is odd and a
// pair was odd ((m1 ^ m2) & ((a ^ c) | (b ^ d)) & 1).
__attribute__((target("avx2"))) inline __m256i fourByteMeans(const std::uint8_t* top,
                                                             const std::uint8_t* bottom) {
  const __m256i a = loadBlockPair(top), b = loadBlockPair(top + 3);
  const __m256i c = loadBlockPair(bottom), d = loadBlockPair(bottom + 3);
  const __m256i m1 = _mm256_avg_epu8(a, c), m2 = _mm256_avg_epu8(b, d);
  const __m256i odd_pair = _mm256_or_si256(_mm256_xor_si256(a, c), _mm256_xor_si256(b, d));
  const __m256i high =
      _mm256_and_si256(_mm256_and_si256(_mm256_xor_si256(m1, m2), odd_pair), _mm256_set1_epi8(1));
  return _mm256_sub_epi8(_mm256_avg_epu8(m1, m2), high);
}

// Channel c of the sixteen means in `means` (three block pairs) stored in order: each lane's
// eight picked into its low 64 bits, the two lanes' gathered into the low 128.
template <int c>
__attribute__((target("avx2"))) inline void storeMeanChannel(const __m256i means[3],
                                                             std::uint8_t* out) {
  using Shuffles = MeanShuffles<c>;
  const __m256i picked =
      _mm256_or_si256(_mm256_or_si256(_mm256_shuffle_epi8(means[0], Shuffles::mask(0)),
                                      _mm256_shuffle_epi8(means[1], Shuffles::mask(1))),
                      _mm256_shuffle_epi8(means[2], Shuffles::mask(2)));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(out),
                   _mm256_castsi256_si128(_mm256_permute4x64_epi64(picked, 0b1000)));
}

// Sixteen half-resolution pixels from the 96 bytes at `top` and `bottom` (and the three after
// them, which the loads reach but no result uses): the four-byte means of all bytes, then each
// channel's picked out.
__attribute__((target("avx2"))) inline void halveSixteenAvx2(const std::uint8_t* top,
                                                             const std::uint8_t* bottom,
                                                             std::uint8_t* const out[3], int x) {
  const __m256i means[3] = {fourByteMeans(top, bottom), fourByteMeans(top + 16, bottom + 16),
                            fourByteMeans(top + 32, bottom + 32)};
  storeMeanChannel<0>(means, out[0] + x);
  storeMeanChannel<1>(means, out[1] + x);
  storeMeanChannel<2>(means, out[2] + x);
}

// One row pair, sixteen half-resolution pixels at a time (the rest as halveRowsSsse3 does them).
// Where the loads' three extra bytes would pass the row's end (the last image row's is the
// buffer's), the step's bytes are copied into a buffer with room for them.
__attribute__((target("avx2"))) void halveRowsAvx2(const std::uint8_t* top,
                                                   const std::uint8_t* bottom, int x_begin,
                                                   int width, std::uint8_t* const out[3]) {
  constexpr int kStepBytes = 96, kReachBytes = 3;
  int x = x_begin;
  for (; 6 * x + kStepBytes + kReachBytes <= 6 * width; x += 16) {
    halveSixteenAvx2(top + 6 * x, bottom + 6 * x, out, x);
  }
  if (x + 16 <= width) {
    std::array<std::uint8_t, kStepBytes + kReachBytes> top_step{}, bottom_step{};
    std::copy_n(top + 6 * x, kStepBytes, top_step.begin());
    std::copy_n(bottom + 6 * x, kStepBytes, bottom_step.begin());
    halveSixteenAvx2(top_step.data(), bottom_step.data(), out, x);
    x += 16;
  }
  halveRowsSsse3(top, bottom, x, width, out);
}

#define SPEEDY_AVX512_HALVING __attribute__((target("avx512f,avx512bw,avx512vbmi")))

// The byte permutations that pick channel `c` of 32 half-resolution pixels out of three blocks of
// 64 bytes holding, at byte 6 k + c of the 192, the k-th pixel's value: from the first two blocks
// (indices below 128) and from the third (index - 128); `from_third` marks the places the third
// gives.
template <int c>
struct WideMeanPermutes {
  alignas(64) static constexpr std::array<std::uint8_t, 64> first_two = [] {
    std::array<std::uint8_t, 64> m{};
    for (int k = 0; k < 32; ++k) m[k] = static_cast<std::uint8_t>((6 * k + c) & 127);
    return m;
  }();
  alignas(64) static constexpr std::array<std::uint8_t, 64> third = [] {
    std::array<std::uint8_t, 64> m{};
    for (int k = 0; k < 32; ++k) m[k] = static_cast<std::uint8_t>((6 * k + c) & 63);
    return m;
  }();
  static constexpr std::uint64_t from_third = [] {
    std::uint64_t bits = 0;
    for (int k = 0; k < 32; ++k) {
      if (6 * k + c >= 128) bits |= std::uint64_t{1} << k;
    }
    return bits;
  }();
};

// fourByteMeans on 64 bytes: the same rounded means from pair means and their parities.
SPEEDY_AVX512_HALVING inline __m512i fourByteMeans512(const std::uint8_t* top,
                                                      const std::uint8_t* bottom) {
  const __m512i a = _mm512_loadu_si512(top), b = _mm512_loadu_si512(top + 3);
  const __m512i c = _mm512_loadu_si512(bottom), d = _mm512_loadu_si512(bottom + 3);
  const __m512i m1 = _mm512_avg_epu8(a, c), m2 = _mm512_avg_epu8(b, d);
  const __m512i odd_pair = _mm512_or_si512(_mm512_xor_si512(a, c), _mm512_xor_si512(b, d));
  const __m512i high =
      _mm512_and_si512(_mm512_and_si512(_mm512_xor_si512(m1, m2), odd_pair), _mm512_set1_epi8(1));
  return _mm512_sub_epi8(_mm512_avg_epu8(m1, m2), high);
}

template <int c>
SPEEDY_AVX512_HALVING inline void storeWideMeanChannel(const __m512i means[3], std::uint8_t* out) {
  using Permutes = WideMeanPermutes<c>;
  const __m512i from_first_two =
      _mm512_permutex2var_epi8(means[0], _mm512_load_si512(Permutes::first_two.data()), means[1]);
  const __m512i from_third =
      _mm512_permutexvar_epi8(_mm512_load_si512(Permutes::third.data()), means[2]);
  const __m512i picked = _mm512_mask_blend_epi8(static_cast<__mmask64>(Permutes::from_third),
                                                from_first_two, from_third);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), _mm512_castsi512_si256(picked));
}

// One row pair, 32 half-resolution pixels at a time with AVX-512 (VBMI's byte permutations) while
// the loads' three extra bytes stay within the row, the rest as halveRowsAvx2 does it.
SPEEDY_AVX512_HALVING void halveRowsAvx512(const std::uint8_t* top, const std::uint8_t* bottom,
                                           int width, std::uint8_t* const out[3]) {
  constexpr int kStepBytes = 192, kReachBytes = 3;
  int x = 0;
  // The frame comes from memory the caches may not hold (a rendered frame read back, a camera's
  // buffer): the next row pair's bytes of this step are fetched ahead, two rows on. (A prefetch
  // never faults, so past the last row it is harmless.)
  const std::ptrdiff_t row_step = bottom - top;
  for (; 6 * x + kStepBytes + kReachBytes <= 6 * width; x += 32) {
    const std::uint8_t* t = top + 6 * x;
    const std::uint8_t* b = bottom + 6 * x;
    for (int line = 0; line < kStepBytes; line += 64) {
      _mm_prefetch(reinterpret_cast<const char*>(b + row_step + line), _MM_HINT_T0);
      _mm_prefetch(reinterpret_cast<const char*>(b + 2 * row_step + line), _MM_HINT_T0);
    }
    const __m512i means[3] = {fourByteMeans512(t, b), fourByteMeans512(t + 64, b + 64),
                              fourByteMeans512(t + 128, b + 128)};
    storeWideMeanChannel<0>(means, out[0] + x);
    storeWideMeanChannel<1>(means, out[1] + x);
    storeWideMeanChannel<2>(means, out[2] + x);
  }
  halveRowsAvx2(top, bottom, x, width, out);
}
#undef SPEEDY_AVX512_HALVING

bool hasAvx512Vbmi() {
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vbmi");
  return has;
}

bool hasSsse3() {
  static const bool has = __builtin_cpu_supports("ssse3");
  return has;
}
#endif

void requirePlanes(const Planes& planes, const char* what) {
  for (const cv::Mat& plane : planes) {
    if (plane.type() != CV_8UC1 || plane.size() != planes[0].size() || plane.empty()) {
      throw std::invalid_argument(std::string(what) +
                                  " needs three 8-bit planes of one size, non-empty");
    }
  }
}

#if defined(__SSE2__)
// smoothedGreenMask's sums across (p[x - 1] + 2 p[x] + p[x + 1]) of one row from column `x`,
// sixteen at a time while x + 1 + 16 columns remain; returns the column it stopped at.
__attribute__((target("avx2"))) int sumAcrossAvx2(const std::uint8_t* p, int x, int width,
                                                  std::uint16_t* out) {
  for (; x + 17 <= width; x += 16) {
    const __m256i left =
        _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + x - 1)));
    const __m256i here =
        _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + x)));
    const __m256i right =
        _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + x + 1)));
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(out + x),
        _mm256_add_epi16(_mm256_add_epi16(left, right), _mm256_add_epi16(here, here)));
  }
  return x;
}

// ... and the smoothed row, (above + 2 here + below + 8) / 16, sixteen at a time from column `x`;
// returns the column it stopped at.
__attribute__((target("avx2"))) int smoothDownAvx2(const std::uint16_t* above,
                                                   const std::uint16_t* here,
                                                   const std::uint16_t* below, int x, int width,
                                                   std::uint8_t* out) {
  const __m256i eight = _mm256_set1_epi16(8);
  for (; x + 16 <= width; x += 16) {
    const __m256i middle = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(here + x));
    const __m256i sum = _mm256_add_epi16(
        _mm256_add_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(above + x)),
                         _mm256_loadu_si256(reinterpret_cast<const __m256i*>(below + x))),
        _mm256_add_epi16(_mm256_add_epi16(middle, middle), eight));
    // The pack works lane by lane: each lane's eight bytes gathered into the low 128 bits.
    const __m256i packed = _mm256_packus_epi16(_mm256_srli_epi16(sum, 4), _mm256_setzero_si256());
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x),
                     _mm256_castsi256_si128(_mm256_permute4x64_epi64(packed, 0b1000)));
  }
  return x;
}
#endif

}  // namespace

FixedPointTests fixedPointTests(const cv::Matx34d& tests, double margin_levels) {
  // As colourMask scales the forms, cv::transform turns them to float and float to 1/1024
  // (cvRound of the float times 1024).
  FixedPointTests result;
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 4; ++j) {
      double value = tests(k, j) * kPassGain;
      if (j == 3) value += 255.0 - kPassGain * margin_levels;
      const float as_float = static_cast<float>(value);
      const float scaled = as_float * static_cast<float>(1 << kTransformBits);
      // cv::transform's fixed-point path takes |16 c| < 32 for blue and green (the red one is
      // held to that too here: the SSE2 path multiplies it in 16 bits) and |bias| < 8192.
      const float limit = static_cast<float>(j < 3 ? 1 << (15 - kTransformBits) : 1 << 13);
      if (!(std::abs(as_float) < limit)) {
        throw std::invalid_argument("colour test " + std::string(j < 3 ? "coefficient " : "bias ") +
                                    std::to_string(tests(k, j)) +
                                    " is out of the fixed-point range (16 times it below 32 for a "
                                    "coefficient, its scaled bias below 8192)");
      }
      const std::int32_t fixed = cvRound(scaled);
      if (j < 3) {
        result.coefficients[k][j] = fixed;
      } else {
        result.bias[k] = fixed;
      }
    }
  }
  return result;
}

bool passesColourTests(const FixedPointTests& tests, int b, int g, int r) {
  int grey_sum = 1 << (kGreyShift - 1);
  const int weights[3] = {kGreyWeightB, kGreyWeightG, kGreyWeightR};
  for (int k = 0; k < 3; ++k) {
    const std::int32_t form = tests.coefficients[k][0] * b + tests.coefficients[k][1] * g +
                              tests.coefficients[k][2] * r + tests.bias[k];
    const int level = std::clamp((form + (1 << (kTransformBits - 1))) >> kTransformBits, 0, 255);
    grey_sum += weights[k] * level;
  }
  return (grey_sum >> kGreyShift) >= kPassingGrey;
}

namespace {

// out[x] = pick(a[x], b[x], c[x]) for x in [0, count): the 3x3 opening's reductions, down three
// rows or across three shifted views of one, sixteen bytes at a time where SSE2 is there.
template <bool kMinimum>
void pickOfThree(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c, int count,
                 std::uint8_t* out) {
  int x = 0;
#if defined(__SSE2__)
  const auto load = [](const std::uint8_t* at) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(at));
  };
  for (; x + 16 <= count; x += 16) {
    const __m128i va = load(a + x), vb = load(b + x), vc = load(c + x);
    const __m128i picked =
        kMinimum ? _mm_min_epu8(_mm_min_epu8(va, vb), vc) : _mm_max_epu8(_mm_max_epu8(va, vb), vc);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), picked);
  }
#endif
  for (; x < count; ++x) {
    out[x] = kMinimum ? std::min({a[x], b[x], c[x]}) : std::max({a[x], b[x], c[x]});
  }
}

// One output row of the erosion (kMinimum) or dilation: rows `above`, `here`, `below` (pointers
// to column x0 of each) reduced down columns [x0 - 1, x0 + width + 1) and then across, into `out`.
// `has_left` / `has_right`: whether columns x0 - 1 / x0 + width exist; a missing one is ignored
// (taken as its neighbour inside, which changes neither a minimum nor a maximum).
template <bool kMinimum>
void reduceRow3x3(const std::uint8_t* above, const std::uint8_t* here, const std::uint8_t* below,
                  int width, bool has_left, bool has_right, std::vector<std::uint8_t>& down,
                  std::uint8_t* out) {
  down.resize(static_cast<std::size_t>(width) + 2);
  const int left = has_left ? 1 : 0, right = has_right ? 1 : 0;
  pickOfThree<kMinimum>(above - left, here - left, below - left, width + left + right,
                        down.data() + 1 - left);
  if (!has_left) down[0] = down[1];
  if (!has_right) down[width + 1] = down[width];
  pickOfThree<kMinimum>(down.data(), down.data() + 1, down.data() + 2, width, out);
}

}  // namespace

void openMask3x3(const cv::Mat& mask, const cv::Rect& roi, cv::Mat& opened) {
  if (mask.type() != CV_8UC1 || (roi & cv::Rect(0, 0, mask.cols, mask.rows)) != roi) {
    throw std::invalid_argument("openMask3x3 needs an 8-bit mask and a region inside it");
  }
  opened.create(mask.size(), CV_8UC1);
  if (roi.empty()) return;
  // A neighbour beyond the image (or, for the dilation, beyond `roi`, where the erosion is 0) is
  // ignored: a missing row is taken as the row itself, a missing column as its neighbour inside.
  const int width = roi.width;
  thread_local std::vector<std::uint8_t> eroded, down;
  eroded.resize(static_cast<std::size_t>(roi.area()));
  const bool has_left = roi.x > 0, has_right = roi.x + width < mask.cols;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const std::uint8_t* here = mask.ptr<std::uint8_t>(y) + roi.x;
    const std::uint8_t* above = y > 0 ? mask.ptr<std::uint8_t>(y - 1) + roi.x : here;
    const std::uint8_t* below = y + 1 < mask.rows ? mask.ptr<std::uint8_t>(y + 1) + roi.x : here;
    reduceRow3x3<true>(above, here, below, width, has_left, has_right, down,
                       eroded.data() + static_cast<std::size_t>(y - roi.y) * width);
  }
  for (int row = 0; row < roi.height; ++row) {
    const std::uint8_t* here = eroded.data() + static_cast<std::size_t>(row) * width;
    reduceRow3x3<false>(row > 0 ? here - width : here, here,
                        row + 1 < roi.height ? here + width : here, width, false, false, down,
                        opened.ptr<std::uint8_t>(roi.y + row) + roi.x);
  }
}

void halveToPlanes(const cv::Mat& full_bgr, Planes& half, VectorWidth vectors) {
  if (full_bgr.type() != CV_8UC3 || full_bgr.cols % 2 != 0 || full_bgr.rows % 2 != 0 ||
      full_bgr.empty()) {
    throw std::invalid_argument("halveToPlanes needs an 8-bit BGR image of even width and height");
  }
  const int width = full_bgr.cols / 2, height = full_bgr.rows / 2;
  for (cv::Mat& plane : half) plane.create(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* top = full_bgr.ptr<std::uint8_t>(2 * y);
    const std::uint8_t* bottom = full_bgr.ptr<std::uint8_t>(2 * y + 1);
    std::uint8_t* const out[3] = {half[0].ptr<std::uint8_t>(y), half[1].ptr<std::uint8_t>(y),
                                  half[2].ptr<std::uint8_t>(y)};
#if defined(__SSE2__)
    if (vectors == VectorWidth::widest && hasAvx512Vbmi()) {
      halveRowsAvx512(top, bottom, width, out);
      continue;
    }
    if (vectors != VectorWidth::at_most_128_bits && hasAvx2()) {
      halveRowsAvx2(top, bottom, 0, width, out);
      continue;
    }
    if (hasSsse3()) {
      halveRowsSsse3(top, bottom, 0, width, out);
      continue;
    }
#endif
    halveRowsScalar(top, bottom, 0, width, out);
  }
}

void splitToPlanes(const cv::Mat& bgr, Planes& planes) {
  if (bgr.type() != CV_8UC3 || bgr.empty()) {
    throw std::invalid_argument("splitToPlanes needs an 8-bit BGR image");
  }
  for (cv::Mat& plane : planes) plane.create(bgr.rows, bgr.cols, CV_8UC1);
  cv::Mat out[3] = {planes[0], planes[1], planes[2]};
  cv::split(bgr, out);
}

cv::Rect colourTestMask(const Planes& planes, int row_begin, int row_end,
                        const FixedPointTests& tests, cv::Mat& mask, VectorWidth vectors) {
  requirePlanes(planes, "colourTestMask");
  if (row_begin < 0 || row_end > planes[0].rows || row_begin >= row_end) {
    throw std::invalid_argument("colourTestMask: rows " + std::to_string(row_begin) + ".." +
                                std::to_string(row_end) + " outside the planes' " +
                                std::to_string(planes[0].rows));
  }
  const int width = planes[0].cols;
  mask.create(row_end - row_begin, width, CV_8UC1);
  const RowTests row_tests(tests);
  BoxGrower box;
  for (int y = row_begin; y < row_end; ++y) {
    const auto [first, last] = testRow(
        row_tests, planes[0].ptr<std::uint8_t>(y), planes[1].ptr<std::uint8_t>(y),
        planes[2].ptr<std::uint8_t>(y), width, mask.ptr<std::uint8_t>(y - row_begin), vectors);
    box.addRow(y - row_begin, first, last);
  }
  return box.box();
}

std::array<double, 3> MaskedPlaneSums::mean() const {
  // cv::mean: the sums times the reciprocal of the count.
  const double scale = count > 0 ? 1.0 / count : 0.0;
  return {static_cast<double>(sum[0]) * scale, static_cast<double>(sum[1]) * scale,
          static_cast<double>(sum[2]) * scale};
}

MaskedPlaneSums maskedPlaneSums(const Planes& planes, const cv::Rect& box, const cv::Mat& mask) {
  requirePlanes(planes, "maskedPlaneSums");
  if ((box & cv::Rect(0, 0, planes[0].cols, planes[0].rows)) != box || mask.type() != CV_8UC1 ||
      mask.size() != box.size()) {
    throw std::invalid_argument(
        "maskedPlaneSums needs a box inside the planes and an 8-bit mask "
        "of the box's size");
  }
  MaskedPlaneSums result;
  for (int y = 0; y < box.height; ++y) {
    const std::uint8_t* in_mask = mask.ptr<std::uint8_t>(y);
    const std::uint8_t* rows[3] = {planes[0].ptr<std::uint8_t>(box.y + y) + box.x,
                                   planes[1].ptr<std::uint8_t>(box.y + y) + box.x,
                                   planes[2].ptr<std::uint8_t>(box.y + y) + box.x};
    int row_count = 0;
    int row_sum[3] = {0, 0, 0}, row_max[3] = {0, 0, 0};
    int x = 0;
#if defined(__SSE2__)
    // Sixteen at a time: the values kept where the mask is set, summed by _mm_sad_epu8 (against
    // zero: the sum of each eight bytes), their maximum byte by byte.
    const __m128i zero = _mm_setzero_si128(), one = _mm_set1_epi8(1);
    __m128i count16 = zero, sum16[3] = {zero, zero, zero}, max16[3] = {zero, zero, zero};
    for (; x + 16 <= box.width; x += 16) {
      const __m128i keep = _mm_xor_si128(
          _mm_cmpeq_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in_mask + x)), zero),
          _mm_set1_epi8(-1));
      count16 = _mm_add_epi64(count16, _mm_sad_epu8(_mm_and_si128(keep, one), zero));
      for (int c = 0; c < 3; ++c) {
        const __m128i value =
            _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(rows[c] + x)), keep);
        sum16[c] = _mm_add_epi64(sum16[c], _mm_sad_epu8(value, zero));
        max16[c] = _mm_max_epu8(max16[c], value);
      }
    }
    const auto lanes = [](__m128i sums) {
      return _mm_cvtsi128_si32(sums) + _mm_cvtsi128_si32(_mm_unpackhi_epi64(sums, sums));
    };
    row_count = lanes(count16);
    for (int c = 0; c < 3; ++c) {
      row_sum[c] = lanes(sum16[c]);
      alignas(16) std::uint8_t bytes[16];
      _mm_store_si128(reinterpret_cast<__m128i*>(bytes), max16[c]);
      row_max[c] = *std::max_element(bytes, bytes + 16);
    }
#endif
    for (; x < box.width; ++x) {
      // Branch-free: 0 or 1, and the pixel's values masked by it.
      const int inside = in_mask[x] != 0 ? 1 : 0;
      row_count += inside;
      for (int c = 0; c < 3; ++c) {
        const int value = rows[c][x] * inside;
        row_sum[c] += value;
        row_max[c] = std::max(row_max[c], value);
      }
    }
    result.count += row_count;
    for (int c = 0; c < 3; ++c) {
      result.sum[c] += row_sum[c];
      result.max[c] = std::max(result.max[c], row_max[c]);
    }
  }
  return result;
}

cv::Rect smoothedGreenMask(const Planes& planes, const FixedPointTests& green,
                           const FixedPointTests& strip, cv::Mat& mask, VectorWidth vectors) {
  requirePlanes(planes, "smoothedGreenMask");
  const int width = planes[0].cols, height = planes[0].rows;
  if (width < 2 || height < 2) {
    throw std::invalid_argument("smoothedGreenMask needs planes of at least 2x2 pixels");
  }
  mask.create(height, width, CV_8UC1);
  const RowTests green_tests(green), strip_tests(strip);
  // Per channel: the row across-sums (p[-1] + 2 p + p[+1]) of three rows in turn, and the smoothed
  // row.
  thread_local std::vector<std::uint16_t> across;
  thread_local std::vector<std::uint8_t> smooth, strip_row;
  across.resize(static_cast<std::size_t>(3 * 3 * width));
  smooth.resize(static_cast<std::size_t>(3 * width));
  strip_row.resize(static_cast<std::size_t>(width));
  const auto reflect = [](int i, int n) { return i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i); };
  const auto acrossRow = [&](int y, int c) {
    return across.data() + static_cast<std::size_t>((reflect(y, height) % 3) * 3 + c) * width;
  };
  const auto sumAcross = [&](int y) {
    for (int c = 0; c < 3; ++c) {
      const std::uint8_t* p = planes[c].ptr<std::uint8_t>(y);
      std::uint16_t* out = acrossRow(y, c);
      out[0] = static_cast<std::uint16_t>(2 * p[0] + 2 * p[1]);
      int x = 1;
#if defined(__SSE2__)
      if (vectors != VectorWidth::at_most_128_bits && hasAvx2())
        x = sumAcrossAvx2(p, x, width, out);
      const __m128i zero = _mm_setzero_si128();
      const auto load = [&](int at) {
        return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + at)), zero);
      };
      for (; x + 9 <= width; x += 8) {
        const __m128i here = load(x);
        const __m128i sum =
            _mm_add_epi16(_mm_add_epi16(load(x - 1), load(x + 1)), _mm_add_epi16(here, here));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), sum);
      }
#endif
      for (; x + 1 < width; ++x) {
        out[x] = static_cast<std::uint16_t>(p[x - 1] + 2 * p[x] + p[x + 1]);
      }
      out[width - 1] = static_cast<std::uint16_t>(2 * p[width - 2] + 2 * p[width - 1]);
    }
  };
  sumAcross(0);
  sumAcross(1);
  BoxGrower box;
  for (int y = 0; y < height; ++y) {
    if (y + 1 < height && y + 1 >= 2) sumAcross(y + 1);
    for (int c = 0; c < 3; ++c) {
      const std::uint16_t* above = acrossRow(y - 1, c);
      const std::uint16_t* here = acrossRow(y, c);
      const std::uint16_t* below = acrossRow(y + 1, c);
      std::uint8_t* out = smooth.data() + static_cast<std::size_t>(c) * width;
      int x = 0;
#if defined(__SSE2__)
      if (vectors != VectorWidth::at_most_128_bits && hasAvx2()) {
        x = smoothDownAvx2(above, here, below, x, width, out);
      }
      const __m128i eight = _mm_set1_epi16(8);
      const auto load = [](const std::uint16_t* at) {
        return _mm_loadu_si128(reinterpret_cast<const __m128i*>(at));
      };
      for (; x + 8 <= width; x += 8) {
        const __m128i middle = load(here + x);
        const __m128i sum = _mm_add_epi16(_mm_add_epi16(load(above + x), load(below + x)),
                                          _mm_add_epi16(_mm_add_epi16(middle, middle), eight));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(out + x),
                         _mm_packus_epi16(_mm_srli_epi16(sum, 4), _mm_setzero_si128()));
      }
#endif
      for (; x < width; ++x) {
        out[x] = static_cast<std::uint8_t>((above[x] + 2 * here[x] + below[x] + 8) >> 4);
      }
    }
    const std::uint8_t* sb = smooth.data();
    const std::uint8_t* sg = sb + width;
    const std::uint8_t* sr = sg + width;
    std::uint8_t* row = mask.ptr<std::uint8_t>(y);
    const auto [first, last] = testRow(green_tests, sb, sg, sr, width, row, vectors);
    if (first > last) continue;
    // The strip's pixels are not green: the strip tests over the green pixels' span, in the same
    // vector pass, and what passes them cleared.
    const int span = last - first + 1;
    const auto [strip_first, strip_last] =
        testRow(strip_tests, sb + first, sg + first, sr + first, span, strip_row.data(), vectors);
    int kept_first = first, kept_last = last;
    if (strip_first <= strip_last) {
      for (int x = strip_first; x <= strip_last; ++x) {
        row[first + x] = static_cast<std::uint8_t>(row[first + x] & ~strip_row[x]);
      }
      while (kept_first <= last && row[kept_first] == 0) ++kept_first;
      while (kept_last >= kept_first && row[kept_last] == 0) --kept_last;
    }
    box.addRow(y, kept_first, kept_last);
  }
  return box.box();
}

}  // namespace speedy::controller::vision
