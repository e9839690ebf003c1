#include "floor_light_field.hpp"

#include <algorithm>
#include <cmath>

#include "light_sources.hpp"
#include "scene_mesh.hpp"

namespace speedy::render {

namespace {

// A cell whose corners all change the light by less than this is left out (the decal's own 8-bit
// rounding is of that order).
constexpr double kNegligibleChange = 0.004;

bool spotOn(const Lighting& lighting) { return lighting.spot_intensity > 0.0; }
bool shadowsOn(const Lighting& lighting) {
  return lighting.shadow_count > 0 && lighting.shadow_darkness > 0.0;
}

}  // namespace

bool sameFloorLight(const Lighting& a, const Lighting& b) {
  if (spotOn(a) != spotOn(b) || shadowsOn(a) != shadowsOn(b)) {
    return false;
  }
  const bool same_spot =
      !spotOn(a) || (a.spot_intensity == b.spot_intensity && a.spot_cone_deg == b.spot_cone_deg);
  const bool same_shadows =
      !shadowsOn(a) ||
      (a.seed == b.seed && a.shadow_count == b.shadow_count &&
       a.shadow_darkness == b.shadow_darkness && a.shadow_size_mm == b.shadow_size_mm);
  return same_spot && same_shadows;
}

FloorLightField buildFloorLightField(const world::LabMap& map, const Lighting& lighting,
                                     const SceneRealism& realism) {
  FloorLightField field;
  const FloorBounds bounds = labBounds(map);
  const double width_mm = bounds.max.x_mm - bounds.min.x_mm;
  const double height_mm = bounds.max.y_mm - bounds.min.y_mm;
  const std::vector<FurnitureShadow> furniture =
      furnitureShadows(map, realism.furniture_shadow_darkness);
  if ((!spotOn(lighting) && !shadowsOn(lighting) && furniture.empty()) || width_mm <= 0.0 ||
      height_mm <= 0.0) {
    return field;
  }
  const SpotLamp lamp = spotLamp(map, lighting, realism);
  const std::vector<ShadowPatch> patches =
      shadowsOn(lighting) ? shadowPatches(map, lighting) : std::vector<ShadowPatch>{};

  // Furniture shadows' penumbrae (light_sources.cpp) are 100 mm wide or more for anything 240 mm
  // high or more: the coarsest cells do.
  const double wanted_cell_mm =
      shadowsOn(lighting)
          ? std::clamp(lighting.shadow_size_mm / 10.0, kLightFieldMinCellMm, kLightFieldMaxCellMm)
          : kLightFieldMaxCellMm;
  const double cell_mm =
      std::max(wanted_cell_mm, std::sqrt(width_mm * height_mm / kLightFieldMaxPoints) * 1.01);
  field.cell_mm = cell_mm;
  const int cells_x = static_cast<int>(std::ceil(width_mm / cell_mm));
  const int cells_y = static_cast<int>(std::ceil(height_mm / cell_mm));
  // The light factors at every grid point, and whether they change the light noticeably.
  const int points_x = cells_x + 1;
  const int points_y = cells_y + 1;
  std::vector<std::array<float, 3>> half_factors(static_cast<std::size_t>(points_x) * points_y);
  std::vector<bool> changes(half_factors.size());
  for (int iy = 0; iy < points_y; ++iy) {
    for (int ix = 0; ix < points_x; ++ix) {
      const world::Point2 point{bounds.min.x_mm + ix * cell_mm, bounds.min.y_mm + iy * cell_mm};
      std::array<double, 3> factor = {1.0, 1.0, 1.0};
      if (spotOn(lighting)) {
        const std::array<double, 3> extra = spotLight(lamp, point);
        for (int c = 0; c < 3; ++c) {
          factor[c] += extra[c];
        }
      }
      double transmission = 1.0;
      for (const ShadowPatch& patch : patches) {
        transmission *= shadowTransmission(patch, point);
      }
      for (const FurnitureShadow& shadow : furniture) {
        transmission *= furnitureTransmission(shadow, point);
      }
      const std::size_t index = static_cast<std::size_t>(iy) * points_x + ix;
      bool changed = false;
      for (int c = 0; c < 3; ++c) {
        const double value = std::clamp(factor[c] * transmission, 0.0, 2.0);
        half_factors[index][c] = static_cast<float>(value / 2.0);
        changed = changed || std::abs(value - 1.0) >= kNegligibleChange;
      }
      changes[index] = changed;
    }
  }

  // Cells grouped by tile, each tile with its own block of vertices (shared edges repeated), so
  // that a frame draws, and transforms, only the tiles near the camera.
  const int tiles_x = (cells_x + kLightFieldTileCells - 1) / kLightFieldTileCells;
  const int tiles_y = (cells_y + kLightFieldTileCells - 1) / kLightFieldTileCells;
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      const int cx_begin = tx * kLightFieldTileCells;
      const int cy_begin = ty * kLightFieldTileCells;
      const int cx_end = std::min(cells_x, cx_begin + kLightFieldTileCells);
      const int cy_end = std::min(cells_y, cy_begin + kLightFieldTileCells);
      const int tile_points_x = cx_end - cx_begin + 1;
      const auto first_vertex = static_cast<std::uint32_t>(field.vertices.size());
      FloorLightField::Tile tile;
      tile.first_index = static_cast<std::uint32_t>(field.indices.size());
      for (int cy = cy_begin; cy < cy_end; ++cy) {
        for (int cx = cx_begin; cx < cx_end; ++cx) {
          const auto grid = [points_x](int x, int y) {
            return static_cast<std::size_t>(y) * points_x + x;
          };
          if (!changes[grid(cx, cy)] && !changes[grid(cx + 1, cy)] &&
              !changes[grid(cx + 1, cy + 1)] && !changes[grid(cx, cy + 1)]) {
            continue;
          }
          const auto local = [&](int x, int y) {
            return first_vertex +
                   static_cast<std::uint32_t>((y - cy_begin) * tile_points_x + (x - cx_begin));
          };
          const std::uint32_t a = local(cx, cy);
          const std::uint32_t b = local(cx + 1, cy);
          const std::uint32_t c = local(cx + 1, cy + 1);
          const std::uint32_t d = local(cx, cy + 1);
          // Counter-clockwise seen from above, like every floor-facing surface.
          field.indices.insert(field.indices.end(), {a, b, c, a, c, d});
        }
      }
      tile.index_count = static_cast<std::uint32_t>(field.indices.size()) - tile.first_index;
      if (tile.index_count == 0) {
        continue;
      }
      for (int y = cy_begin; y <= cy_end; ++y) {
        for (int x = cx_begin; x <= cx_end; ++x) {
          FloorLightField::Vertex vertex{};
          vertex.position_mm[0] = static_cast<float>(bounds.min.x_mm + x * cell_mm);
          vertex.position_mm[1] = static_cast<float>(bounds.min.y_mm + y * cell_mm);
          vertex.position_mm[2] = static_cast<float>(kLightFieldZMm);
          const std::array<float, 3>& half =
              half_factors[static_cast<std::size_t>(y) * points_x + x];
          std::copy(half.begin(), half.end(), vertex.half_factor);
          field.vertices.push_back(vertex);
        }
      }
      tile.min = {bounds.min.x_mm + cx_begin * cell_mm, bounds.min.y_mm + cy_begin * cell_mm};
      tile.max = {bounds.min.x_mm + cx_end * cell_mm, bounds.min.y_mm + cy_end * cell_mm};
      field.tiles.push_back(tile);
    }
  }
  return field;
}

}  // namespace speedy::render
