#pragma once
// The lamp's pool of light and the shadow patches as one field of light factors on the floor,
// sampled on a grid and drawn as a multiplicative decal over the floor-level surfaces (floor, tape,
// flat distractors). Gouraud-interpolated between grid points, it is soft by construction and costs
// only the pixels it covers, where a per-pixel shader over the whole floor would cost a full-screen
// pass. Standing objects are not lit by the lamp nor darkened by the patches (a simplification).

#include <array>
#include <cstdint>
#include <vector>

#include "speedy/render/lighting.hpp"
#include "speedy/render/scene_realism.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::render {

// Grid spacing: fine enough for the softest shadow edges (a tenth of the patch size), never finer
// than the minimum (vertices cost more than pixels here), never coarser than the maximum (the
// lamp's pool alone).
inline constexpr double kLightFieldMinCellMm = 40.0;
inline constexpr double kLightFieldMaxCellMm = 100.0;
// At most this many grid points (about 60 MB of light factors): a map far larger than a room (its
// bounds may reach 1 km) gets coarser cells instead of an unbounded grid; the lamp's light and the
// shadows' penumbrae vary little over a cell at that scale.
inline constexpr double kLightFieldMaxPoints = 4.0e6;
// Tiles of this many cells a side are culled against the view as a whole.
inline constexpr int kLightFieldTileCells = 8;
// The decal floats above every flat thing on the floor (see scene_style).
inline constexpr double kLightFieldZMm = 2.0;

struct FloorLightField {
  struct Vertex {
    float position_mm[3];
    // Half the light factor per channel (r, g, b): the decal is blended as
    // dst * (2 * src), so a factor of 0..2 fits the 0..1 of a colour.
    float half_factor[3];
  };
  struct Tile {
    world::Point2 min;
    world::Point2 max;
    std::uint32_t first_index = 0;
    std::uint32_t index_count = 0;
  };
  std::vector<Vertex> vertices;
  std::vector<std::uint32_t> indices;  // triangles of the cells that change the light
  std::vector<Tile> tiles;             // non-empty tiles only
  double cell_mm = 0.0;

  bool empty() const { return indices.empty(); }
};

// The field of `lighting`'s spot and shadows over `map`'s bounds, with the scene's furniture
// shadows and its lamp as it stands (SceneRealism::furniture_shadow_darkness, lamp_*); empty when
// none is on or the map has no bounds. Factors are clamped to 0..2.
FloorLightField buildFloorLightField(const world::LabMap& map, const Lighting& lighting,
                                     const SceneRealism& realism = {});

// Whether two lightings give the same field (so a built field can be kept).
bool sameFloorLight(const Lighting& a, const Lighting& b);

}  // namespace speedy::render
