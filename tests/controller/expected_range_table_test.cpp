// The beam model's expected-range table against the exact cone cast it stands for: every entry of
// a small room, looked up from anywhere in its cell and its direction bin, is the cone cast from
// the cell's centre along the bin's centre, to the mm; the bin count is the fewest that keeps half
// a bin, at the reach, within the lateral error; off the grid the cast is exact.

#include "speedy/controller/nav/expected_range_table.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "speedy/controller/nav/likelihood_field.hpp"

namespace speedy::controller::nav {
namespace {

using world::Point2;

// A 2 m x 1.5 m room with a box and a tilted box in it.
world::LabMap smallRoom() {
  world::LabMap map;
  map.min_pos = {0, 0};
  map.max_pos = {2000, 1500};
  const Point2 corners[] = {{0, 0}, {2000, 0}, {2000, 1500}, {0, 1500}};
  for (int k = 0; k < 4; ++k) map.walls.push_back({corners[k], corners[(k + 1) % 4]});
  for (const auto& [x_mm, y_mm, heading_deg] :
       {std::tuple{1400.0, 1000.0, 0.0}, std::tuple{600.0, 400.0, 30.0}}) {
    world::BoxObstacle obstacle;
    obstacle.footprint.center = {x_mm, y_mm};
    obstacle.footprint.length_mm = 300;
    obstacle.footprint.width_mm = 200;
    obstacle.footprint.heading_deg = heading_deg;
    map.obstacles.push_back(obstacle);
  }
  map.home = robot::Pose2D{1000, 750, 0};
  return map;
}

// The beam model's cone, written out: five rays over 30 deg, the nearest wins, capped at reach.
double coneCastMm(const LikelihoodField& field, Point2 origin, double direction_rad,
                  double reach_mm) {
  double nearest_mm = reach_mm;
  for (const double offset_deg : {-15.0, -7.5, 0.0, 7.5, 15.0}) {
    const double angle_rad = direction_rad + offset_deg * std::numbers::pi / 180.0;
    nearest_mm = std::min(
        nearest_mm, field.rayMm(origin, std::cos(angle_rad), std::sin(angle_rad), nearest_mm));
  }
  return nearest_mm;
}

TEST(ExpectedRangeTable, EveryEntryIsTheConeCastFromItsCellCentreAlongItsBinCentre) {
  const world::LabMap map = smallRoom();
  const double reach_mm = 5000.0;
  const ExpectedRangeTable table(LikelihoodField(map), 30.0, 5, reach_mm, 100.0);
  const LikelihoodField field(map);
  const double cell_mm = field.cellMm();
  const double bin_rad = 2.0 * std::numbers::pi / table.bins();
  // From anywhere in a cell (its centre, near its corners) along anywhere in a bin (its centre,
  // near its edges, and a whole turn on): the one entry, the cast from the centres, rounded.
  const double inside = 0.49;
  int mismatches = 0;
  for (int row = 0; row < field.rows(); ++row) {
    for (int column = 0; column < field.columns(); ++column) {
      const Point2 centre{(column + 0.5) * cell_mm, (row + 0.5) * cell_mm};
      for (int bin = 0; bin < table.bins(); ++bin) {
        const double exact_mm = coneCastMm(field, centre, bin * bin_rad, reach_mm);
        for (const double across : {0.0, -inside, inside}) {
          for (const double along : {0.0, -inside, inside}) {
            const Point2 at{centre.x_mm + across * cell_mm, centre.y_mm + along * cell_mm};
            for (const double turn : {0.0, -inside, inside, 2.0 * table.bins() - inside}) {
              const double looked_up_mm = table.rangeMm(at, (bin + turn) * bin_rad);
              if (!(std::abs(looked_up_mm - exact_mm) <= 0.5)) ++mismatches;
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
  // Each entry cast once.
  EXPECT_EQ(table.castEntries(),
            static_cast<std::size_t>(field.rows()) * field.columns() * table.bins());
}

TEST(ExpectedRangeTable, TheBinsAreTheFewestThatKeepHalfABinAtTheReachWithinTheLateralError) {
  const world::LabMap map = smallRoom();
  for (const auto& [reach_mm, lateral_mm, bins] :
       {std::tuple{5000.0, 100.0, 158}, std::tuple{3000.0, 50.0, 189},
        std::tuple{1000.0, 1000.0, 4}}) {
    const ExpectedRangeTable table(LikelihoodField(map), 30.0, 5, reach_mm, lateral_mm);
    EXPECT_EQ(table.bins(), bins) << reach_mm << " mm, " << lateral_mm << " mm";
    EXPECT_LE(reach_mm * table.binRad() / 2.0, lateral_mm);
    EXPECT_GT(reach_mm * std::numbers::pi / (table.bins() - 1), lateral_mm);
  }
}

TEST(ExpectedRangeTable, EntriesStopAtTheReachAndOffTheGridTheCastIsExact) {
  const world::LabMap map = smallRoom();
  const double reach_mm = 800.0;
  const ExpectedRangeTable table(LikelihoodField(map), 30.0, 5, reach_mm, 100.0);
  const LikelihoodField field(map);
  // North from 400 mm above the south wall and south from 300 mm below the north one: the walls
  // are more than a metre away, beyond the reach, and the boxes out of the cone.
  EXPECT_EQ(table.rangeMm({1000, 400}, std::numbers::pi / 2), reach_mm);
  EXPECT_EQ(table.rangeMm({1000, 1200}, -std::numbers::pi / 2), reach_mm);
  // Facing the south wall from 300 mm: the wall's distance, to about half a cell.
  EXPECT_NEAR(table.rangeMm({1000, 300}, -std::numbers::pi / 2), 300.0, 0.5 * field.cellMm());
  // Off the grid (west of the bounds, looking in): the cone cast from the point itself.
  const Point2 outside{-300, 700};
  EXPECT_EQ(table.rangeMm(outside, 0.1), coneCastMm(field, outside, 0.1, reach_mm));
  EXPECT_EQ(table.castEntries(), 3u);
}

TEST(ExpectedRangeTable, AThreadsTableIsHandedOutAgainOnceNoOneHoldsIt) {
  const world::LabMap map = smallRoom();
  std::shared_ptr<ExpectedRangeTable> first = ExpectedRangeTable::forMap(map, 30, 5, 5000, 100);
  first->rangeMm({1000, 750}, 0.0);
  // While it is held, another holder gets a table of its own.
  const std::shared_ptr<ExpectedRangeTable> second =
      ExpectedRangeTable::forMap(map, 30, 5, 5000, 100);
  EXPECT_NE(second.get(), first.get());
  EXPECT_EQ(second->castEntries(), 0u);
  const ExpectedRangeTable* const first_table = first.get();
  first.reset();
  // Let go of: handed out again for the same grid and cone, its cast entry kept.
  std::shared_ptr<ExpectedRangeTable> again = ExpectedRangeTable::forMap(map, 30, 5, 5000, 100);
  EXPECT_EQ(again.get(), first_table);
  EXPECT_EQ(again->castEntries(), 1u);
  EXPECT_EQ(again->rangeMm({1000, 750}, 0.0), second->rangeMm({1000, 750}, 0.0));
  again.reset();
  // Another cone, another reach, or a map with a box moved: not that table.
  EXPECT_NE(ExpectedRangeTable::forMap(map, 20, 5, 5000, 100).get(), first_table);
  EXPECT_NE(ExpectedRangeTable::forMap(map, 30, 5, 4000, 100).get(), first_table);
  world::LabMap moved = map;
  moved.obstacles.front().footprint.center.x_mm += 200;
  EXPECT_NE(ExpectedRangeTable::forMap(moved, 30, 5, 5000, 100).get(), first_table);
}

TEST(ExpectedRangeTable, BadParametersAreRefusedByName) {
  const world::LabMap map = smallRoom();
  const auto refusal = [&](double cone_deg, int cone_rays, double reach_mm, double lateral_mm,
                           std::size_t max_entries) {
    try {
      ExpectedRangeTable(LikelihoodField(map), cone_deg, cone_rays, reach_mm, lateral_mm,
                         max_entries);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal(30, 0, 5000, 100, 50'000'000).find("cone_rays 0"), std::string::npos);
  EXPECT_NE(refusal(-1, 5, 5000, 100, 50'000'000).find("cone_deg -1"), std::string::npos);
  EXPECT_NE(refusal(30, 5, 70000, 100, 50'000'000).find("reach 70000"), std::string::npos);
  EXPECT_NE(refusal(30, 5, 5000, 0, 50'000'000).find("lateral error 0"), std::string::npos);
  // 41 x 31 cells x 158 directions is 200,818 entries.
  EXPECT_NE(refusal(30, 5, 5000, 100, 200'000).find("exceed 200000 entries"), std::string::npos);
  EXPECT_EQ(refusal(30, 5, 5000, 100, 200'818), "accepted");
}

}  // namespace
}  // namespace speedy::controller::nav
