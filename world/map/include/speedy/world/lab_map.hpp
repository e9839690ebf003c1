#pragma once
// The static description of a lab, as loaded from an ARIA .map file: walls, obstacles, the floor tape,
// the docking station and the default start pose. Nothing here changes while a simulation runs; the
// mutable state lives in SimWorld. All lengths in millimetres, angles in degrees (+ccw), in the map
// frame (x right, y up, as ARIA maps are drawn).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "speedy/robot/robot_status.hpp"

namespace speedy::world {

struct Point2 {
  double x_mm = 0.0;
  double y_mm = 0.0;
};

struct Segment {
  Point2 a;
  Point2 b;
};

// A rectangle centred at `center`, its local x axis rotated by `heading_deg` from the map's x axis;
// `length_mm` along the local x axis, `width_mm` along the local y axis.
struct OrientedBox {
  Point2 center;
  double heading_deg = 0.0;
  double length_mm = 0.0;
  double width_mm = 0.0;

  // Corners counter-clockwise, starting at local (-length/2, -width/2).
  std::array<Point2, 4> corners() const;
  bool contains(Point2 point) const;
};

struct RgbColor {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
};

// A solid box standing on the floor (desk, cabinet, table leg block): an obstacle for the body and
// for sonar unless `sonar_reflects` is false.
struct BoxObstacle {
  std::string label;
  OrientedBox footprint;
  double height_mm = 750.0;
  RgbColor color{150, 120, 90};
  bool sonar_reflects = true;
  // Made of fabric (an upholstered chair): its sonar echo is weak or absent (the soft_obstacles
  // realism factor), where a hard box echoes fully. The cairn's `Material=fabric|hard`.
  bool fabric = false;
  int line = 0;  // line in the map file, for messages
};

// Coloured objects that may fool the vision: flat patches on the floor (height 0, never solid) or
// standing boxes (solid when `solid`).
struct Distractor {
  std::string label;
  OrientedBox footprint;
  double height_mm = 0.0;
  RgbColor color{0, 200, 0};
  bool solid = false;
  int line = 0;
};

// The green tape rectangle: `area.length_mm` across the approach line, `area.width_mm` deep.
struct GreenTape {
  OrientedBox area;
  RgbColor color{30, 160, 60};
  int line = 0;
};

// The yellow tape strip from `start` (at the green rectangle) to `end` (under the station).
struct YellowStrip {
  Point2 start;
  Point2 end;
  double width_mm = 50.0;
  RgbColor color{230, 200, 30};
  int line = 0;

  OrientedBox asBox() const;
};

// The charging station. `contact_pose` is on the contacts' centre line at their face, heading the way
// a docked robot faces (into the station). The named dimensions come from the map; the solids are
// derived from them by the loader.
struct DockStation {
  robot::Pose2D contact_pose;
  double mouth_width_mm = 700.0;    // inner width between the guides at the mouth
  double contact_width_mm = 440.0;  // inner width between the guides at the contacts
  double guide_depth_mm = 400.0;    // from the mouth to the contacts
  double guide_thickness_mm = 20.0;
  double end_stop_gap_mm = 10.0;  // robot front to contacts when it rests on the end stops
  double end_stop_size_mm = 30.0;
  double base_depth_mm = 150.0;         // the station body behind the contacts, up to the wall
  double contact_spring_mm = 15.0;      // how far the contacts give when pressed
  double contact_pad_width_mm = 200.0;  // width of the spring contacts across the station
  // Derived solids, in the map frame:
  std::array<OrientedBox, 2> guides;     // left and right rails (left as seen by the docked robot)
  std::array<OrientedBox, 2> end_stops;  // left and right blocks
  OrientedBox contacts;                  // sensor-only: touching it counts as contact
  OrientedBox base;                      // solid body behind the contacts
  // Where the robot's centre and heading are when it rests against both end stops, centred.
  robot::Pose2D docked_pose;
  int line = 0;
};

// A line this program keeps but does not use, so that a map round-trips: a Cairn of another tool's
// type (a goal, a forbidden line...), another tool's MapInfo declaration, or an ARIA header line
// such as MetaInfo:, Resolution:, OriginLatLongAlt:, a scan's Display:.
struct OtherCairn {
  std::string type;  // the Cairn type; for a header line its key with the colon ("MapInfo:")
  std::string text;  // the whole line as read
  int line = 0;
};

// A scan of an extended map (2D-Map-Ex and later) other than the default one, named on its
// Sources: line: e.g. a sonar scan beside the laser's, with keys "<Name>MinPos:" and sections
// "<Name>_LINES", "<Name>_DATA".
struct NamedScan {
  std::string name;            // as on the Sources: line
  std::vector<Point2> points;  // its _DATA section
  std::vector<Segment> lines;  // its _LINES section; these are walls too (in LabMap::walls)
};

struct LabMap {
  std::string source;  // file path, or a name for maps built in code
  // The first line: "2D-Map", or one of ARIA's extended formats "2D-Map-Ex" .. "2D-Map-Ex4".
  std::string category = "2D-Map";
  std::vector<std::string> sources;  // the Sources: line's scan names; empty without one
  Point2 min_pos;
  Point2 max_pos;
  std::vector<Segment> walls;  // every scan's line segments: LINES and each named scan's _LINES
  std::vector<Point2> points;  // DATA section (laser scan points)
  std::vector<NamedScan> scans;
  std::vector<BoxObstacle> obstacles;
  std::vector<Distractor> distractors;
  std::optional<GreenTape> green;
  std::optional<YellowStrip> yellow;
  std::optional<DockStation> dock;
  std::optional<robot::Pose2D> home;  // RobotHome cairn: the default start pose
  // ARIA's ForbiddenLine and ForbiddenArea cairns: where a planned path must not go (they are no
  // obstacle to the body or the sonar). Their lines are also kept in other_cairns, as written.
  std::vector<Segment> forbidden_lines;
  std::vector<OrientedBox> forbidden_areas;
  std::vector<OtherCairn> other_cairns;
};

}  // namespace speedy::world
