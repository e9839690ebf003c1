#pragma once
// The lab as triangles, built once from a LabMap: what the GL pass draws, object by object so that
// a frame can skip what is out of view. Also the looks the map does not give (floor and wall
// colours, wall and station heights), as named constants. The floor itself is not in the mesh: the
// renderer clears to its colour (see lab_renderer.cpp).

#include <cstdint>
#include <vector>

#include "speedy/render/scene_realism.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::render {

// Which object a pixel shows: the value the object-id pass writes.
enum class ObjectId : std::uint8_t {
  kNothing = 0,  // unused: the camera never sees above the horizon, so the background is floor
  kFloor = 1,
  kGreenTape = 2,
  kYellowTape = 3,
  kDistractor = 4,
  kWall = 5,
  kObstacle = 6,
  kDock = 7,
};

struct SceneVertex {
  float position_mm[3];
  float normal[3];
  float color[3];  // 0..1, RGB
  float object_id;
};

// Looks of the scene that a map does not describe.
namespace scene_style {
inline constexpr world::RgbColor kFloorColor{126, 122, 114};   // grey-beige linoleum
inline constexpr world::RgbColor kWallColor{205, 203, 194};    // off-white plaster
inline constexpr world::RgbColor kGuideColor{178, 180, 186};   // aluminium rails
inline constexpr world::RgbColor kEndStopColor{45, 45, 48};    // black angle brackets
inline constexpr world::RgbColor kDockBaseColor{72, 78, 92};   // dark blue-grey station body
inline constexpr world::RgbColor kContactColor{176, 112, 62};  // copper contacts
// The camera never sees above its own height (400 mm), so wall and station heights only matter up
// to there; these are plausible values, not measurements.
inline constexpr double kWallHeightMm = 1000.0;
inline constexpr double kGuideHeightMm = 60.0;
inline constexpr double kDockBaseHeightMm = 250.0;
inline constexpr double kContactBottomMm = 40.0;
inline constexpr double kContactTopMm = 140.0;
// Gap between the two contact pads, over the yellow strip.
inline constexpr double kContactGapMm = 140.0;
// Flat things on the floor sit a little above it (and above each other), so the depth test keeps
// them in this order: floor < flat distractors < yellow strip < green rectangle.
inline constexpr double kFlatDistractorZMm = 0.5;
inline constexpr double kYellowTapeZMm = 1.0;
inline constexpr double kGreenTapeZMm = 1.5;
// Scuffs lie on their tape (SceneRealism::scuff_count), under the next thing up.
inline constexpr double kYellowScuffZMm = 1.25;
inline constexpr double kGreenScuffZMm = 1.75;
// What a scuff's colour fades towards (SceneRealism::scuff_strength): dark grey dirt.
inline constexpr world::RgbColor kScuffColor{62, 60, 57};
// Walls are cut into pieces of at most this length, so that a frame draws only the pieces near
// the camera.
inline constexpr double kWallPieceMm = 1000.0;
}  // namespace scene_style

// Surfaces below this height count as floor-level (shadow patches fall on them).
inline constexpr double kFloorLevelMaxZMm = 5.0;

struct FloorBounds {
  world::Point2 min;
  world::Point2 max;
};
// The lab's extent: the map bounds, widened to include every wall and object.
FloorBounds labBounds(const world::LabMap& map);

// One object's run of vertices, and a circle on the floor that contains it seen from above.
struct SceneObject {
  int first_vertex = 0;
  int vertex_count = 0;
  world::Point2 center;
  double radius_mm = 0.0;
};

struct SceneMesh {
  std::vector<SceneVertex> vertices;  // a triangle list: three vertices per triangle
  std::vector<SceneObject> objects;
  double green_area_mm2 = 0.0;  // the green tape's area as built (a torn corner is missing)
};

// Every surface of the map but the floor, counter-clockwise seen from outside. Walls are two-sided;
// boxes have no bottom face. The tape as `realism` alters it (colour, width, gap, torn corner,
// rotation, scuffs); with realism off, exactly the map's.
SceneMesh buildSceneMesh(const world::LabMap& map, const SceneRealism& realism = {});

// A tape colour moved by `shift` in HSV (the colour itself when the shift is none).
world::RgbColor shiftedColor(world::RgbColor color, const TapeColorShift& shift);

}  // namespace speedy::render
