#include "scene_mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "scene_realism_floor.hpp"
#include "speedy/robot/random_stream.hpp"

namespace speedy::render {

namespace {

struct Vec3 {
  double x, y, z;
};

class MeshBuilder {
 public:
  explicit MeshBuilder(SceneMesh& mesh) : mesh_(mesh), vertices_(mesh.vertices) {}

  // Groups the vertices added since the last call into one object (nothing when there are none).
  void endObject() {
    const int end = static_cast<int>(vertices_.size());
    if (end == object_start_) {
      return;
    }
    float min_x = vertices_[object_start_].position_mm[0];
    float max_x = min_x;
    float min_y = vertices_[object_start_].position_mm[1];
    float max_y = min_y;
    for (int i = object_start_; i < end; ++i) {
      min_x = std::min(min_x, vertices_[i].position_mm[0]);
      max_x = std::max(max_x, vertices_[i].position_mm[0]);
      min_y = std::min(min_y, vertices_[i].position_mm[1]);
      max_y = std::max(max_y, vertices_[i].position_mm[1]);
    }
    SceneObject object;
    object.first_vertex = object_start_;
    object.vertex_count = end - object_start_;
    object.center = {(min_x + max_x) / 2.0, (min_y + max_y) / 2.0};
    object.radius_mm = std::hypot(max_x - min_x, max_y - min_y) / 2.0 + 1.0;
    mesh_.objects.push_back(object);
    object_start_ = end;
  }

  // A planar quad a-b-c-d (counter-clockwise seen from the side `normal` points to).
  void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& normal,
            world::RgbColor color, ObjectId id) {
    for (const Vec3* corner : {&a, &b, &c, &a, &c, &d}) {
      SceneVertex vertex{};
      vertex.position_mm[0] = static_cast<float>(corner->x);
      vertex.position_mm[1] = static_cast<float>(corner->y);
      vertex.position_mm[2] = static_cast<float>(corner->z);
      vertex.normal[0] = static_cast<float>(normal.x);
      vertex.normal[1] = static_cast<float>(normal.y);
      vertex.normal[2] = static_cast<float>(normal.z);
      vertex.color[0] = color.r / 255.0f;
      vertex.color[1] = color.g / 255.0f;
      vertex.color[2] = color.b / 255.0f;
      vertex.object_id = static_cast<float>(id);
      vertices_.push_back(vertex);
    }
  }

  // A flat rectangle facing up at height z_mm.
  void flat(const world::OrientedBox& box, double z_mm, world::RgbColor color, ObjectId id) {
    if (box.length_mm <= 0.0 || box.width_mm <= 0.0) {
      return;
    }
    const auto c = box.corners();
    quad({c[0].x_mm, c[0].y_mm, z_mm}, {c[1].x_mm, c[1].y_mm, z_mm}, {c[2].x_mm, c[2].y_mm, z_mm},
         {c[3].x_mm, c[3].y_mm, z_mm}, {0, 0, 1}, color, id);
  }

  // A flat convex polygon facing up at height z_mm, its corners counter-clockwise seen from
  // above: a fan of triangles.
  void flatPolygon(const std::vector<world::Point2>& corners, double z_mm, world::RgbColor color,
                   ObjectId id) {
    for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
      for (const world::Point2* corner : {&corners[0], &corners[i], &corners[i + 1]}) {
        SceneVertex vertex{};
        vertex.position_mm[0] = static_cast<float>(corner->x_mm);
        vertex.position_mm[1] = static_cast<float>(corner->y_mm);
        vertex.position_mm[2] = static_cast<float>(z_mm);
        vertex.normal[2] = 1.0f;
        vertex.color[0] = color.r / 255.0f;
        vertex.color[1] = color.g / 255.0f;
        vertex.color[2] = color.b / 255.0f;
        vertex.object_id = static_cast<float>(id);
        vertices_.push_back(vertex);
      }
    }
  }

  // A box standing on its footprint from bottom_mm to top_mm: four sides and the top.
  void box(const world::OrientedBox& footprint, double bottom_mm, double top_mm,
           world::RgbColor color, ObjectId id) {
    if (footprint.length_mm <= 0.0 || footprint.width_mm <= 0.0 || top_mm <= bottom_mm) {
      return;
    }
    flat(footprint, top_mm, color, id);
    const auto c = footprint.corners();  // counter-clockwise seen from above
    for (std::size_t i = 0; i < c.size(); ++i) {
      const world::Point2& p = c[i];
      const world::Point2& q = c[(i + 1) % c.size()];
      side(p, q, bottom_mm, top_mm, color, id);
    }
  }

