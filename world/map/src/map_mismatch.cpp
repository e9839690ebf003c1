#include "speedy/world/map_mismatch.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <span>
#include <stdexcept>
#include <utility>

#include "convex_geometry.hpp"
#include "speedy/robot/random_stream.hpp"

namespace speedy::world {

namespace {

// Collinear: directions within this angle, the other segment's end within this of the line; a gap
// is open when its midpoint is farther than this from every wall.
constexpr double kCollinearDeg = 1.0;
constexpr double kOnLineMm = 20.0;
// The moved box is tested shrunk by this, so that furniture may stand flush against a wall or
// another piece as the map draws it.
constexpr double kTouchMm = 1.0;
constexpr double kBoxMinHeightMm = 300.0;
constexpr double kBoxMaxHeightMm = 600.0;

OrientedBox grown(OrientedBox box, double by_mm) {
  box.length_mm += 2.0 * by_mm;
  box.width_mm += 2.0 * by_mm;
  return box;
}

bool overlaps(const OrientedBox& a, const OrientedBox& b) {
  const std::array<Point2, 4> ca = a.corners();
  const std::array<Point2, 4> cb = b.corners();
  return geometry::convexOverlap(ca, cb);
}

bool overlaps(const OrientedBox& box, const Segment& segment) {
  const std::array<Point2, 4> corners = box.corners();
  const std::array<Point2, 2> ends = {segment.a, segment.b};
  return geometry::convexOverlap(corners, ends);
}

double distanceToSegment(Point2 p, const Segment& s) {
  const double dx = s.b.x_mm - s.a.x_mm;
  const double dy = s.b.y_mm - s.a.y_mm;
  const double length2 = dx * dx + dy * dy;
  double t = length2 > 0.0 ? ((p.x_mm - s.a.x_mm) * dx + (p.y_mm - s.a.y_mm) * dy) / length2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x_mm - (s.a.x_mm + t * dx), p.y_mm - (s.a.y_mm + t * dy));
}

double lengthOf(const Segment& s) { return std::hypot(s.b.x_mm - s.a.x_mm, s.b.y_mm - s.a.y_mm); }

// The distance between two convex polygons (a segment is a 2-vertex one), 0 when they overlap.
double distanceBetween(std::span<const Point2> a, std::span<const Point2> b) {
  if (geometry::convexOverlap(a, b)) return 0.0;
  double nearest = std::numeric_limits<double>::infinity();
  const auto vertices_to_edges = [&](std::span<const Point2> from, std::span<const Point2> to) {
    for (const Point2 vertex : from) {
      for (std::size_t i = 0; i < to.size(); ++i) {
        nearest = std::min(nearest, distanceToSegment(vertex, {to[i], to[(i + 1) % to.size()]}));
      }
    }
  };
  vertices_to_edges(a, b);
  vertices_to_edges(b, a);
  return nearest;
}

// The outlines of every solid of `world` but `self`: walls, furniture, the dock's solids.
std::vector<std::vector<Point2>> solidOutlines(const LabMap& world,
                                               const std::optional<MovedFurniture>& self) {
  std::vector<std::vector<Point2>> outlines;
  const auto add = [&](const OrientedBox& box) {
    const std::array<Point2, 4> corners = box.corners();
    outlines.emplace_back(corners.begin(), corners.end());
  };
  for (const Segment& wall : world.walls) {
    if (lengthOf(wall) >= 1.0) outlines.push_back({wall.a, wall.b});
  }
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    if (self && self->kind == MovedFurniture::Kind::kObstacle && self->index == i) continue;
    add(world.obstacles[i].footprint);
  }
  for (std::size_t i = 0; i < world.distractors.size(); ++i) {
    if (!world.distractors[i].solid) continue;
    if (self && self->kind == MovedFurniture::Kind::kDistractor && self->index == i) continue;
    add(world.distractors[i].footprint);
  }
  if (world.dock) {
    for (const OrientedBox& guide : world.dock->guides) add(guide);
    for (const OrientedBox& end_stop : world.dock->end_stops) add(end_stop);
    add(world.dock->base);
  }
  return outlines;
}

