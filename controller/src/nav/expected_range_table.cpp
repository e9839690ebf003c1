#include "speedy/controller/nav/expected_range_table.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace speedy::controller::nav {
namespace {

// An entry not cast yet; every cast entry is at most the reach, below it.
constexpr std::uint16_t kNotCast = 0xFFFF;

}  // namespace

ExpectedRangeTable::ExpectedRangeTable(LikelihoodField field, double cone_deg, int cone_rays,
                                       double reach_mm, double lateral_error_mm,
                                       std::size_t max_entries)
    : field_(std::move(field)),
      cone_deg_(cone_deg),
      cone_rays_(cone_rays),
      reach_mm_(reach_mm),
      lateral_error_mm_(lateral_error_mm),
      max_entries_(max_entries) {
  if (cone_rays < 1) {
    throw std::invalid_argument("expected-range table: cone_rays " + std::to_string(cone_rays) +
                                " (need at least 1)");
  }
  if (!(cone_deg >= 0.0)) {
    throw std::invalid_argument("expected-range table: cone_deg " + std::to_string(cone_deg) +
                                " (need >= 0)");
  }
  if (!(reach_mm > 0.0) || !(reach_mm <= kNotCast - 1)) {
    throw std::invalid_argument("expected-range table: reach " + std::to_string(reach_mm) +
                                " mm (need 0 < reach <= " + std::to_string(kNotCast - 1) +
                                " mm: entries are whole mm in 16 bits)");
  }
  if (!(lateral_error_mm > 0.0)) {
    throw std::invalid_argument("expected-range table: lateral error " +
                                std::to_string(lateral_error_mm) + " mm (need > 0)");
  }
  for (int ray = 0; ray < cone_rays; ++ray) {
    const double offset_deg =
        cone_rays == 1 ? 0.0 : cone_deg * (static_cast<double>(ray) / (cone_rays - 1) - 0.5);
    cone_offsets_rad_.push_back(offset_deg * std::numbers::pi / 180.0);
  }
  // Half a bin, pi / bins, at the reach moves the beam's end sideways by reach * pi / bins.
  const double bins = std::ceil(std::numbers::pi * reach_mm / lateral_error_mm);
  if (bins > static_cast<double>(max_entries)) {
    throw std::invalid_argument("expected-range table: " + std::to_string(bins) +
                                " direction bins for a lateral error of " +
                                std::to_string(lateral_error_mm) + " mm (at most " +
                                std::to_string(max_entries) + " entries)");
  }
  bins_ = static_cast<int>(bins);
  bin_rad_ = 2.0 * std::numbers::pi / bins_;
  const double entries = static_cast<double>(field_.columns()) * field_.rows() * bins_;
  if (entries > static_cast<double>(max_entries)) {
    throw std::invalid_argument("expected-range table: " + std::to_string(field_.columns()) +
                                " x " + std::to_string(field_.rows()) + " cells x " +
                                std::to_string(bins_) + " directions (reach " +
                                std::to_string(reach_mm) + " mm, lateral error " +
                                std::to_string(lateral_error_mm) + " mm) exceed " +
                                std::to_string(max_entries) + " entries");
  }
  range_mm_.assign(static_cast<std::size_t>(entries), kNotCast);
}

std::shared_ptr<ExpectedRangeTable> ExpectedRangeTable::forMap(const world::LabMap& map,
                                                               double cone_deg, int cone_rays,
                                                               double reach_mm,
                                                               double lateral_error_mm,
                                                               std::size_t max_entries) {
  // This thread's tables, newest last; those no localizer holds (use_count 1) are handed out again.
  // A batch worker alternates between few maps: two idle tables are kept at most.
  constexpr std::size_t kIdleTablesKept = 2;
  thread_local std::vector<std::shared_ptr<ExpectedRangeTable>> tables;
  LikelihoodField field(map);
  for (const std::shared_ptr<ExpectedRangeTable>& table : tables) {
    if (table.use_count() == 1 && table->cone_deg_ == cone_deg && table->cone_rays_ == cone_rays &&
        table->reach_mm_ == reach_mm && table->lateral_error_mm_ == lateral_error_mm &&
        table->max_entries_ == max_entries && table->field_ == field) {
      return table;
    }
  }
  auto table = std::make_shared<ExpectedRangeTable>(std::move(field), cone_deg, cone_rays, reach_mm,
                                                    lateral_error_mm, max_entries);
  std::size_t idle = 0;
  for (const std::shared_ptr<ExpectedRangeTable>& kept : tables) idle += kept.use_count() == 1;
  for (auto kept = tables.begin(); idle >= kIdleTablesKept && kept != tables.end();) {
    if (kept->use_count() == 1) {
      kept = tables.erase(kept);
      --idle;
    } else {
      ++kept;
    }
  }
  tables.push_back(table);
  return table;
}

double ExpectedRangeTable::coneMm(world::Point2 origin, double direction_rad) const {
  double nearest_mm = reach_mm_;
  for (const double offset_rad : cone_offsets_rad_) {
    const double angle_rad = direction_rad + offset_rad;
    nearest_mm = std::min(
        nearest_mm, field_.rayMm(origin, std::cos(angle_rad), std::sin(angle_rad), nearest_mm));
  }
  return nearest_mm;
}

double ExpectedRangeTable::rangeMm(world::Point2 origin, double direction_rad) const {
  const double cell_mm = field_.cellMm();
  const double column_at = std::floor((origin.x_mm - field_.minPos().x_mm) / cell_mm);
  const double row_at = std::floor((origin.y_mm - field_.minPos().y_mm) / cell_mm);
  if (!(column_at >= 0.0 && column_at < field_.columns() && row_at >= 0.0 &&
        row_at < field_.rows())) {
    return coneMm(origin, direction_rad);
  }
  const auto column = static_cast<int>(column_at), row = static_cast<int>(row_at);
  // The nearest bin centre (bin b is centred on b * bin_rad_).
  const auto turns = static_cast<long>(std::floor(direction_rad / bin_rad_ + 0.5));
  const auto bin = static_cast<int>(((turns % bins_) + bins_) % bins_);
  std::uint16_t& entry =
      range_mm_[(static_cast<std::size_t>(row) * field_.columns() + column) * bins_ + bin];
  if (entry == kNotCast) {
    const world::Point2 centre{field_.minPos().x_mm + (column + 0.5) * cell_mm,
                               field_.minPos().y_mm + (row + 0.5) * cell_mm};
    entry = static_cast<std::uint16_t>(std::lround(coneMm(centre, bin * bin_rad_)));
    ++cast_entries_;
  }
  return entry;
}

}  // namespace speedy::controller::nav