  // A vertical face over the floor segment p->q, facing to the right of p->q (outwards for a
  // counter-clockwise outline).
  void side(world::Point2 p, world::Point2 q, double bottom_mm, double top_mm,
            world::RgbColor color, ObjectId id) {
    const double dx = q.x_mm - p.x_mm;
    const double dy = q.y_mm - p.y_mm;
    const double length = std::hypot(dx, dy);
    if (length <= 0.0) {
      return;
    }
    const Vec3 normal{dy / length, -dx / length, 0.0};
    quad({p.x_mm, p.y_mm, bottom_mm}, {q.x_mm, q.y_mm, bottom_mm}, {q.x_mm, q.y_mm, top_mm},
         {p.x_mm, p.y_mm, top_mm}, normal, color, id);
  }

 private:
  SceneMesh& mesh_;
  std::vector<SceneVertex>& vertices_;
  int object_start_ = 0;
};

void include(FloorBounds& bounds, world::Point2 point) {
  bounds.min.x_mm = std::min(bounds.min.x_mm, point.x_mm);
  bounds.min.y_mm = std::min(bounds.min.y_mm, point.y_mm);
  bounds.max.x_mm = std::max(bounds.max.x_mm, point.x_mm);
  bounds.max.y_mm = std::max(bounds.max.y_mm, point.y_mm);
}

void include(FloorBounds& bounds, const world::OrientedBox& box) {
  for (const world::Point2& corner : box.corners()) {
    include(bounds, corner);
  }
}

// The two halves of `box` left when a gap `gap_mm` wide is cut out of its middle, across its
// width (local y axis).
std::array<world::OrientedBox, 2> splitAcross(const world::OrientedBox& box, double gap_mm) {
  const double half_width_mm = (box.width_mm - gap_mm) / 2.0;
  const double across_rad = (box.heading_deg + 90.0) * std::numbers::pi / 180.0;
  std::array<world::OrientedBox, 2> halves = {box, box};
  for (int side = 0; side < 2; ++side) {
    const double offset_mm = (side == 0 ? 1.0 : -1.0) * (gap_mm + half_width_mm) / 2.0;
    halves[side].center.x_mm += offset_mm * std::cos(across_rad);
    halves[side].center.y_mm += offset_mm * std::sin(across_rad);
    halves[side].width_mm = half_width_mm;
  }
  return halves;
}

// The pieces of `box` left when a gap `gap_mm` long, centred `position` of the way along its
// length (local x axis), is cut out; a piece of no length is left out.
std::vector<world::OrientedBox> splitAlong(const world::OrientedBox& box, double position,
                                           double gap_mm) {
  const double start_mm = -box.length_mm / 2.0;
  const double end_mm = box.length_mm / 2.0;
  const double gap_center_mm = start_mm + position * box.length_mm;
  const double gap_begin_mm = std::clamp(gap_center_mm - gap_mm / 2.0, start_mm, end_mm);
  const double gap_end_mm = std::clamp(gap_center_mm + gap_mm / 2.0, start_mm, end_mm);
  const double along_rad = box.heading_deg * std::numbers::pi / 180.0;
  std::vector<world::OrientedBox> pieces;
  for (const auto& [from_mm, to_mm] : {std::pair{start_mm, gap_begin_mm}, {gap_end_mm, end_mm}}) {
    if (to_mm - from_mm <= 0.0) {
      continue;
    }
    world::OrientedBox piece = box;
    const double middle_mm = (from_mm + to_mm) / 2.0;
    piece.center.x_mm += middle_mm * std::cos(along_rad);
    piece.center.y_mm += middle_mm * std::sin(along_rad);
    piece.length_mm = to_mm - from_mm;
    pieces.push_back(piece);
  }
  return pieces;
}

