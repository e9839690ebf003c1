// writeMap: a LabMap as .map text, the inverse of parseMap, in the form ARIA's reader accepts.

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "map_text.hpp"
#include "speedy/robot/units.hpp"
#include "speedy/world/map_loader.hpp"

namespace speedy::world {

namespace {

using map_text::formatNumber;
using map_text::SpeedyKind;

using robot::kDegToRad;

std::string n(double value) { return formatNumber(value); }

// ARIA reads bounds and LINES/DATA entries as integers (whole millimetres).
std::string whole(double value) { return formatNumber(std::round(value)); }

struct IntegerBounds {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
};

// Bounds of the points, widened outwards to whole millimetres.
template <typename Points>
IntegerBounds boundsOf(const Points& points) {
  IntegerBounds bounds{HUGE_VAL, HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const Point2& p : points) {
    bounds.min_x = std::min(bounds.min_x, std::floor(p.x_mm));
    bounds.min_y = std::min(bounds.min_y, std::floor(p.y_mm));
    bounds.max_x = std::max(bounds.max_x, std::ceil(p.x_mm));
    bounds.max_y = std::max(bounds.max_y, std::ceil(p.y_mm));
  }
  return bounds;
}

std::vector<Point2> endsOf(const std::vector<Segment>& segments) {
  std::vector<Point2> ends;
  ends.reserve(segments.size() * 2);
  for (const Segment& segment : segments) {
    ends.push_back(segment.a);
    ends.push_back(segment.b);
  }
  return ends;
}

// One scan's header keys as ARIA writes them: point keys only with points, line keys only with
// lines (ARIA refuses a zero count).
void writeScanKeys(std::ostringstream& header, const std::string& prefix,
                   const std::vector<Point2>& points, const std::vector<Segment>& lines) {
  if (!points.empty()) {
    const IntegerBounds b = boundsOf(points);
    header << prefix << "MinPos: " << n(b.min_x) << " " << n(b.min_y) << "\n";
    header << prefix << "MaxPos: " << n(b.max_x) << " " << n(b.max_y) << "\n";
    header << prefix << "NumPoints: " << points.size() << "\n";
  }
  if (!lines.empty()) {
    const IntegerBounds b = boundsOf(endsOf(lines));
    header << prefix << "LineMinPos: " << n(b.min_x) << " " << n(b.min_y) << "\n";
    header << prefix << "LineMaxPos: " << n(b.max_x) << " " << n(b.max_y) << "\n";
    header << prefix << "NumLines: " << lines.size() << "\n";
  }
}

void writeSection(std::ostringstream& out, const std::string& name,
                  const std::vector<Segment>& lines) {
  out << name << "\n";
  for (const Segment& wall : lines) {
    out << whole(wall.a.x_mm) << " " << whole(wall.a.y_mm) << " " << whole(wall.b.x_mm) << " "
        << whole(wall.b.y_mm) << "\n";
  }
}

void writeSection(std::ostringstream& out, const std::string& name,
                  const std::vector<Point2>& points) {
  out << name << "\n";
  for (const Point2& point : points) out << whole(point.x_mm) << " " << whole(point.y_mm) << "\n";
}

bool isDefaultScanName(const std::string& name) {
  std::string folded = name;
  for (char& c : folded) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return folded.empty() || folded == "sicklaser";
}

// The walls that belong to no named scan: LabMap::walls holds the named scans' lines as well.
std::vector<Segment> defaultScanWalls(const LabMap& map) {
  auto key = [](const Segment& s) {
    return std::array<double, 4>{s.a.x_mm, s.a.y_mm, s.b.x_mm, s.b.y_mm};
  };
  std::multiset<std::array<double, 4>> named;
  for (const NamedScan& scan : map.scans) {
    for (const Segment& line : scan.lines) named.insert(key(line));
  }
  std::vector<Segment> walls;
  for (const Segment& wall : map.walls) {
    const auto found = named.find(key(wall));
    if (found != named.end()) {
      named.erase(found);
    } else {
      walls.push_back(wall);
    }
  }
  return walls;
}

// The declaration line of a Speedy type, with the MobileSim parameters that make one map serve both
// simulators.
std::string declaration(SpeedyKind kind, const std::string& extra) {
  const map_text::SpeedyType& type = map_text::speedyType(kind);
  std::string label;
  switch (kind) {
    case SpeedyKind::kBox: label = "Box obstacle"; break;
    case SpeedyKind::kColorBox: label = "Colour distractor box"; break;
    case SpeedyKind::kFloorPatch: label = "Colour distractor floor patch"; break;
    case SpeedyKind::kGreenTape: label = "Green tape"; break;
    case SpeedyKind::kYellowTape: label = "Yellow tape"; break;
    case SpeedyKind::kDock: label = "Speedy charging station"; break;
  }
  return "MapInfo: " + std::string(type.map_info_class) + " Name=" + std::string(type.name) +
         " \"Label=" + label + "\"" + extra + "\n";
}

// A rectangle cairn: ARIA's corners live in a frame rotated by Theta about the map origin.
std::string sector(SpeedyKind kind, const std::string& label, const OrientedBox& box,
                   const std::string& params) {
  const double c = std::cos(box.heading_deg * kDegToRad);
  const double s = std::sin(box.heading_deg * kDegToRad);
  const double cx =
      box.heading_deg == 0.0 ? box.center.x_mm : c * box.center.x_mm + s * box.center.y_mm;
  const double cy =
      box.heading_deg == 0.0 ? box.center.y_mm : -s * box.center.x_mm + c * box.center.y_mm;
  return "Cairn: " + std::string(map_text::speedyType(kind).name) + " " + n(box.center.x_mm) + " " +
         n(box.center.y_mm) + " " + n(box.heading_deg) + " \"\" ICON \"" + label + "\" " +
         n(cx - box.length_mm / 2.0) + " " + n(cy - box.width_mm / 2.0) + " " +
         n(cx + box.length_mm / 2.0) + " " + n(cy + box.width_mm / 2.0) + params + "\n";
}

}  // namespace

std::string writeMap(const LabMap& map) {
  std::ostringstream header;
  std::ostringstream cairns;
  const std::vector<Segment> default_walls = defaultScanWalls(map);
  const bool default_scan_listed =
      map.sources.empty() || std::any_of(map.sources.begin(), map.sources.end(), isDefaultScanName);
  if (!default_scan_listed && (!default_walls.empty() || !map.points.empty())) {
    throw std::invalid_argument(
        "writeMap: the map has walls or points outside its named scans, but its Sources: list "
        "has no default scan to hold them");
  }
  header << map.category << "\n";
  if (!map.sources.empty()) {
    header << "Sources:";
    for (const std::string& source : map.sources) {
      header << " " << (source.empty() ? "\"\"" : source);
    }
    header << "\n";
  }
  if (default_scan_listed) {
    // The map's bounds (everything in it), in whole millimetres, outwards.
    header << "MinPos: " << n(std::floor(map.min_pos.x_mm)) << " "
           << n(std::floor(map.min_pos.y_mm)) << "\n";
    header << "MaxPos: " << n(std::ceil(map.max_pos.x_mm)) << " " << n(std::ceil(map.max_pos.y_mm))
           << "\n";
  }
  if (!map.points.empty()) header << "NumPoints: " << map.points.size() << "\n";
  if (!default_walls.empty()) {
    const IntegerBounds b = boundsOf(endsOf(default_walls));
    header << "LineMinPos: " << n(b.min_x) << " " << n(b.min_y) << "\n";
    header << "LineMaxPos: " << n(b.max_x) << " " << n(b.max_y) << "\n";
    header << "NumLines: " << default_walls.size() << "\n";
  }
  for (const NamedScan& scan : map.scans) writeScanKeys(header, scan.name, scan.points, scan.lines);

  if (!map.obstacles.empty()) {
    const bool reflects = map.obstacles.front().sonar_reflects;
    for (const BoxObstacle& obstacle : map.obstacles) {
      if (obstacle.sonar_reflects != reflects) {
        throw std::invalid_argument(
            "writeMap: obstacles that reflect sonar and obstacles that do not cannot share the "
            "SpeedyBox type");
      }
    }
    header << declaration(SpeedyKind::kBox, std::string(" Sim.Obstacle=yes") +
                                                (reflects ? "" : " Sim.SonarReflect=no"));
    for (const BoxObstacle& obstacle : map.obstacles) {
      cairns << sector(SpeedyKind::kBox, obstacle.label, obstacle.footprint,
                       " Height=" + n(obstacle.height_mm) +
                           " Color=" + map_text::formatColor(obstacle.color) +
                           (obstacle.fabric ? " Material=fabric" : ""));
    }
  }
  bool has_color_box = false;
  bool has_floor_patch = false;
  for (const Distractor& distractor : map.distractors) {
    (distractor.solid ? has_color_box : has_floor_patch) = true;
    const std::string color = " Color=" + map_text::formatColor(distractor.color);
    if (distractor.solid) {
      cairns << sector(SpeedyKind::kColorBox, distractor.label, distractor.footprint,
                       " Height=" + n(distractor.height_mm) + color);
    } else {
      cairns << sector(SpeedyKind::kFloorPatch, distractor.label, distractor.footprint, color);
    }
  }
  if (has_color_box) header << declaration(SpeedyKind::kColorBox, " Sim.Obstacle=yes");
  if (has_floor_patch) header << declaration(SpeedyKind::kFloorPatch, " Sim.SonarReflect=no");
  if (map.green) {
    header << declaration(SpeedyKind::kGreenTape, " Sim.SonarReflect=no");
    cairns << sector(SpeedyKind::kGreenTape, "Green tape", map.green->area,
                     " Color=" + map_text::formatColor(map.green->color));
  }
  if (map.yellow) {
    const YellowStrip& yellow = *map.yellow;
    header << declaration(SpeedyKind::kYellowTape, "");
    cairns << "Cairn: SpeedyYellowTape " << n(yellow.start.x_mm) << " " << n(yellow.start.y_mm)
           << " 0 \"\" ICON \"Yellow tape\" " << n(yellow.start.x_mm) << " " << n(yellow.start.y_mm)
           << " " << n(yellow.end.x_mm) << " " << n(yellow.end.y_mm)
           << " Width=" << n(yellow.width_mm) << " Color=" << map_text::formatColor(yellow.color)
           << "\n";
  }
  if (map.dock) {
    const DockStation& dock = *map.dock;
    header << declaration(
        SpeedyKind::kDock,
        " MouthWidth=" + n(dock.mouth_width_mm) + " ContactWidth=" + n(dock.contact_width_mm) +
            " GuideDepth=" + n(dock.guide_depth_mm) + " EndStopGap=" + n(dock.end_stop_gap_mm) +
            " GuideThickness=" + n(dock.guide_thickness_mm) +
            " EndStopSize=" + n(dock.end_stop_size_mm) + " BaseDepth=" + n(dock.base_depth_mm) +
            " ContactSpring=" + n(dock.contact_spring_mm) +
            " ContactPadWidth=" + n(dock.contact_pad_width_mm));
    cairns << "Cairn: SpeedyDock " << n(dock.contact_pose.x_mm) << " " << n(dock.contact_pose.y_mm)
           << " " << n(dock.contact_pose.heading_deg) << " \"\" ICON \"Dock\"\n";
  }
  if (map.home) {
    cairns << "Cairn: RobotHome " << n(map.home->x_mm) << " " << n(map.home->y_mm) << " "
           << n(map.home->heading_deg) << " \"\" ICON \"Home\"\n";
  }
  // Other tools' objects, as they were read: declarations and metadata with the header, cairns after.
  for (const OtherCairn& other : map.other_cairns) {
    (other.type.ends_with(":") ? header : cairns) << other.text << "\n";
  }

  std::ostringstream out;
  out << header.str() << cairns.str();
  // ARIA refuses a map without any section: the default scan's LINES is always written.
  bool wrote_section = false;
  if (default_scan_listed) {
    writeSection(out, "LINES", default_walls);
    if (!map.points.empty()) writeSection(out, "DATA", map.points);
    wrote_section = true;
  }
  for (const NamedScan& scan : map.scans) {
    if (!scan.lines.empty() || !wrote_section) writeSection(out, scan.name + "_LINES", scan.lines);
    if (!scan.points.empty()) writeSection(out, scan.name + "_DATA", scan.points);
    wrote_section = true;
  }
  return out.str();
}

}  // namespace speedy::world