// True when `moved` keeps every passage `original` left: from each other solid at least
// kKeptPassageMm, or as far as the original stood when that was nearer.
bool keepsPassages(const std::vector<std::vector<Point2>>& others, const OrientedBox& original,
                   const OrientedBox& moved) {
  const std::array<Point2, 4> before = original.corners();
  const std::array<Point2, 4> after = moved.corners();
  for (const std::vector<Point2>& other : others) {
    const double kept_mm = std::min(distanceBetween(before, other), kKeptPassageMm);
    if (distanceBetween(after, other) < kept_mm - kTouchMm) return false;
  }
  return true;
}

// The solids of `world` a box must keep clear of: walls, furniture (but `self`), the dock's solids,
// each tested against `box`.
bool clearOfSolids(const LabMap& world, const OrientedBox& box,
                   const std::optional<MovedFurniture>& self) {
  for (const Segment& wall : world.walls) {
    if (lengthOf(wall) >= 1.0 && overlaps(box, wall)) return false;
  }
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    if (self && self->kind == MovedFurniture::Kind::kObstacle && self->index == i) continue;
    if (overlaps(box, world.obstacles[i].footprint)) return false;
  }
  for (std::size_t i = 0; i < world.distractors.size(); ++i) {
    if (!world.distractors[i].solid) continue;
    if (self && self->kind == MovedFurniture::Kind::kDistractor && self->index == i) continue;
    if (overlaps(box, world.distractors[i].footprint)) return false;
  }
  if (world.dock) {
    for (const OrientedBox& guide : world.dock->guides) {
      if (overlaps(box, guide)) return false;
    }
    for (const OrientedBox& end_stop : world.dock->end_stops) {
      if (overlaps(box, end_stop)) return false;
    }
    if (overlaps(box, world.dock->base)) return false;
  }
  return true;
}

// True when `box` comes within `clearance_mm` of the green rectangle or the yellow strip.
bool nearStation(const LabMap& map, const OrientedBox& box, double clearance_mm) {
  const OrientedBox around = grown(box, clearance_mm);
  if (map.green && overlaps(around, map.green->area)) return true;
  if (map.yellow && overlaps(around, map.yellow->asBox())) return true;
  return false;
}

// True when `box` comes within kBoxClearanceMm of the robot standing at the map's RobotHome (its
// reach, kRobotReachMm, around the pose).
bool nearHome(const LabMap& map, const OrientedBox& box) {
  if (!map.home) return false;
  const Point2 home{map.home->x_mm, map.home->y_mm};
  if (box.contains(home)) return true;
  const std::array<Point2, 4> corners = box.corners();
  for (std::size_t i = 0; i < corners.size(); ++i) {
    if (distanceToSegment(home, {corners[i], corners[(i + 1) % corners.size()]}) <
        kBoxClearanceMm + kRobotReachMm) {
      return true;
    }
  }
  return false;
}

bool insideBounds(const LabMap& map, const OrientedBox& box) {
  for (const Point2 corner : box.corners()) {
    if (corner.x_mm < map.min_pos.x_mm || corner.x_mm > map.max_pos.x_mm ||
        corner.y_mm < map.min_pos.y_mm || corner.y_mm > map.max_pos.y_mm) {
      return false;
    }
  }
  return true;
}

OrientedBox& footprintOf(LabMap& world, const MovedFurniture& piece) {
  if (piece.kind == MovedFurniture::Kind::kObstacle) {
    if (piece.index >= world.obstacles.size()) {
      throw std::invalid_argument("map mismatch: obstacle " + std::to_string(piece.index) +
                                  " is not in " + world.source);
    }
    return world.obstacles[piece.index].footprint;
  }
  if (piece.index >= world.distractors.size()) {
    throw std::invalid_argument("map mismatch: distractor " + std::to_string(piece.index) +
                                " is not in " + world.source);
  }
  return world.distractors[piece.index].footprint;
}