// The green rectangle's outline, counter-clockwise, with the torn corner cut off: the corner
// replaced by the two points `torn_mm` from it along its edges (at most 90 % of either edge).
std::vector<world::Point2> tornOutline(const world::OrientedBox& box, double torn_mm,
                                       int corner_index) {
  const auto c = box.corners();
  std::vector<world::Point2> outline;
  for (int i = 0; i < 4; ++i) {
    if (i != corner_index || torn_mm <= 0.0) {
      outline.push_back(c[i]);
      continue;
    }
    const world::Point2& corner = c[i];
    const world::Point2& previous = c[(i + 3) % 4];
    const world::Point2& next = c[(i + 1) % 4];
    const auto toward = [&corner, torn_mm](const world::Point2& other) {
      const double dx = other.x_mm - corner.x_mm;
      const double dy = other.y_mm - corner.y_mm;
      const double length = std::hypot(dx, dy);
      const double t = std::min(torn_mm, 0.9 * length) / length;
      return world::Point2{corner.x_mm + t * dx, corner.y_mm + t * dy};
    };
    outline.push_back(toward(previous));
    outline.push_back(toward(next));
  }
  return outline;
}

double polygonArea(const std::vector<world::Point2>& outline) {
  double twice_area = 0.0;
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const world::Point2& a = outline[i];
    const world::Point2& b = outline[(i + 1) % outline.size()];
    twice_area += a.x_mm * b.y_mm - b.x_mm * a.y_mm;
  }
  return std::abs(twice_area) / 2.0;
}

// Whether `point` is inside the convex, counter-clockwise `outline`.
bool insideConvex(const std::vector<world::Point2>& outline, world::Point2 point) {
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const world::Point2& a = outline[i];
    const world::Point2& b = outline[(i + 1) % outline.size()];
    if ((b.x_mm - a.x_mm) * (point.y_mm - a.y_mm) - (b.y_mm - a.y_mm) * (point.x_mm - a.x_mm) <
        0.0) {
      return false;
    }
  }
  return true;
}

std::vector<world::Point2> outlineOf(const world::OrientedBox& box) {
  const auto c = box.corners();
  return {c.begin(), c.end()};
}

// Scuffs on one tape: `count` octagons placed uniformly in `box` (tape stream `tape_index`),
// kept only when they lie wholly on the tape (inside one of `pieces`).
void addScuffs(MeshBuilder& mesh, const world::OrientedBox& box,
               const std::vector<std::vector<world::Point2>>& pieces, const SceneRealism& realism,
               std::uint64_t tape_index, double z_mm, world::RgbColor tape_color, ObjectId id) {
  auto random = robot::makeRandomStream(realism.wear_seed, "tape-scuffs", tape_index);
  const auto uniform = [&random](double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(random);
  };
  const double s = realism.scuff_strength;
  const auto mix = [s](std::uint8_t tape, std::uint8_t dirt) {
    return static_cast<std::uint8_t>(std::lround((1.0 - s) * tape + s * dirt));
  };
  const world::RgbColor color{mix(tape_color.r, scene_style::kScuffColor.r),
                              mix(tape_color.g, scene_style::kScuffColor.g),
                              mix(tape_color.b, scene_style::kScuffColor.b)};
  const double heading_rad = box.heading_deg * std::numbers::pi / 180.0;
  const double ch = std::cos(heading_rad);
  const double sh = std::sin(heading_rad);
  for (int i = 0; i < realism.scuff_count; ++i) {
    // Every draw is made for every scuff, so scuff i's place does not depend on the tape's size.
    const double along = uniform(-0.5, 0.5);
    const double across = uniform(-0.5, 0.5);
    const double radius_mm =
        std::min(realism.scuff_size_mm * uniform(0.6, 1.2), box.width_mm * 0.9) / 2.0;
    const double turn_rad = uniform(0.0, std::numbers::pi);
    const double stretch = uniform(0.5, 1.0);
    const double local_x = along * (box.length_mm - 2.0 * radius_mm);
    const double local_y = across * (box.width_mm - 2.0 * radius_mm);
    const world::Point2 center{box.center.x_mm + ch * local_x - sh * local_y,
                               box.center.y_mm + sh * local_x + ch * local_y};
    std::vector<world::Point2> octagon;
    for (int k = 0; k < 8; ++k) {
      const double angle = k * std::numbers::pi / 4.0;
      const double u = radius_mm * std::cos(angle);
      const double v = radius_mm * stretch * std::sin(angle);
      octagon.push_back({center.x_mm + std::cos(turn_rad) * u - std::sin(turn_rad) * v,
                         center.y_mm + std::sin(turn_rad) * u + std::cos(turn_rad) * v});
    }
    const bool on_tape = std::any_of(pieces.begin(), pieces.end(), [&octagon](const auto& piece) {
      return std::all_of(octagon.begin(), octagon.end(),
                         [&piece](world::Point2 p) { return insideConvex(piece, p); });
    });
    if (on_tape) {
      mesh.flatPolygon(octagon, z_mm, color, id);
    }
  }
}

}  // namespace

