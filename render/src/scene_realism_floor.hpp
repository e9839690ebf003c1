#pragma once
// The procedural floor patterns of SceneRealism (linoleum, tiles, concrete) as flat marks on the
// floor, generated in code from the realism's floor seed: grout lines and tile shades, flecks and
// blotches. They are geometry, not a texture: on llvmpipe a full-frame textured pass costs ten
// times a whole nominal frame, while marks cost only the pixels they cover (the rest of the
// floor is the cleared colour). Pure geometry, no GL, so it can be tested alone.

#include <vector>

#include "speedy/render/scene_realism.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::render {

// Marks are made in square chunks of this size (one culling unit each), over the lab's bounds,
// at most kMaxFloorPatternChunks of them (a huge map gets its pattern near its centre only).
inline constexpr double kFloorPatternChunkMm = 1000.0;
inline constexpr int kMaxFloorPatternChunks = 3600;
// Marks lie on the floor under everything else flat: broad ones (tile shades, blotches) below the
// fine ones (grout, flecks).
inline constexpr double kFloorBroadMarkZMm = 0.1;
inline constexpr double kFloorFineMarkZMm = 0.2;

struct FloorMark {
  std::vector<world::Point2> outline;  // convex, counter-clockwise seen from above
  double factor = 1.0;                 // of the floor's colour
  double z_mm = kFloorBroadMarkZMm;
};

struct FloorPatternChunk {
  std::vector<FloorMark> marks;
};

// The marks of `realism`'s floor texture over `bounds` (min, max); none for FloorTexture::kFlat.
std::vector<FloorPatternChunk> buildFloorPattern(const SceneRealism& realism, world::Point2 min,
                                                 world::Point2 max);

}  // namespace speedy::render
