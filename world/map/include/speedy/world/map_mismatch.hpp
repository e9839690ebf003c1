#pragma once
// The lab is not the map (`--map-mismatch`): the world a trial is simulated in is a perturbed copy
// of the map the controller keeps. Drawn per trial from its seed (reproducible, recorded):
// - Furniture moved: every mapped piece of furniture (an obstacle box, or a solid distractor box;
//   not a wall, the tape or the dock) is shifted by up to kMaxFurnitureMoveMm in a uniform
//   direction, no rotation. A shift is kept only when the moved box stays inside the map's bounds,
//   clear of every wall, of the other furniture and of the dock, keeps the passages it left (from
//   every other solid at least kKeptPassageMm, or as far as before where that was less: people
//   move furniture about but keep the walkways a 400 mm robot got through), and (unless the piece
//   already stood there) stays out of the station's keep-out, kStationKeepOutMm around the green
//   rectangle and the yellow strip; kMaxMoveDraws shifts are tried, after which the piece stays
//   where it is.
// - Unmapped boxes: kUnmappedBoxes cardboard boxes (sides kBoxMinSideMm..kBoxMaxSideMm) on the
//   reachable floor, at least kBoxClearanceMm from every solid (so no passage the robot had is
//   closed), kBoxStationClearanceMm from the tape and kBoxClearanceMm from the robot standing at the
//   RobotHome (its reach kRobotReachMm around the pose: `speedy dock`'s default start stays free).
//   Fewer when the floor has no room for them.
// - A closed door: a door on an ARIA map is a gap of kDoorMinMm..kDoorMaxMm between the facing
//   ends of two collinear wall segments with no wall across it (lab.map's and cluttered.map's
//   south-wall gaps, 900 mm); the world closes the first such gap with a wall segment across it.
//   A map without one has no door to close (MapMismatch::closed_door stays empty).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "speedy/world/lab_map.hpp"
#include "speedy/world/reachable_floor.hpp"

namespace speedy::world {

inline constexpr double kMaxFurnitureMoveMm = 300.0;
inline constexpr int kMaxMoveDraws = 20;
inline constexpr double kStationKeepOutMm = 500.0;
inline constexpr double kKeptPassageMm = 700.0;
inline constexpr int kUnmappedBoxes = 3;
inline constexpr double kBoxMinSideMm = 300.0;
inline constexpr double kBoxMaxSideMm = 500.0;
inline constexpr double kBoxClearanceMm = 500.0;
inline constexpr double kBoxStationClearanceMm = 1000.0;
inline constexpr double kRobotReachMm = 320.0;  // the 500 x 400 mm body's half-diagonal
inline constexpr int kMaxBoxDraws = 2000;
inline constexpr RgbColor kUnmappedBoxColor{170, 130, 80};  // cardboard
inline constexpr double kDoorMinMm = 500.0;
inline constexpr double kDoorMaxMm = 1000.0;

// One piece of the map's furniture and its shift (0, 0 when it stayed).
struct MovedFurniture {
  enum class Kind { kObstacle, kDistractor };
  Kind kind = Kind::kObstacle;
  std::size_t index = 0;  // into LabMap::obstacles or LabMap::distractors
  std::string label;
  double dx_mm = 0.0;
  double dy_mm = 0.0;
};

struct MapMismatch {
  std::vector<MovedFurniture> moved;     // every mapped piece, in map order
  std::vector<BoxObstacle> added_boxes;  // not in the map
  std::optional<Segment> closed_door;    // open on the map, closed in the world
};

// The doors of `map` (see the file comment), each as the segment that closes it.
std::vector<Segment> findDoors(const LabMap& map);

// The mismatch of trial `index` of a run with `seed`, from its own random stream
// ("map-mismatch", index). `floor` is the map's reachable floor (reachableFromHome(map)).
MapMismatch drawMapMismatch(const LabMap& map, const ReachableFloor& floor, std::uint64_t seed,
                            std::uint64_t index);

// The world: `map` with `mismatch` applied (furniture shifted, boxes added, the door closed); its
// source names the map it came from. Throws std::invalid_argument when a moved piece's index is
// not in the map.
LabMap mismatchedWorld(const LabMap& map, const MapMismatch& mismatch);

}  // namespace speedy::world