world::RgbColor shiftedColor(world::RgbColor color, const TapeColorShift& shift) {
  if (shift == TapeColorShift{}) {
    return color;
  }
  const double r = color.r / 255.0;
  const double g = color.g / 255.0;
  const double b = color.b / 255.0;
  const double high = std::max({r, g, b});
  const double low = std::min({r, g, b});
  const double chroma = high - low;
  double hue_deg = 0.0;
  if (chroma > 0.0) {
    if (high == r) {
      hue_deg = 60.0 * std::fmod((g - b) / chroma + 6.0, 6.0);
    } else if (high == g) {
      hue_deg = 60.0 * ((b - r) / chroma + 2.0);
    } else {
      hue_deg = 60.0 * ((r - g) / chroma + 4.0);
    }
  }
  const double saturation = high > 0.0 ? chroma / high : 0.0;
  hue_deg = std::fmod(hue_deg + shift.hue_shift_deg + 360.0, 360.0);
  const double new_saturation = std::clamp(saturation * shift.saturation_scale, 0.0, 1.0);
  const double value = std::clamp(high * shift.value_scale, 0.0, 1.0);
  const double new_chroma = value * new_saturation;
  const double x = new_chroma * (1.0 - std::abs(std::fmod(hue_deg / 60.0, 2.0) - 1.0));
  const double m = value - new_chroma;
  double rgb[3] = {};
  const int sector = std::min(5, static_cast<int>(hue_deg / 60.0));
  static constexpr int kChroma[6] = {0, 1, 1, 2, 2, 0};  // which channel carries the chroma
  static constexpr int kSecond[6] = {1, 0, 2, 1, 0, 2};  // which carries x
  rgb[kChroma[sector]] = new_chroma;
  rgb[kSecond[sector]] = x;
  const auto level = [m](double channel) {
    return static_cast<std::uint8_t>(std::clamp(std::lround((channel + m) * 255.0), 0L, 255L));
  };
  return {level(rgb[0]), level(rgb[1]), level(rgb[2])};
}

FloorBounds labBounds(const world::LabMap& map) {
  FloorBounds bounds{map.min_pos, map.max_pos};
  for (const world::Segment& wall : map.walls) {
    include(bounds, wall.a);
    include(bounds, wall.b);
  }
  for (const world::BoxObstacle& obstacle : map.obstacles) {
    include(bounds, obstacle.footprint);
  }
  for (const world::Distractor& distractor : map.distractors) {
    include(bounds, distractor.footprint);
  }
  if (map.green) {
    include(bounds, map.green->area);
  }
  if (map.yellow) {
    include(bounds, map.yellow->start);
    include(bounds, map.yellow->end);
  }
  if (map.dock) {
    include(bounds, map.dock->base);
    include(bounds, world::Point2{map.dock->contact_pose.x_mm, map.dock->contact_pose.y_mm});
  }
  return bounds;
}

