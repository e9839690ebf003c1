#pragma once
// The beam model's expected range (MonteCarloLocalizer's sensor model) as a table over the map:
// for each cell of the distance grid and each absolute beam direction, the nearest echoing surface
// within a transducer's cone (the shortest of the cone's rays, LikelihoodField::rayMm) cast from
// the cell's centre along the direction's bin centre, capped at the usable range, in whole mm.
// Entries are cast on first use and kept (a belief visits few cells, and comes back to them), so
// that a particle's reading costs one lookup instead of the cone's ray casts.
//
// The quantisation, stated: a lookup at point p along direction d returns the cone cast from the
// centre of p's cell (at most cell_mm / sqrt(2) from p) along the bin centre nearest d (at most half
// a bin from d), rounded to the mm. The bin count is the fewest for which half a bin, at the usable
// range, moves the beam's end sideways by at most `lateral_error_mm` (the hit model's sigma: an
// error the sensor model does not resolve). A point off the grid (outside the map's bounds) is cast
// exactly.
//
// An entry depends only on the grid and the cone, so a table is shared between the localizers a
// thread builds one after another on the same map (a batch worker's trials: forMap()); the values,
// and so every result, are the same as a fresh table's.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "speedy/controller/nav/likelihood_field.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::controller::nav {

class ExpectedRangeTable {
 public:
  // The cone: `cone_rays` rays spread evenly over `cone_deg` about the beam's direction (one ray
  // along it when cone_rays is 1). Throws std::invalid_argument naming the value when cone_rays < 1,
  // cone_deg < 0, lateral_error_mm <= 0, reach_mm is not in (0, 65534] (entries are uint16 mm,
  // one value kept for "not cast yet"), or when the table would hold more than `max_entries`
  // (2 bytes each: the default, 100 MB, is two thirds of a batch worker's memory budget of 150 MB).
  ExpectedRangeTable(LikelihoodField field, double cone_deg, int cone_rays, double reach_mm,
                     double lateral_error_mm, std::size_t max_entries = kMaxEntries);
  // The table for `map`'s distance grid and the cone: one this thread built before for the same
  // grid and cone that no one holds any more (its entries cast so far kept), else a new one. Two
  // holders never share a table (its entries are filled in on lookup). Throws as the constructor.
  static std::shared_ptr<ExpectedRangeTable> forMap(const world::LabMap& map, double cone_deg,
                                                    int cone_rays, double reach_mm,
                                                    double lateral_error_mm,
                                                    std::size_t max_entries = kMaxEntries);
  static constexpr std::size_t kMaxEntries = 50'000'000;

  // The nearest surface within the cone about `direction_rad` from `origin`, capped at reach_mm,
  // quantised as the header says.
  double rangeMm(world::Point2 origin, double direction_rad) const;
  // The same cone cast exactly from `origin` along `direction_rad` (what an entry holds, before its
  // rounding to the mm).
  double coneMm(world::Point2 origin, double direction_rad) const;

  const LikelihoodField& field() const { return field_; }
  int bins() const { return bins_; }
  double binRad() const { return bin_rad_; }
  // Entries cast so far.
  std::size_t castEntries() const { return cast_entries_; }

 private:
  LikelihoodField field_;
  double cone_deg_;
  int cone_rays_;
  std::vector<double> cone_offsets_rad_;
  double reach_mm_;
  double lateral_error_mm_;
  std::size_t max_entries_;
  int bins_ = 0;
  double bin_rad_ = 0.0;
  // Row-major cells, then bins; kNotCast until first use.
  mutable std::vector<std::uint16_t> range_mm_;
  mutable std::size_t cast_entries_ = 0;
};

}  // namespace speedy::controller::nav
