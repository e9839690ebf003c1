// The map reader: the scenario folder of invalid maps (each with its exact error), the valid maps,
// the default lab's SPEC dimensions, ignored ARIA objects and the round trip through writeMap.

#include "speedy/world/map_loader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace speedy::world {
namespace {

namespace fs = std::filesystem;

const fs::path kTestMaps = fs::path(SPEEDY_TEST_DATA_DIR) / "maps";
const fs::path kRepoMaps = fs::path(SPEEDY_SOURCE_DIR) / "maps";

std::string readText(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

std::vector<fs::path> mapsIn(const fs::path& dir) {
  std::vector<fs::path> maps;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".map") maps.push_back(entry.path());
  }
  std::sort(maps.begin(), maps.end());
  return maps;
}

std::string messageOf(const std::string& text, const std::string& name) {
  try {
    parseMap(text, name);
  } catch (const MapError& error) {
    return error.what();
  }
  return "(no error)";
}

// Along-heading and leftward offsets of `p` from `origin`.
struct Offset {
  double along_mm;
  double left_mm;
};

Offset offsetFrom(const robot::Pose2D& origin, Point2 p) {
  const double heading_rad = origin.heading_deg * std::numbers::pi / 180.0;
  const double dx = p.x_mm - origin.x_mm;
  const double dy = p.y_mm - origin.y_mm;
  return {std::cos(heading_rad) * dx + std::sin(heading_rad) * dy,
          -std::sin(heading_rad) * dx + std::cos(heading_rad) * dy};
}

TEST(MapLoader, EveryInvalidMapFailsWithItsExpectedMessage) {
  const std::vector<fs::path> maps = mapsIn(kTestMaps / "invalid");
  ASSERT_GE(maps.size(), 40u) << "the scenario folder " << (kTestMaps / "invalid")
                              << " lost its maps";
  for (const fs::path& map : maps) {
    SCOPED_TRACE(map.filename().string());
    fs::path expected_file = map;
    expected_file.replace_extension(".expected");
    ASSERT_TRUE(fs::exists(expected_file)) << "no .expected file beside " << map;
    std::string expected = readText(expected_file);
    while (!expected.empty() && (expected.back() == '\n' || expected.back() == '\r'))
      expected.pop_back();

    try {
      loadMap(map);
      ADD_FAILURE() << "loaded without error; expected: " << expected;
    } catch (const MapError& error) {
      // The expected text names the file by its name; loadMap names it by the path it was given.
      EXPECT_EQ(error.what(), (map.parent_path() / expected).string());
      EXPECT_EQ(error.file(), map.string());
      const std::string line_text = expected.substr(map.filename().string().size() + 1);
      EXPECT_EQ(error.line(), std::stoi(line_text));
      EXPECT_EQ(expected, map.filename().string() + ":" + std::to_string(error.line()) + ": " +
                              error.message());
    }
  }
}

TEST(MapLoader, EveryValidMapLoads) {
  std::vector<fs::path> maps = mapsIn(kTestMaps);
  const std::vector<fs::path> repo_maps = mapsIn(kRepoMaps);
  maps.insert(maps.end(), repo_maps.begin(), repo_maps.end());
  ASSERT_GE(maps.size(), 6u);
  for (const fs::path& map : maps) {
    SCOPED_TRACE(map.string());
    EXPECT_NO_THROW({
      const LabMap loaded = loadMap(map);
      EXPECT_EQ(loaded.source, map.string());
      EXPECT_FALSE(loaded.walls.empty());
    });
  }
}

TEST(MapLoader, TheRepositoryMapsHoldTapeDockAndHome) {
  for (const char* name : {"lab.map", "empty.map", "cluttered.map"}) {
    SCOPED_TRACE(name);
    const LabMap map = loadMap(kRepoMaps / name);
    EXPECT_TRUE(map.green && map.yellow && map.dock && map.home);
  }
}

TEST(MapLoader, TheLabsChairsAreFabricAndItsDesksHard) {
  const LabMap lab = loadMap(kRepoMaps / "lab.map");
  int fabric = 0;
  for (const BoxObstacle& box : lab.obstacles) {
    EXPECT_EQ(box.fabric, box.label.starts_with("Chair")) << box.label;
    fabric += box.fabric ? 1 : 0;
  }
  EXPECT_EQ(fabric, 3);
}