SceneMesh buildSceneMesh(const world::LabMap& map, const SceneRealism& realism) {
  using namespace scene_style;
  SceneMesh scene;
  MeshBuilder mesh(scene);

  // Walls are ARIA line segments with no thickness: one face on each side, in pieces.
  for (const world::Segment& wall : map.walls) {
    const double length = std::hypot(wall.b.x_mm - wall.a.x_mm, wall.b.y_mm - wall.a.y_mm);
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / kWallPieceMm)));
    for (int i = 0; i < pieces; ++i) {
      const auto at = [&wall, pieces](int k) {
        const double t = static_cast<double>(k) / pieces;
        return world::Point2{wall.a.x_mm + t * (wall.b.x_mm - wall.a.x_mm),
                             wall.a.y_mm + t * (wall.b.y_mm - wall.a.y_mm)};
      };
      mesh.side(at(i), at(i + 1), 0.0, kWallHeightMm, kWallColor, ObjectId::kWall);
      mesh.side(at(i + 1), at(i), 0.0, kWallHeightMm, kWallColor, ObjectId::kWall);
      mesh.endObject();
    }
  }
  for (const world::BoxObstacle& obstacle : map.obstacles) {
    mesh.box(obstacle.footprint, 0.0, obstacle.height_mm, obstacle.color, ObjectId::kObstacle);
    mesh.endObject();
  }
  for (const world::Distractor& distractor : map.distractors) {
    if (distractor.height_mm > 0.0) {
      mesh.box(distractor.footprint, 0.0, distractor.height_mm, distractor.color,
               ObjectId::kDistractor);
    } else {
      mesh.flat(distractor.footprint, kFlatDistractorZMm, distractor.color, ObjectId::kDistractor);
    }
    mesh.endObject();
  }
  if (map.yellow) {
    world::OrientedBox strip = map.yellow->asBox();
    strip.width_mm *= realism.tape_width_scale;
    const world::RgbColor color = shiftedColor(map.yellow->color, realism.yellow_color);
    std::vector<std::vector<world::Point2>> pieces;
    for (const world::OrientedBox& piece :
         realism.strip_gap_mm > 0.0
             ? splitAlong(strip, realism.strip_gap_position, realism.strip_gap_mm)
             : std::vector<world::OrientedBox>{strip}) {
      mesh.flat(piece, kYellowTapeZMm, color, ObjectId::kYellowTape);
      pieces.push_back(outlineOf(piece));
    }
    addScuffs(mesh, strip, pieces, realism, 0, kYellowScuffZMm, color, ObjectId::kYellowTape);
    mesh.endObject();
  }
  if (map.green) {
    world::OrientedBox area = map.green->area;
    area.heading_deg += realism.green_rotation_deg;
    const world::RgbColor color = shiftedColor(map.green->color, realism.green_color);
    std::vector<world::Point2> outline = outlineOf(area);
    if (realism.torn_corner_mm > 0.0) {
      outline = tornOutline(area, realism.torn_corner_mm, realism.torn_corner_index);
      mesh.flatPolygon(outline, kGreenTapeZMm, color, ObjectId::kGreenTape);
      scene.green_area_mm2 = polygonArea(outline);
    } else {
      mesh.flat(area, kGreenTapeZMm, color, ObjectId::kGreenTape);
      scene.green_area_mm2 = area.length_mm * area.width_mm;
    }
    addScuffs(mesh, area, {outline}, realism, 1, kGreenScuffZMm, color, ObjectId::kGreenTape);
    mesh.endObject();
  }
  if (map.dock) {
    const world::DockStation& dock = *map.dock;
    for (const world::OrientedBox& guide : dock.guides) {
      mesh.box(guide, 0.0, kGuideHeightMm, kGuideColor, ObjectId::kDock);
    }
    for (const world::OrientedBox& end_stop : dock.end_stops) {
      mesh.box(end_stop, 0.0, dock.end_stop_size_mm, kEndStopColor, ObjectId::kDock);
    }
    // The station body stands on two side blocks with an open slot between them, as wide as the
    // contact pad: the yellow strip runs on under the station and the webcam of a docked robot
    // still sees it in its bottom band (the original docked on the strip being in view up to the
    // stall).
    for (const world::OrientedBox& block :
         splitAcross(dock.base, std::min(dock.contact_pad_width_mm, dock.base.width_mm))) {
      mesh.box(block, 0.0, kDockBaseHeightMm, kDockBaseColor, ObjectId::kDock);
    }
    // The two charging contacts (+ and -) sit either side of the strip, so neither hides it.
    for (const world::OrientedBox& pad :
         splitAcross(dock.contacts, std::min(kContactGapMm, dock.contacts.width_mm / 2.0))) {
      mesh.box(pad, kContactBottomMm, kContactTopMm, kContactColor, ObjectId::kDock);
    }
    mesh.endObject();
  }
  const FloorBounds bounds = labBounds(map);
  for (const FloorPatternChunk& chunk : buildFloorPattern(realism, bounds.min, bounds.max)) {
    for (const FloorMark& mark : chunk.marks) {
      const auto level = [&mark](std::uint8_t channel) {
        return static_cast<std::uint8_t>(std::clamp(std::lround(channel * mark.factor), 0L, 255L));
      };
      mesh.flatPolygon(mark.outline, mark.z_mm,
                       {level(kFloorColor.r), level(kFloorColor.g), level(kFloorColor.b)},
                       ObjectId::kFloor);
    }
    mesh.endObject();
  }
  return scene;
}

}  // namespace speedy::render
