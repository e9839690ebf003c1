#pragma once
// The procedural floor textures of SceneRealism (linoleum, tiles, concrete): a repeating square
// of light factors, generated in code from the realism's floor seed, that the floor pass
// multiplies onto the floor's colour. Pure arithmetic, no GL, so it can be tested alone.

#include <cstdint>
#include <vector>

#include "speedy/render/scene_realism.hpp"

namespace speedy::render {

// Texels a side of the pattern (2 mm a texel over the default period).
inline constexpr int kFloorPatternTexels = 1024;
// The pattern's period on the floor when it is not tiles (tiles: a whole number of tiles near it).
inline constexpr double kFloorPatternPeriodMm = 2048.0;

struct FloorPattern {
  int texels = 0;          // a side; the pattern is texels x texels, row-major, x fastest
  double period_mm = 0.0;  // the floor length one side covers; the pattern repeats beyond
  // The light factor per texel divided by factor_scale, as 0..255 (the floor pass multiplies it
  // back): 2 for patterns (factors 0..2), 1 for the flat floor (so that 255 is exactly 1).
  std::vector<std::uint8_t> scaled_factor;
  double factor_scale = 2.0;
};

// The pattern of `realism`'s floor texture; for FloorTexture::kFlat a single texel of factor 1.
FloorPattern buildFloorPattern(const SceneRealism& realism);

}  // namespace speedy::render
