#include "speedy/engine/batch_stats.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace speedy::engine {
namespace {

TEST(WilsonInterval, MatchesTheTextbookValues) {
  // 95 of 100: the Wilson 95 % interval is [0.888, 0.978].
  const Interval interval = wilsonInterval(95, 100);
  EXPECT_NEAR(interval.low, 0.8882, 1e-3);
  EXPECT_NEAR(interval.high, 0.9785, 1e-3);
}

TEST(WilsonInterval, StaysInsideZeroOneAtTheExtremes) {
  const Interval all = wilsonInterval(1000, 1000);
  EXPECT_LT(all.low, 1.0);
  EXPECT_GT(all.low, 0.99);
  EXPECT_DOUBLE_EQ(all.high, 1.0);
  const Interval none = wilsonInterval(0, 10);
  EXPECT_DOUBLE_EQ(none.low, 0.0);
  EXPECT_GT(none.high, 0.2);
  const Interval empty = wilsonInterval(0, 0);
  EXPECT_DOUBLE_EQ(empty.low, 0.0);
  EXPECT_DOUBLE_EQ(empty.high, 1.0);
}

TEST(Percentile, InterpolatesBetweenRanks) {
  EXPECT_DOUBLE_EQ(percentile({3, 1, 2, 4}, 50), 2.5);
  EXPECT_DOUBLE_EQ(percentile({3, 1, 2, 4}, 100), 4);
  EXPECT_DOUBLE_EQ(percentile({3, 1, 2, 4}, 0), 1);
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}

TrialRecord recordOf(std::uint64_t index, Outcome outcome, std::optional<double> dock_s = {}) {
  TrialRecord record;
  record.index = index;
  record.result.outcome = outcome;
  record.result.time_to_dock_s = dock_s;
  return record;
}

TEST(SummarizeTrials, CountsOutcomesAndDockTimes) {
  const std::vector<TrialRecord> records = {
      recordOf(0, Outcome::kDocked, 10.0),
      recordOf(1, Outcome::kDocked, 30.0),
      recordOf(2, Outcome::kTimeout),
      recordOf(3, Outcome::kFalseDock),
  };
  const nlohmann::json summary = summarizeTrials(records);
  EXPECT_EQ(summary["trials"], 4);
  EXPECT_EQ(summary["outcomes"]["DOCKED"], 2);
  EXPECT_EQ(summary["outcomes"]["TIMEOUT"], 1);
  EXPECT_EQ(summary["false_docks"], 1);
  EXPECT_EQ(summary["errors"], 0);
  EXPECT_DOUBLE_EQ(summary["success_rate"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(summary["time_to_dock_s"]["p50"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(summary["time_to_dock_s"]["max"].get<double>(), 30.0);
  EXPECT_LT(summary["wilson_low"].get<double>(), 0.5);
  EXPECT_GT(summary["wilson_high"].get<double>(), 0.5);
}

TEST(SummarizeTrials, GivesTheLocalizationFiguresWhenTheTrialsHaveThem) {
  EXPECT_FALSE(summarizeTrials({recordOf(0, Outcome::kDocked, 10.0)}).contains("localization"));
  std::vector<TrialRecord> records;
  for (int k = 0; k < 4; ++k) {
    TrialRecord record = recordOf(static_cast<std::uint64_t>(k), Outcome::kDocked, 30.0);
    LocalizationResult localization;
    localization.converge_time_s = 10.0 * (k + 1);  // 10, 20, 30, 40
    localization.position_error_p50_mm = 20.0 * (k + 1);
    localization.position_error_p95_mm = 100.0 * (k + 1);
    localization.heading_error_p50_deg = 1.0 * (k + 1);
    localization.heading_error_p95_deg = 5.0;
    localization.wrong_convergence = k == 3;
    record.result.localization = localization;
    records.push_back(record);
  }
  // One that never converged.
  records.push_back(recordOf(4, Outcome::kStuck));
  records.back().result.localization = LocalizationResult{};
  const nlohmann::json summary = summarizeTrials(records)["localization"];
  EXPECT_EQ(summary["trials"], 5);
  EXPECT_EQ(summary["converged_trials"], 4);
  EXPECT_DOUBLE_EQ(summary["time_to_converge_s"]["p50"].get<double>(), 25.0);
  EXPECT_DOUBLE_EQ(summary["time_to_converge_s"]["p90"].get<double>(), 37.0);
  EXPECT_DOUBLE_EQ(summary["position_error_mm"]["p50"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(summary["position_error_mm"]["p95"].get<double>(), 385.0);
  EXPECT_DOUBLE_EQ(summary["heading_error_deg"]["p50"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(summary["heading_error_deg"]["p95"].get<double>(), 5.0);
  EXPECT_EQ(summary["wrong_convergences"], 1);
  EXPECT_DOUBLE_EQ(summary["wrong_convergence_rate"].get<double>(), 0.2);
}

TEST(SummarizeTrials, CountsErrorsApartFromTheDockingOutcomes) {
  // A trial that never ran to a verdict says nothing about docking: it is counted, but not as an
  // outcome and not in the success rate.
  const std::vector<TrialRecord> records = {
      recordOf(0, Outcome::kDocked, 10.0),
      recordOf(1, Outcome::kTimeout),
      failedTrialRecord(2, "worker process died with signal 9"),
  };
  const nlohmann::json summary = summarizeTrials(records);
  EXPECT_EQ(summary["trials"], 3);
  EXPECT_EQ(summary["errors"], 1);
  EXPECT_EQ(summary["judged"], 2);
  EXPECT_FALSE(summary["outcomes"].contains("ERROR"));
  EXPECT_DOUBLE_EQ(summary["success_rate"].get<double>(), 0.5);
}

}  // namespace
}  // namespace speedy::engine
