#include "scene_realism_floor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "speedy/robot/random_stream.hpp"

namespace speedy::render {

namespace {

// Marks per chunk (1 m^2) and their sizes (diameters, mm), and how strongly each kind varies the
// floor as a multiple of the realism's contrast.
struct MarkKind {
  int per_chunk;
  double size_min_mm;
  double size_max_mm;
  double contrast_share;
  int corners;  // 4: a fleck (a turned quad), more: a blotch
  double z_mm;
};
constexpr MarkKind kLinoleumBlotches{4, 80.0, 250.0, 0.6, 6, kFloorBroadMarkZMm};
constexpr MarkKind kLinoleumFlecks{30, 4.0, 12.0, 1.5, 4, kFloorFineMarkZMm};
constexpr MarkKind kConcreteBlotches{6, 150.0, 400.0, 0.7, 6, kFloorBroadMarkZMm};
constexpr MarkKind kConcreteGrit{60, 3.0, 8.0, 1.5, 4, kFloorFineMarkZMm};
// Tiles whose own shade differs by more than this share of the contrast get a shade mark (the
// rest keep the floor's colour: fewer pixels drawn).
constexpr double kTileShadeThreshold = 0.3;

void addMarks(std::vector<FloorMark>& marks, const MarkKind& kind, double contrast,
              world::Point2 low, std::mt19937_64& random) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < kind.per_chunk; ++i) {
    const world::Point2 center{low.x_mm + unit(random) * kFloorPatternChunkMm,
                               low.y_mm + unit(random) * kFloorPatternChunkMm};
    const double radius_mm =
        (kind.size_min_mm + unit(random) * (kind.size_max_mm - kind.size_min_mm)) / 2.0;
    const double turn_rad = unit(random) * std::numbers::pi;
    const double stretch = 0.5 + 0.5 * unit(random);
    const double sign = unit(random) < 0.5 ? -1.0 : 1.0;
    FloorMark mark;
    mark.factor = 1.0 + sign * contrast * kind.contrast_share * (0.5 + 0.5 * unit(random));
    mark.z_mm = kind.z_mm;
    for (int k = 0; k < kind.corners; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / kind.corners;
      const double u = radius_mm * std::cos(angle);
      const double v = radius_mm * stretch * std::sin(angle);
      mark.outline.push_back({center.x_mm + std::cos(turn_rad) * u - std::sin(turn_rad) * v,
                              center.y_mm + std::sin(turn_rad) * u + std::cos(turn_rad) * v});
    }
    marks.push_back(std::move(mark));
  }
}

FloorMark rectangleMark(double x0, double y0, double x1, double y1, double factor, double z_mm) {
  FloorMark mark;
  mark.outline = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  mark.factor = factor;
  mark.z_mm = z_mm;
  return mark;
}

// One tile's own shade, -1..1, the same whichever chunk asks.
double tileShade(std::uint64_t seed, std::int64_t i, std::int64_t j) {
  const std::uint64_t index =
      (static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull) ^ static_cast<std::uint64_t>(j);
  auto random = robot::makeRandomStream(seed, "floor-tile", index);
  return std::uniform_real_distribution<double>(-1.0, 1.0)(random);
}

