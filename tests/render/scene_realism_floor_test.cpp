// The procedural floor patterns (render/src/scene_realism_floor.hpp): seeded, placed on a grid
// through the map's origin (so a mark does not move when the bounds do), tiles' grout where the
// tile edges lie, and the marks' brightness around the floor's colour by the contrast.

#include "../../render/src/scene_realism_floor.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace speedy::render {
namespace {

SceneRealism textured(FloorTexture texture, std::uint64_t seed = 4) {
  SceneRealism realism;
  realism.floor_texture = texture;
  realism.floor_contrast = 0.08;
  realism.floor_seed = seed;
  return realism;
}

bool sameMarks(const std::vector<FloorPatternChunk>& a, const std::vector<FloorPatternChunk>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].marks.size() != b[i].marks.size()) return false;
    for (std::size_t k = 0; k < a[i].marks.size(); ++k) {
      const FloorMark& p = a[i].marks[k];
      const FloorMark& q = b[i].marks[k];
      if (p.factor != q.factor || p.outline.size() != q.outline.size()) return false;
      for (std::size_t c = 0; c < p.outline.size(); ++c) {
        if (p.outline[c].x_mm != q.outline[c].x_mm || p.outline[c].y_mm != q.outline[c].y_mm) {
          return false;
        }
      }
    }
  }
  return true;
}

TEST(FloorPattern, FlatIsNoMarksAndEachTextureIsSeeded) {
  EXPECT_TRUE(buildFloorPattern(SceneRealism{}, {0, 0}, {5000, 4000}).empty());
  for (const FloorTexture texture :
       {FloorTexture::kLinoleum, FloorTexture::kTiles, FloorTexture::kConcrete}) {
    const auto a = buildFloorPattern(textured(texture), {0, 0}, {5000, 4000});
    EXPECT_EQ(a.size(), 20u) << floorTextureName(texture);  // 5 x 4 chunks of 1 m
    EXPECT_TRUE(sameMarks(a, buildFloorPattern(textured(texture), {0, 0}, {5000, 4000})));
    EXPECT_FALSE(sameMarks(a, buildFloorPattern(textured(texture, 5), {0, 0}, {5000, 4000})))
        << floorTextureName(texture);
  }
}

TEST(FloorPattern, AChunksMarksDoNotDependOnTheBounds) {
  const SceneRealism realism = textured(FloorTexture::kConcrete);
  // The chunk at (1000, 1000) .. (2000, 2000): the fifth of a 3 x 3 grid from the origin, and the
  // only one of bounds that cover just it.
  const auto wide = buildFloorPattern(realism, {0, 0}, {3000, 3000});
  const auto narrow = buildFloorPattern(realism, {1200, 1300}, {1800, 1700});
  ASSERT_EQ(wide.size(), 9u);
  ASSERT_EQ(narrow.size(), 1u);
  EXPECT_TRUE(sameMarks({wide[4]}, narrow));
}

TEST(FloorPattern, MarksVaryTheFloorByTheContrast) {
  for (const FloorTexture texture :
       {FloorTexture::kLinoleum, FloorTexture::kTiles, FloorTexture::kConcrete}) {
    SceneRealism realism = textured(texture);
    realism.grout_darkness = 0.0;  // tiles: only their shades
    double largest = 0.0;
    for (const FloorPatternChunk& chunk : buildFloorPattern(realism, {0, 0}, {4000, 4000})) {
      for (const FloorMark& mark : chunk.marks) {
        largest = std::max(largest, std::abs(mark.factor - 1.0));
      }
    }
    EXPECT_GT(largest, 0.5 * realism.floor_contrast) << floorTextureName(texture);
    EXPECT_LE(largest, 1.5 * realism.floor_contrast + 1e-12) << floorTextureName(texture);
  }
}

TEST(FloorPattern, GroutLinesLieOnTheTileEdges) {
  SceneRealism realism = textured(FloorTexture::kTiles);
  realism.floor_contrast = 0.0;
  realism.tile_size_mm = 250.0;
  realism.grout_width_mm = 4.0;
  realism.grout_darkness = 0.3;
  int lines = 0;
  for (const FloorPatternChunk& chunk : buildFloorPattern(realism, {0, 0}, {2000, 2000})) {
    for (const FloorMark& mark : chunk.marks) {
      ASSERT_DOUBLE_EQ(mark.factor, 0.7);
      ASSERT_EQ(mark.outline.size(), 4u);
      const double width = mark.outline[2].x_mm - mark.outline[0].x_mm;
      const double height = mark.outline[2].y_mm - mark.outline[0].y_mm;
      // A line 4 mm wide centred on a multiple of 250 mm, across x or across y.
      const bool across_y = std::abs(height - 4.0) < 1e-9;
      const double middle = across_y ? (mark.outline[0].y_mm + mark.outline[2].y_mm) / 2.0
                                     : (mark.outline[0].x_mm + mark.outline[2].x_mm) / 2.0;
      EXPECT_TRUE(across_y || std::abs(width - 4.0) < 1e-9);
      EXPECT_NEAR(std::remainder(middle, 250.0), 0.0, 1e-9);
      ++lines;
    }
  }
  EXPECT_EQ(lines, 2 * 8 * 8);  // two edges of each of the 8 x 8 tiles
}

}  // namespace
}  // namespace speedy::render
