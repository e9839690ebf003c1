#pragma once
// Statistics over trial records: success rate with a Wilson score interval, percentiles, and the
// batch summary written to summary.json.

#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

#include "speedy/engine/trial_record.hpp"

namespace speedy::engine {

struct Interval {
  double low = 0.0;
  double high = 0.0;
};

// The Wilson score interval for `successes` out of `trials` at normal quantile `z` (1.96 = 95 %).
// Zero trials give [0, 1].
Interval wilsonInterval(std::size_t successes, std::size_t trials, double z = 1.96);

// Linear-interpolated percentile (0..100) of `values`; NaN for an empty set.
double percentile(std::vector<double> values, double percent);

// The summary of a batch: trials (every record), errors (the trials that did not run to a verdict:
// ERROR), judged (the others), outcomes (counts per docking outcome, without ERROR), success_rate
// (DOCKED share of the judged trials) and its wilson_low/high, time_to_dock_s {p50, p90, max,
// mean}, false_docks; with realism, realism_groups: per draw group ("all", or a factor alone in an
// ablation) its trials, success_rate, wilson_low/high, time_to_dock_p50_s and false_docks; when
// trials carry localization figures (navigate profile), localization: trials, converged_trials,
// time_to_converge_s {p50, p90} (over the converged trials), position_error_mm and
// heading_error_deg {p50: the median of the trials' medians, p95: the 95th percentile of the
// trials' 95th percentiles}, wrong_convergences and wrong_convergence_rate (their share of the
// trials).
nlohmann::json summarizeTrials(const std::vector<TrialRecord>& records);

}  // namespace speedy::engine