TEST(MapLoader, LabMapHasTheSpecDimensions) {
  const LabMap lab = loadMap(kRepoMaps / "lab.map");
  ASSERT_TRUE(lab.green && lab.yellow && lab.dock && lab.home);
  const DockStation& dock = *lab.dock;
  const GreenTape& green = *lab.green;
  const YellowStrip& yellow = *lab.yellow;

  // The room: 8 m x 6 m (the door recess lies outside it, below y = 0).
  EXPECT_DOUBLE_EQ(lab.max_pos.x_mm - lab.min_pos.x_mm, 8000.0);
  EXPECT_DOUBLE_EQ(lab.max_pos.y_mm, 6000.0);

  // Funnel 700 -> 440 mm, 400 mm deep; the robot stops 10 mm before the contacts.
  EXPECT_DOUBLE_EQ(dock.mouth_width_mm, 700.0);
  EXPECT_DOUBLE_EQ(dock.contact_width_mm, 440.0);
  EXPECT_DOUBLE_EQ(dock.guide_depth_mm, 400.0);
  EXPECT_DOUBLE_EQ(dock.end_stop_gap_mm, 10.0);

  // The strip: from the green centre 1380 mm to the contacts' face, 300 mm beyond, along the
  // docking direction (perpendicular to the wall the station stands against), 50 mm wide.
  const Offset start = offsetFrom(dock.contact_pose, yellow.start);
  const Offset end = offsetFrom(dock.contact_pose, yellow.end);
  EXPECT_NEAR(start.along_mm, -1380.0, 1e-9);
  EXPECT_NEAR(end.along_mm, 300.0, 1e-9);
  EXPECT_NEAR(start.left_mm, 0.0, 1e-9);
  EXPECT_NEAR(end.left_mm, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(yellow.width_mm, 50.0);

  // The wall behind the station is perpendicular to the strip and the base reaches it.
  const double heading_rad = dock.contact_pose.heading_deg * std::numbers::pi / 180.0;
  const Point2 wall_point = {dock.contact_pose.x_mm + dock.base_depth_mm * std::cos(heading_rad),
                             dock.contact_pose.y_mm + dock.base_depth_mm * std::sin(heading_rad)};
  bool found_wall = false;
  for (const Segment& wall : lab.walls) {
    const double dx = wall.b.x_mm - wall.a.x_mm;
    const double dy = wall.b.y_mm - wall.a.y_mm;
    const Offset direction = offsetFrom({0, 0, dock.contact_pose.heading_deg}, {dx, dy});
    const double cross_mm =
        dx * (wall_point.y_mm - wall.a.y_mm) - dy * (wall_point.x_mm - wall.a.x_mm);
    if (std::abs(direction.along_mm) < 1e-9 && std::abs(cross_mm) < 1e-6) found_wall = true;
  }
  EXPECT_TRUE(found_wall) << "no wall perpendicular to the strip behind the station's base";

  // Green: 420 mm across the strip x 180 mm deep, centred on the strip's far end.
  EXPECT_DOUBLE_EQ(green.area.length_mm, 420.0);
  EXPECT_DOUBLE_EQ(green.area.width_mm, 180.0);
  EXPECT_NEAR(green.area.center.x_mm, yellow.start.x_mm, 1e-9);
  EXPECT_NEAR(green.area.center.y_mm, yellow.start.y_mm, 1e-9);
  const double across =
      std::remainder(green.area.heading_deg - dock.contact_pose.heading_deg, 180.0);
  EXPECT_NEAR(std::abs(across), 90.0, 1e-9)
      << "the green rectangle's length must lie across the strip";
}

TEST(MapLoader, ForbiddenLinesAndAreasAreReadAndKeptAsWritten) {
  const LabMap map = loadMap(kTestMaps / "aria_extras.map");
  ASSERT_EQ(map.forbidden_lines.size(), 1u);
  EXPECT_DOUBLE_EQ(map.forbidden_lines[0].a.x_mm, 100.0);
  EXPECT_DOUBLE_EQ(map.forbidden_lines[0].a.y_mm, 2500.0);
  EXPECT_DOUBLE_EQ(map.forbidden_lines[0].b.x_mm, 1500.0);
  EXPECT_DOUBLE_EQ(map.forbidden_lines[0].b.y_mm, 2500.0);
  // Corners -500 -200 500 200 turned by Theta = 30 deg about the origin.
  ASSERT_EQ(map.forbidden_areas.size(), 1u);
  const OrientedBox& area = map.forbidden_areas[0];
  EXPECT_NEAR(area.center.x_mm, 0.0, 1e-9);
  EXPECT_NEAR(area.center.y_mm, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(area.heading_deg, 30.0);
  EXPECT_DOUBLE_EQ(area.length_mm, 1000.0);
  EXPECT_DOUBLE_EQ(area.width_mm, 400.0);
  EXPECT_TRUE(area.contains(
      {400.0 * std::cos(std::numbers::pi / 6), 400.0 * std::sin(std::numbers::pi / 6)}));
  EXPECT_FALSE(area.contains({400.0, -100.0}));
}

TEST(MapLoader, AForbiddenLineWithoutItsEndsIsRejected) {
  const std::string text =
      "2D-Map\nMinPos: 0 0\nMaxPos: 1000 1000\nCairn: ForbiddenLine 0 0 0 \"\" ICON \"\"\nDATA\n";
  try {
    parseMap(text, "short.map");
    FAIL() << "a ForbiddenLine without its ends loaded";
  } catch (const std::exception& error) {
    EXPECT_NE(std::string(error.what()).find("ForbiddenLine cairn needs its ends"),
              std::string::npos)
        << error.what();
  }
}

TEST(MapLoader, UnknownAriaObjectsAreKeptAndIgnored) {
  const LabMap map = loadMap(kTestMaps / "aria_extras.map");
  std::vector<std::string> types;
  for (const OtherCairn& other : map.other_cairns) types.push_back(other.type);
  // ARIA's header keys that speedy does not use are kept too, in line order.
  const std::vector<std::string> expected = {"PointsAreSorted:",
                                             "LinesAreSorted:",
                                             "Resolution:",
                                             "MapInfo:",
                                             "MapInfo:",
                                             "MapInfo:",
                                             "Goal",
                                             "GoalWithHeading",
                                             "SpecialGoal",
                                             "Dock",
                                             "ForbiddenLine",
                                             "ForbiddenArea",
                                             "RobotHome"};
  EXPECT_EQ(types, expected);
  EXPECT_EQ(map.other_cairns[2].text, "Resolution: 20");
  EXPECT_EQ(map.other_cairns[6].text, "Cairn: Goal 3000 2000 0 \"\" ICON \"Desk goal\"");
  EXPECT_EQ(map.other_cairns[6].line, 15);
  EXPECT_EQ(map.other_cairns[3].text.rfind("MapInfo: GoalType Name=Goal", 0), 0u);
  // The first RobotHome is the start; the second is kept with the others.
  ASSERT_TRUE(map.home);
  EXPECT_DOUBLE_EQ(map.home->x_mm, 2000.0);
  EXPECT_DOUBLE_EQ(map.home->heading_deg, 180.0);
  EXPECT_FALSE(map.dock);  // ARIA's own Dock type is not Speedy's station
  EXPECT_EQ(map.points.size(), 3u);
  EXPECT_EQ(map.walls.size(), 4u);
  // Bounds: MinPos/MaxPos, grown to hold every point.
  EXPECT_DOUBLE_EQ(map.min_pos.x_mm, -1000.0);
  EXPECT_DOUBLE_EQ(map.max_pos.x_mm, 5000.0);
  EXPECT_DOUBLE_EQ(map.max_pos.y_mm, 4000.0);
}

TEST(MapLoader, OtherToolsDeclarationsAreKeptWhateverTheirForm) {
  const LabMap map = parseMap(
      "2D-Map\n"
      "MapInfo: GoalType Name=Odd a-loose-token\n"
      "MapInfo: SomeFutureType\n"
      "CustomInfo: anything at all\n"
      "Cairn: Odd 1 2 3\n"
      "LINES\n"
      "0 0 1 1\n",
      "others");
  ASSERT_EQ(map.other_cairns.size(), 4u);
  EXPECT_EQ(map.other_cairns[0].text, "MapInfo: GoalType Name=Odd a-loose-token");
  EXPECT_EQ(map.other_cairns[1].text, "MapInfo: SomeFutureType");
  EXPECT_EQ(map.other_cairns[2].type, "CustomInfo:");
  EXPECT_EQ(map.other_cairns[3].type, "Odd");
  EXPECT_EQ(map.other_cairns[3].line, 5);
}

TEST(MapLoader, RotatedObjectsFollowAriasRotationAboutTheOrigin) {
  const LabMap map = loadMap(kTestMaps / "rotated.map");
  ASSERT_EQ(map.obstacles.size(), 1u);
  const OrientedBox& crate = map.obstacles[0].footprint;
  EXPECT_NEAR(crate.center.x_mm, 1000.0, 1e-3);
  EXPECT_NEAR(crate.center.y_mm, 3000.0, 1e-3);
  EXPECT_DOUBLE_EQ(crate.heading_deg, 30.0);
  EXPECT_NEAR(crate.length_mm, 600.0, 1e-9);
  EXPECT_NEAR(crate.width_mm, 300.0, 1e-9);
  EXPECT_FALSE(map.obstacles[0].sonar_reflects);  // its type is declared Sim.SonarReflect=no

  ASSERT_TRUE(map.green);
  EXPECT_NEAR(map.green->area.center.x_mm, 3270.0, 1e-9);
  EXPECT_NEAR(map.green->area.center.y_mm, 2000.0, 1e-9);
  EXPECT_DOUBLE_EQ(map.green->area.length_mm, 420.0);
  EXPECT_DOUBLE_EQ(map.green->area.width_mm, 180.0);

  ASSERT_EQ(map.distractors.size(), 1u);  // corners in the other order give the same rectangle
  EXPECT_DOUBLE_EQ(map.distractors[0].footprint.length_mm, 600.0);
  EXPECT_DOUBLE_EQ(map.distractors[0].footprint.width_mm, 400.0);
  EXPECT_FALSE(map.distractors[0].solid);
  EXPECT_EQ(map.distractors[0].color.r, 0xc0);

  ASSERT_TRUE(map.dock);
  EXPECT_DOUBLE_EQ(map.dock->mouth_width_mm, 800.0);
  EXPECT_DOUBLE_EQ(map.dock->contact_pad_width_mm, 150.0);
  EXPECT_NEAR(map.dock->docked_pose.x_mm, 4650.0 - 5.0 - 250.0, 1e-9);

  ASSERT_TRUE(map.home);  // a home area starts the robot at its centre
  EXPECT_DOUBLE_EQ(map.home->x_mm, 2000.0);
  EXPECT_DOUBLE_EQ(map.home->y_mm, 1000.0);
}

TEST(MapLoader, OptionalDockDimensionsTakeTheDocumentedDefaults) {
  const std::string text =
      "2D-Map\n"
      "MapInfo: DockType Name=SpeedyDock MouthWidth=700 ContactWidth=440 GuideDepth=400 "
      "EndStopGap=10\n"
      "Cairn: SpeedyDock 0 0 0 \"\" ICON \"Dock\"\n"
      "LINES\n"
      "200 -1000 200 1000\n";
  const LabMap loaded = parseMap(text, "defaults");
  ASSERT_TRUE(loaded.dock);
  const DockStation defaults;
  EXPECT_EQ(loaded.dock->guide_thickness_mm, defaults.guide_thickness_mm);
  EXPECT_EQ(loaded.dock->end_stop_size_mm, defaults.end_stop_size_mm);
  EXPECT_EQ(loaded.dock->base_depth_mm, defaults.base_depth_mm);
  EXPECT_EQ(loaded.dock->contact_spring_mm, defaults.contact_spring_mm);
  EXPECT_EQ(loaded.dock->contact_pad_width_mm, defaults.contact_pad_width_mm);
}

TEST(MapLoader, DockGuideCrossingAWallIsReportedWithTheWallsLine) {
  const std::string head =
      "2D-Map\n"
      "MapInfo: DockType Name=SpeedyDock MouthWidth=700 ContactWidth=440 GuideDepth=400 "
      "EndStopGap=10\n"
      "Cairn: SpeedyDock 0 0 90 \"\" ICON \"Dock\"\n"
      "LINES\n"
      "-2000 150 2000 150\n";
  // Facing north, the funnel spans y -400..0 and |x| <= 370; a side wall at x = 300 cuts the right rail.
  EXPECT_EQ(
      messageOf(head + "300 -1000 300 -100\n", "dock"),
      "dock:3: the dock's right guide overlaps the wall segment on line 6 (300 -1000 300 -100)");
  EXPECT_EQ(
      messageOf(head + "-300 -1000 -300 -100\n", "dock"),
      "dock:3: the dock's left guide overlaps the wall segment on line 6 (-300 -1000 -300 -100)");
  // A wall clear of the rails, and one along the side of the station's base, are fine.
  EXPECT_EQ(messageOf(head + "400 -1000 400 -100\n", "dock"), "(no error)");
  EXPECT_EQ(messageOf(head + "370 0 370 150\n", "dock"), "(no error)");
}

TEST(MapLoader, AcceptsCrLfLineEndsCommentsAndNoFinalNewline) {
  const std::string text =
      "2D-Map\r\n"
      "; a comment\r\n"
      "NumLines: 2\r\n"
      "\r\n"
      "Cairn: RobotHome 100 200 45 \"\" ICON \"Home\"\r\n"
      "LINES\r\n"
      "0 0 1000 0\r\n"
      "+1000 0 1000 1e3";
  const LabMap map = parseMap(text, "crlf");
  ASSERT_EQ(map.walls.size(), 2u);
  EXPECT_DOUBLE_EQ(map.walls[1].a.x_mm, 1000.0);
  EXPECT_DOUBLE_EQ(map.walls[1].b.y_mm, 1000.0);
  ASSERT_TRUE(map.home);
  EXPECT_DOUBLE_EQ(map.home->heading_deg, 45.0);
}

TEST(MapLoader, ErrorsNameTheFileAndLine) {
  const MapError with_line("lab.map", 12, "something is wrong");
  EXPECT_STREQ(with_line.what(), "lab.map:12: something is wrong");
  EXPECT_EQ(with_line.file(), "lab.map");
  EXPECT_EQ(with_line.line(), 12);
  EXPECT_EQ(with_line.message(), "something is wrong");
  const MapError whole_file("lab.map", 0, "cannot open the map file");
  EXPECT_STREQ(whole_file.what(), "lab.map: cannot open the map file");
}

TEST(MapLoader, AnUnreadableFileIsAMapError) {
  const fs::path missing = fs::path(SPEEDY_BINARY_DIR) / "no-such-dir" / "missing.map";
  try {
    loadMap(missing);
    FAIL() << "loaded a file that does not exist";
  } catch (const MapError& error) {
    EXPECT_EQ(std::string(error.what()),
              missing.string() + ": cannot open the map file (No such file or directory)");
    EXPECT_EQ(error.line(), 0);
  }
  try {
    loadMap(kTestMaps);
    FAIL() << "loaded a directory";
  } catch (const MapError& error) {
    EXPECT_EQ(std::string(error.what()), kTestMaps.string() + ": is a directory, not a map file");
  }
}

void expectSameBox(const OrientedBox& a, const OrientedBox& b) {
  EXPECT_NEAR(a.center.x_mm, b.center.x_mm, 1e-6);
  EXPECT_NEAR(a.center.y_mm, b.center.y_mm, 1e-6);
  EXPECT_NEAR(a.heading_deg, b.heading_deg, 1e-9);
  EXPECT_NEAR(a.length_mm, b.length_mm, 1e-6);
  EXPECT_NEAR(a.width_mm, b.width_mm, 1e-6);
}

TEST(MapLoader, WriteMapReadsBackToTheSameMap) {
  std::vector<fs::path> maps = mapsIn(kTestMaps);
  const std::vector<fs::path> repo_maps = mapsIn(kRepoMaps);
  maps.insert(maps.end(), repo_maps.begin(), repo_maps.end());
  for (const fs::path& path : maps) {
    SCOPED_TRACE(path.string());
    const LabMap original = loadMap(path);
    const std::string text = writeMap(original);
    const LabMap copy = parseMap(text, "copy");

    ASSERT_EQ(copy.walls.size(), original.walls.size());
    for (std::size_t i = 0; i < original.walls.size(); ++i) {
      EXPECT_EQ(copy.walls[i].a.x_mm, original.walls[i].a.x_mm);
      EXPECT_EQ(copy.walls[i].b.y_mm, original.walls[i].b.y_mm);
    }
    EXPECT_EQ(copy.points.size(), original.points.size());
    ASSERT_EQ(copy.obstacles.size(), original.obstacles.size());
    for (std::size_t i = 0; i < original.obstacles.size(); ++i) {
      expectSameBox(copy.obstacles[i].footprint, original.obstacles[i].footprint);
      EXPECT_EQ(copy.obstacles[i].label, original.obstacles[i].label);
      EXPECT_EQ(copy.obstacles[i].height_mm, original.obstacles[i].height_mm);
      EXPECT_EQ(copy.obstacles[i].color.g, original.obstacles[i].color.g);
      EXPECT_EQ(copy.obstacles[i].sonar_reflects, original.obstacles[i].sonar_reflects);
      EXPECT_EQ(copy.obstacles[i].fabric, original.obstacles[i].fabric);
    }
    ASSERT_EQ(copy.distractors.size(), original.distractors.size());
    for (std::size_t i = 0; i < original.distractors.size(); ++i) {
      expectSameBox(copy.distractors[i].footprint, original.distractors[i].footprint);
      EXPECT_EQ(copy.distractors[i].solid, original.distractors[i].solid);
      EXPECT_EQ(copy.distractors[i].height_mm, original.distractors[i].height_mm);
      EXPECT_EQ(copy.distractors[i].color.b, original.distractors[i].color.b);
    }
    ASSERT_EQ(copy.green.has_value(), original.green.has_value());
    if (original.green) expectSameBox(copy.green->area, original.green->area);
    ASSERT_EQ(copy.yellow.has_value(), original.yellow.has_value());
    if (original.yellow) {
      EXPECT_EQ(copy.yellow->start.x_mm, original.yellow->start.x_mm);
      EXPECT_EQ(copy.yellow->end.y_mm, original.yellow->end.y_mm);
      EXPECT_EQ(copy.yellow->width_mm, original.yellow->width_mm);
    }
    ASSERT_EQ(copy.dock.has_value(), original.dock.has_value());
    if (original.dock) {
      EXPECT_EQ(copy.dock->contact_pose.heading_deg, original.dock->contact_pose.heading_deg);
      EXPECT_EQ(copy.dock->mouth_width_mm, original.dock->mouth_width_mm);
      EXPECT_EQ(copy.dock->base_depth_mm, original.dock->base_depth_mm);
      EXPECT_EQ(copy.dock->contact_pad_width_mm, original.dock->contact_pad_width_mm);
      expectSameBox(copy.dock->guides[0], original.dock->guides[0]);
    }
    ASSERT_EQ(copy.home.has_value(), original.home.has_value());
    if (original.home) {
      EXPECT_EQ(copy.home->x_mm, original.home->x_mm);
      EXPECT_EQ(copy.home->heading_deg, original.home->heading_deg);
    }
    ASSERT_EQ(copy.other_cairns.size(), original.other_cairns.size());
    // Kept header lines are written before the cairns: compare each group in its order.
    auto byGroup = [](const LabMap& map) {
      std::vector<std::string> header, cairns;
      for (const OtherCairn& other : map.other_cairns) {
        (other.type.ends_with(":") ? header : cairns).push_back(other.text);
      }
      header.insert(header.end(), cairns.begin(), cairns.end());
      return header;
    };
    EXPECT_EQ(byGroup(copy), byGroup(original));
    EXPECT_EQ(copy.category, original.category);
    EXPECT_EQ(copy.sources, original.sources);
    ASSERT_EQ(copy.scans.size(), original.scans.size());
    for (std::size_t i = 0; i < original.scans.size(); ++i) {
      EXPECT_EQ(copy.scans[i].name, original.scans[i].name);
      EXPECT_EQ(copy.scans[i].points.size(), original.scans[i].points.size());
      EXPECT_EQ(copy.scans[i].lines.size(), original.scans[i].lines.size());
    }
  }
}

TEST(MapLoader, DescribeMapSummarisesTheLab) {
  const LabMap lab = loadMap(kRepoMaps / "lab.map");
  const std::string text = describeMap(lab);
  for (const char* expected :
       {"walls: 8 segments", "obstacles: 11", "\"Table\": 1600 x 900 mm at (4400, 2750)",
        "green tape: 420 mm across x 180 mm deep, centre (2000, 4270)",
        "yellow strip: (2000, 4270) -> (2000, 5950), 1680 mm long, 50 mm wide",
        "funnel 700 mm at the mouth -> 440 mm at the contacts, 400 mm deep",
        "docked pose (2000, 5390) heading 90 deg",
        "yellow strip: 1380 mm before the contacts, 300 mm past them",
        "home: (6900, 1000) heading 135 deg", "distractors: 2"}) {
    EXPECT_NE(text.find(expected), std::string::npos) << "missing '" << expected << "' in:\n"
                                                      << text;
  }
}

}  // namespace
}  // namespace speedy::world
