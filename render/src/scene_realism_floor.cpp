#include "scene_realism_floor.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "speedy/robot/random_stream.hpp"

namespace speedy::render {

namespace {

// Smooth noise in -1..1 over a lattice of `cells` x `cells` that wraps around the pattern.
class PeriodicNoise {
 public:
  PeriodicNoise(std::uint64_t seed, std::uint64_t octave, int cells)
      : cells_(cells), values_(static_cast<std::size_t>(cells) * cells) {
    auto random = robot::makeRandomStream(seed, "floor-pattern", octave);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    for (double& value : values_) {
      value = uniform(random);
    }
  }

  // At (u, v) in 0..1 of the pattern.
  double at(double u, double v) const {
    const double x = u * cells_;
    const double y = v * cells_;
    const int x0 = static_cast<int>(std::floor(x));
    const int y0 = static_cast<int>(std::floor(y));
    const double fx = smooth(x - x0);
    const double fy = smooth(y - y0);
    const double top = mix(value(x0, y0), value(x0 + 1, y0), fx);
    const double bottom = mix(value(x0, y0 + 1), value(x0 + 1, y0 + 1), fx);
    return mix(top, bottom, fy);
  }

 private:
  static double smooth(double t) { return t * t * (3.0 - 2.0 * t); }
  static double mix(double a, double b, double t) { return a + (b - a) * t; }
  double value(int x, int y) const {
    const int wrapped_x = ((x % cells_) + cells_) % cells_;
    const int wrapped_y = ((y % cells_) + cells_) % cells_;
    return values_[static_cast<std::size_t>(wrapped_y) * cells_ + wrapped_x];
  }

  int cells_;
  std::vector<double> values_;
};

// The share of the texel [begin, begin + size) that lies within half_width of a multiple of
// `period` (a grout line), all in mm.
double groutCoverage(double begin, double size, double period, double half_width) {
  if (half_width <= 0.0) {
    return 0.0;
  }
  const double nearest = std::round((begin + size / 2.0) / period) * period;
  const double low = std::max(begin, nearest - half_width);
  const double high = std::min(begin + size, nearest + half_width);
  return std::clamp((high - low) / size, 0.0, 1.0);
}

std::uint8_t halfFactorByte(double factor) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(factor / 2.0, 0.0, 1.0) * 255.0));
}

}  // namespace

FloorPattern buildFloorPattern(const SceneRealism& realism) {
  FloorPattern pattern;
  if (realism.floor_texture == FloorTexture::kFlat) {
    pattern.texels = 1;
    pattern.period_mm = kFloorPatternPeriodMm;
    pattern.scaled_factor = {255};
    pattern.factor_scale = 1.0;
    return pattern;
  }
  const int n = kFloorPatternTexels;
  pattern.texels = n;
  pattern.period_mm = kFloorPatternPeriodMm;
  int tiles = 1;
  if (realism.floor_texture == FloorTexture::kTiles) {
    tiles = std::max(1, static_cast<int>(std::lround(kFloorPatternPeriodMm / realism.tile_size_mm)));
    pattern.period_mm = tiles * realism.tile_size_mm;
  }
  pattern.scaled_factor.resize(static_cast<std::size_t>(n) * n);
  const std::uint64_t seed = realism.floor_seed;
  const double contrast = realism.floor_contrast;
  const PeriodicNoise broad(seed, 0, 6);
  const PeriodicNoise middle(seed, 1, 24);
  const PeriodicNoise fine(seed, 2, 128);
  auto grit = robot::makeRandomStream(seed, "floor-grit");
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  // Tiles: each its own shade.
  std::vector<double> tile_shade(static_cast<std::size_t>(tiles) * tiles);
  auto shades = robot::makeRandomStream(seed, "floor-tile-shades");
  for (double& shade : tile_shade) {
    shade = unit(shades);
  }
  const double texel_mm = pattern.period_mm / n;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const double u = (x + 0.5) / n;
      const double v = (y + 0.5) / n;
      const double speck = unit(grit);
      double variation = 0.0;
      double factor = 1.0;
      switch (realism.floor_texture) {
        case FloorTexture::kLinoleum:
          // Soft mottling, and a fleck in one texel of ten.
          variation = 0.6 * broad.at(u, v) + 0.3 * middle.at(u, v) + 0.1 * fine.at(u, v) +
                      (std::abs(speck) > 0.9 ? 8.0 * speck * (std::abs(speck) - 0.9) : 0.0);
          factor = 1.0 + contrast * variation;
          break;
        case FloorTexture::kConcrete:
          // Blotches and grit.
          variation = 0.45 * broad.at(u, v) + 0.3 * middle.at(u, v) + 0.25 * speck;
          factor = 1.0 + contrast * variation;
          break;
        case FloorTexture::kTiles: {
          const int tile_x = std::min(tiles - 1, static_cast<int>(u * tiles));
          const int tile_y = std::min(tiles - 1, static_cast<int>(v * tiles));
          variation = 0.7 * tile_shade[static_cast<std::size_t>(tile_y) * tiles + tile_x] +
                      0.3 * fine.at(u, v);
          const double half_grout_mm = realism.grout_width_mm / 2.0;
          const double across_x =
              groutCoverage(x * texel_mm, texel_mm, realism.tile_size_mm, half_grout_mm);
          const double across_y =
              groutCoverage(y * texel_mm, texel_mm, realism.tile_size_mm, half_grout_mm);
          const double grout = across_x + across_y - across_x * across_y;
          factor = (1.0 + contrast * variation) * (1.0 - realism.grout_darkness * grout);
          break;
        }
        case FloorTexture::kFlat:
          break;
      }
      pattern.scaled_factor[static_cast<std::size_t>(y) * n + x] = halfFactorByte(factor);
    }
  }
  return pattern;
}

}  // namespace speedy::render
