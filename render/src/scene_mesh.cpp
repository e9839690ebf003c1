#include "scene_mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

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

}  // namespace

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

SceneMesh buildSceneMesh(const world::LabMap& map) {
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
    mesh.flat(map.yellow->asBox(), kYellowTapeZMm, map.yellow->color, ObjectId::kYellowTape);
    mesh.endObject();
  }
  if (map.green) {
    mesh.flat(map.green->area, kGreenTapeZMm, map.green->color, ObjectId::kGreenTape);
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
  return scene;
}

}  // namespace speedy::render
