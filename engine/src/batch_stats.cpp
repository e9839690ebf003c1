#include "speedy/engine/batch_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>

namespace speedy::engine {

Interval wilsonInterval(std::size_t successes, std::size_t trials, double z) {
  if (trials == 0) return {0.0, 1.0};
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / n;
  const double z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half_width = z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / (1.0 + z2 / n);
  return {std::max(0.0, centre - half_width), std::min(1.0, centre + half_width)};
}

double percentile(std::vector<double> values, double percent) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double position = std::clamp(percent, 0.0, 100.0) / 100.0 * (values.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return values[below] + (values[above] - values[below]) * fraction;
}

namespace {

nlohmann::json numberOrNull(double value) {
  return std::isnan(value) ? nlohmann::json(nullptr) : nlohmann::json(value);
}

nlohmann::json summarizeOutcomes(const std::vector<TrialRecord>& records) {
  std::map<std::string, std::size_t> outcomes;
  std::vector<double> dock_times_s;
  std::size_t errors = 0;
  for (const TrialRecord& record : records) {
    if (record.result.outcome == Outcome::kError) {
      ++errors;
      continue;
    }
    ++outcomes[toString(record.result.outcome)];
    if (record.result.outcome == Outcome::kDocked && record.result.time_to_dock_s) {
      dock_times_s.push_back(*record.result.time_to_dock_s);
    }
  }
  const std::size_t judged = records.size() - errors;
  const std::size_t docked = outcomes.count("DOCKED") ? outcomes["DOCKED"] : 0;
  const Interval interval = wilsonInterval(docked, judged);
  double mean_s = std::numeric_limits<double>::quiet_NaN();
  if (!dock_times_s.empty()) {
    mean_s = 0.0;
    for (double time_s : dock_times_s) mean_s += time_s;
    mean_s /= static_cast<double>(dock_times_s.size());
  }
  nlohmann::json summary;
  summary["trials"] = records.size();
  summary["errors"] = errors;
  summary["judged"] = judged;
  summary["outcomes"] = outcomes;
  summary["success_rate"] =
      judged == 0 ? 0.0 : static_cast<double>(docked) / static_cast<double>(judged);
  summary["wilson_low"] = interval.low;
  summary["wilson_high"] = interval.high;
  summary["time_to_dock_s"] = {{"p50", numberOrNull(percentile(dock_times_s, 50))},
                               {"p90", numberOrNull(percentile(dock_times_s, 90))},
                               {"max", numberOrNull(percentile(dock_times_s, 100))},
                               {"mean", numberOrNull(mean_s)}};
  summary["false_docks"] = outcomes.count("FALSE_DOCK") ? outcomes["FALSE_DOCK"] : 0;
  return summary;
}

// The localization figures of the judged trials that have them; empty when none has.
std::optional<nlohmann::json> summarizeLocalization(const std::vector<TrialRecord>& records) {
  std::size_t trials = 0, wrong = 0;
  std::vector<double> converge_s, position_p50_mm, position_p95_mm, heading_p50_deg,
      heading_p95_deg;
  for (const TrialRecord& record : records) {
    if (record.result.outcome == Outcome::kError || !record.result.localization) continue;
    const LocalizationResult& localization = *record.result.localization;
    ++trials;
    if (localization.wrong_convergence) ++wrong;
    if (localization.converge_time_s) converge_s.push_back(*localization.converge_time_s);
    if (localization.position_error_p50_mm) {
      position_p50_mm.push_back(*localization.position_error_p50_mm);
      position_p95_mm.push_back(*localization.position_error_p95_mm);
      heading_p50_deg.push_back(*localization.heading_error_p50_deg);
      heading_p95_deg.push_back(*localization.heading_error_p95_deg);
    }
  }
  if (trials == 0) return std::nullopt;
  nlohmann::json summary;
  summary["trials"] = trials;
  summary["converged_trials"] = converge_s.size();
  summary["time_to_converge_s"] = {{"p50", numberOrNull(percentile(converge_s, 50))},
                                   {"p90", numberOrNull(percentile(converge_s, 90))}};
  summary["position_error_mm"] = {{"p50", numberOrNull(percentile(position_p50_mm, 50))},
                                  {"p95", numberOrNull(percentile(position_p95_mm, 95))}};
  summary["heading_error_deg"] = {{"p50", numberOrNull(percentile(heading_p50_deg, 50))},
                                  {"p95", numberOrNull(percentile(heading_p95_deg, 95))}};
  summary["wrong_convergences"] = wrong;
  summary["wrong_convergence_rate"] = static_cast<double>(wrong) / static_cast<double>(trials);
  return summary;
}

}  // namespace

nlohmann::json summarizeTrials(const std::vector<TrialRecord>& records) {
  nlohmann::json summary = summarizeOutcomes(records);
  if (const std::optional<nlohmann::json> localization = summarizeLocalization(records)) {
    summary["localization"] = *localization;
  }
  std::map<std::string, std::vector<TrialRecord>> by_group;
  for (const TrialRecord& record : records) {
    if (record.realism) by_group[record.realism->group].push_back(record);
  }
  if (by_group.empty()) return summary;
  nlohmann::json groups = nlohmann::json::object();
  for (const auto& [group, members] : by_group) {
    const nlohmann::json part = summarizeOutcomes(members);
    groups[group] = {{"trials", part["judged"]},
                     {"success_rate", part["success_rate"]},
                     {"wilson_low", part["wilson_low"]},
                     {"wilson_high", part["wilson_high"]},
                     {"time_to_dock_p50_s", part["time_to_dock_s"]["p50"]},
                     {"false_docks", part["false_docks"]}};
  }
  summary["realism_groups"] = groups;
  return summary;
}

}  // namespace speedy::engine