void addTiles(std::vector<FloorMark>& marks, const SceneRealism& realism, world::Point2 low) {
  const double tile = realism.tile_size_mm;
  const double half_grout = realism.grout_width_mm / 2.0;
  const double x_end = low.x_mm + kFloorPatternChunkMm;
  const double y_end = low.y_mm + kFloorPatternChunkMm;
  // The tiles whose lower-left corner lies in the chunk: their shade, and the grout along their
  // lower and left edges, over their whole length.
  const auto first_i = static_cast<std::int64_t>(std::ceil(low.x_mm / tile));
  const auto first_j = static_cast<std::int64_t>(std::ceil(low.y_mm / tile));
  const double grout_factor = 1.0 - realism.grout_darkness;
  for (std::int64_t i = first_i; i * tile < x_end; ++i) {
    for (std::int64_t j = first_j; j * tile < y_end; ++j) {
      const double x0 = i * tile;
      const double y0 = j * tile;
      const double shade = tileShade(realism.floor_seed, i, j);
      if (realism.floor_contrast > 0.0 && std::abs(shade) > kTileShadeThreshold) {
        marks.push_back(rectangleMark(x0 + half_grout, y0 + half_grout, x0 + tile - half_grout,
                                      y0 + tile - half_grout, 1.0 + realism.floor_contrast * shade,
                                      kFloorBroadMarkZMm));
      }
      if (half_grout > 0.0 && grout_factor < 1.0) {
        marks.push_back(rectangleMark(x0 - half_grout, y0 - half_grout, x0 + tile - half_grout,
                                      y0 + half_grout, grout_factor, kFloorFineMarkZMm));
        marks.push_back(rectangleMark(x0 - half_grout, y0 + half_grout, x0 + half_grout,
                                      y0 + tile - half_grout, grout_factor, kFloorFineMarkZMm));
      }
    }
  }
}

}  // namespace

std::vector<FloorPatternChunk> buildFloorPattern(const SceneRealism& realism, world::Point2 min,
                                                 world::Point2 max) {
  std::vector<FloorPatternChunk> chunks;
  if (realism.floor_texture == FloorTexture::kFlat || max.x_mm <= min.x_mm ||
      max.y_mm <= min.y_mm) {
    return chunks;
  }
  // At most kMaxFloorPatternChunks, centred on the bounds.
  const int side = static_cast<int>(std::sqrt(static_cast<double>(kMaxFloorPatternChunks)));
  const double center_x = (min.x_mm + max.x_mm) / 2.0;
  const double center_y = (min.y_mm + max.y_mm) / 2.0;
  const double half_mm = side * kFloorPatternChunkMm / 2.0;
  const double x_begin = std::max(min.x_mm, center_x - half_mm);
  const double y_begin = std::max(min.y_mm, center_y - half_mm);
  const double x_end = std::min(max.x_mm, center_x + half_mm);
  const double y_end = std::min(max.y_mm, center_y + half_mm);
  // Chunks on a grid through the origin, so a mark's place does not depend on the bounds.
  const auto first_x = static_cast<std::int64_t>(std::floor(x_begin / kFloorPatternChunkMm));
  const auto first_y = static_cast<std::int64_t>(std::floor(y_begin / kFloorPatternChunkMm));
  for (std::int64_t cx = first_x; cx * kFloorPatternChunkMm < x_end; ++cx) {
    for (std::int64_t cy = first_y; cy * kFloorPatternChunkMm < y_end; ++cy) {
      const world::Point2 low{cx * kFloorPatternChunkMm, cy * kFloorPatternChunkMm};
      FloorPatternChunk chunk;
      const std::uint64_t index =
          (static_cast<std::uint64_t>(cx) * 0x9E3779B97F4A7C15ull) ^ static_cast<std::uint64_t>(cy);
      auto random = robot::makeRandomStream(realism.floor_seed, "floor-pattern", index);
      switch (realism.floor_texture) {
        case FloorTexture::kLinoleum:
          addMarks(chunk.marks, kLinoleumBlotches, realism.floor_contrast, low, random);
          addMarks(chunk.marks, kLinoleumFlecks, realism.floor_contrast, low, random);
          break;
        case FloorTexture::kConcrete:
          addMarks(chunk.marks, kConcreteBlotches, realism.floor_contrast, low, random);
          addMarks(chunk.marks, kConcreteGrit, realism.floor_contrast, low, random);
          break;
        case FloorTexture::kTiles: addTiles(chunk.marks, realism, low); break;
        case FloorTexture::kFlat: break;
      }
      if (!chunk.marks.empty()) {
        chunks.push_back(std::move(chunk));
      }
    }
  }
  return chunks;
}

}  // namespace speedy::render