// Draws `piece`'s shift in `world` (the world so far: earlier pieces already moved) and applies it.
void moveFurniture(LabMap& world, MovedFurniture& piece, std::mt19937_64& random) {
  OrientedBox& footprint = footprintOf(world, piece);
  const OrientedBox original = footprint;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> direction_rad(-std::numbers::pi, std::numbers::pi);
  // A piece already in the station's keep-out stays: moving it could only put it nearer.
  if (nearStation(world, original, kStationKeepOutMm)) return;
  const std::vector<std::vector<Point2>> others = solidOutlines(world, piece);
  for (int draw = 0; draw < kMaxMoveDraws; ++draw) {
    const double distance_mm = kMaxFurnitureMoveMm * std::sqrt(unit(random));
    const double angle_rad = direction_rad(random);
    OrientedBox moved = original;
    moved.center.x_mm += distance_mm * std::cos(angle_rad);
    moved.center.y_mm += distance_mm * std::sin(angle_rad);
    if (!insideBounds(world, moved) || nearStation(world, moved, kStationKeepOutMm) ||
        !clearOfSolids(world, grown(moved, -kTouchMm), piece) ||
        !keepsPassages(others, original, moved)) {
      continue;
    }
    footprint = moved;
    piece.dx_mm = moved.center.x_mm - original.center.x_mm;
    piece.dy_mm = moved.center.y_mm - original.center.y_mm;
    return;
  }
}

std::optional<BoxObstacle> drawBox(const LabMap& world, const ReachableFloor& floor,
                                   std::mt19937_64& random, int number) {
  std::uniform_real_distribution<double> x_mm(world.min_pos.x_mm, world.max_pos.x_mm);
  std::uniform_real_distribution<double> y_mm(world.min_pos.y_mm, world.max_pos.y_mm);
  std::uniform_real_distribution<double> side_mm(kBoxMinSideMm, kBoxMaxSideMm);
  std::uniform_real_distribution<double> heading_deg(-180.0, 180.0);
  std::uniform_real_distribution<double> height_mm(kBoxMinHeightMm, kBoxMaxHeightMm);
  for (int draw = 0; draw < kMaxBoxDraws; ++draw) {
    BoxObstacle box;
    box.label = "Unmapped box " + std::to_string(number);
    box.footprint.center = {x_mm(random), y_mm(random)};
    box.footprint.length_mm = side_mm(random);
    box.footprint.width_mm = side_mm(random);
    box.footprint.heading_deg = heading_deg(random);
    box.height_mm = height_mm(random);
    box.color = kUnmappedBoxColor;
    if (!floor.contains(box.footprint.center) || !insideBounds(world, box.footprint) ||
        nearStation(world, box.footprint, kBoxStationClearanceMm) ||
        nearHome(world, box.footprint) ||
        !clearOfSolids(world, grown(box.footprint, kBoxClearanceMm), std::nullopt)) {
      continue;
    }
    return box;
  }
  return std::nullopt;
}

}  // namespace

