#pragma once
// Pieces of the .map text format shared by the reader, the writer and describeMap.

#include <optional>
#include <string>
#include <string_view>

#include "speedy/world/color_text.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::world::map_text {

// The Speedy object types, each a custom ARIA type declared by a MapInfo line of `map_info_class`.
enum class SpeedyKind { kBox, kColorBox, kFloorPatch, kGreenTape, kYellowTape, kDock };

struct SpeedyType {
  std::string_view name;            // the Cairn type, e.g. "SpeedyBox"
  std::string_view map_info_class;  // SectorType, BoundaryType or DockType
  SpeedyKind kind;
};

inline constexpr SpeedyType kSpeedyTypes[] = {
    {"SpeedyBox", "SectorType", SpeedyKind::kBox},
    {"SpeedyColorBox", "SectorType", SpeedyKind::kColorBox},
    {"SpeedyFloorPatch", "SectorType", SpeedyKind::kFloorPatch},
    {"SpeedyGreenTape", "SectorType", SpeedyKind::kGreenTape},
    {"SpeedyYellowTape", "BoundaryType", SpeedyKind::kYellowTape},
    {"SpeedyDock", "DockType", SpeedyKind::kDock},
};

// Type names starting with this prefix are reserved for Speedy: an unknown one is an error, not an
// ignored cairn, so that a misspelt type does not vanish silently.
inline constexpr std::string_view kSpeedyPrefix = "Speedy";

const SpeedyType* findSpeedyType(std::string_view name);
const SpeedyType& speedyType(SpeedyKind kind);

// Shortest text that reads back to exactly `value` ("700", "0.5", "-12.25").
std::string formatNumber(double value);

}  // namespace speedy::world::map_text