std::vector<Segment> findDoors(const LabMap& map) {
  std::vector<Segment> doors;
  const double parallel_sin = std::sin(kCollinearDeg * std::numbers::pi / 180.0);
  for (std::size_t i = 0; i < map.walls.size(); ++i) {
    const Segment& first = map.walls[i];
    if (lengthOf(first) < 1.0) continue;
    for (std::size_t j = i + 1; j < map.walls.size(); ++j) {
      const Segment& second = map.walls[j];
      if (lengthOf(second) < 1.0) continue;
      const double cross = ((first.b.x_mm - first.a.x_mm) * (second.b.y_mm - second.a.y_mm) -
                            (first.b.y_mm - first.a.y_mm) * (second.b.x_mm - second.a.x_mm)) /
                           (lengthOf(first) * lengthOf(second));
      if (std::abs(cross) > parallel_sin) continue;
      for (const auto& [end_a, other_a] : {std::pair{first.a, first.b}, {first.b, first.a}}) {
        for (const auto& [end_b, other_b] : {std::pair{second.a, second.b}, {second.b, second.a}}) {
          const Segment gap{end_a, end_b};
          const double width_mm = lengthOf(gap);
          if (width_mm < kDoorMinMm || width_mm > kDoorMaxMm) continue;
          // On one line, and the gap beyond both segments' ends (not overlapping either).
          const double dx = end_b.x_mm - end_a.x_mm;
          const double dy = end_b.y_mm - end_a.y_mm;
          const double line_offset_mm =
              std::abs((first.b.x_mm - first.a.x_mm) * (end_b.y_mm - first.a.y_mm) -
                       (first.b.y_mm - first.a.y_mm) * (end_b.x_mm - first.a.x_mm)) /
              lengthOf(first);
          if (line_offset_mm > kOnLineMm) continue;
          if (dx * (end_a.x_mm - other_a.x_mm) + dy * (end_a.y_mm - other_a.y_mm) <= 0.0) continue;
          if (dx * (other_b.x_mm - end_b.x_mm) + dy * (other_b.y_mm - end_b.y_mm) <= 0.0) continue;
          const Point2 middle{(end_a.x_mm + end_b.x_mm) / 2.0, (end_a.y_mm + end_b.y_mm) / 2.0};
          bool open = true;
          for (const Segment& wall : map.walls) {
            if (distanceToSegment(middle, wall) < kOnLineMm) open = false;
          }
          if (open) doors.push_back(gap);
        }
      }
    }
  }
  return doors;
}

MapMismatch drawMapMismatch(const LabMap& map, const ReachableFloor& floor, std::uint64_t seed,
                            std::uint64_t index) {
  std::mt19937_64 random = robot::makeRandomStream(seed, "map-mismatch", index);
  MapMismatch mismatch;
  LabMap world = map;
  for (std::size_t i = 0; i < map.obstacles.size(); ++i) {
    MovedFurniture piece{MovedFurniture::Kind::kObstacle, i, map.obstacles[i].label};
    moveFurniture(world, piece, random);
    mismatch.moved.push_back(piece);
  }
  for (std::size_t i = 0; i < map.distractors.size(); ++i) {
    if (!map.distractors[i].solid) continue;
    MovedFurniture piece{MovedFurniture::Kind::kDistractor, i, map.distractors[i].label};
    moveFurniture(world, piece, random);
    mismatch.moved.push_back(piece);
  }
  if (const std::vector<Segment> doors = findDoors(map); !doors.empty()) {
    mismatch.closed_door = doors.front();
    world.walls.push_back(doors.front());
  }
  for (int number = 1; number <= kUnmappedBoxes; ++number) {
    if (std::optional<BoxObstacle> box = drawBox(world, floor, random, number)) {
      world.obstacles.push_back(*box);
      mismatch.added_boxes.push_back(std::move(*box));
    }
  }
  return mismatch;
}

LabMap mismatchedWorld(const LabMap& map, const MapMismatch& mismatch) {
  LabMap world = map;
  world.source = map.source + " (mismatched)";
  for (const MovedFurniture& piece : mismatch.moved) {
    OrientedBox& footprint = footprintOf(world, piece);
    footprint.center.x_mm += piece.dx_mm;
    footprint.center.y_mm += piece.dy_mm;
  }
  for (const BoxObstacle& box : mismatch.added_boxes) world.obstacles.push_back(box);
  if (mismatch.closed_door) world.walls.push_back(*mismatch.closed_door);
  return world;
}

}  // namespace speedy::world
