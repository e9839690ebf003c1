// --realism: factor names, per-trial draws, ablation groups, records and summaries.

#include "speedy/engine/realism.hpp"

#include <unistd.h>

#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "speedy/engine/batch.hpp"
#include "speedy/engine/batch_stats.hpp"
#include "speedy/engine/config.hpp"
#include "speedy/engine/trial_record.hpp"
#include "speedy/world/map_loader.hpp"

namespace speedy::engine {
namespace {

RealismPlan randomized(std::string_view factors = "all", bool ablation = false) {
  RealismPlan plan;
  plan.mode = RealismMode::kRandomized;
  plan.factors = parseRealismFactors(factors);
  plan.ablation = ablation;
  return plan;
}

TEST(RealismFactors, AllNamesEveryFactorOnceAndListsRoundTrip) {
  const std::vector<std::string> names = realismFactorNames();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  EXPECT_EQ(factorNames(parseRealismFactors("all")), names);
  EXPECT_EQ(factorNames(parseRealismFactors("motor_lag,wheel_track")),
            (std::vector<std::string>{"wheel_track", "motor_lag"}));
}

TEST(RealismFactors, UnknownOrRepeatedFactorIsAClearError) {
  try {
    parseRealismFactors("wheel_track,glare");
    FAIL() << "an unknown factor was accepted";
  } catch (const std::invalid_argument& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("'glare'"), std::string::npos) << what;
    EXPECT_NE(what.find("motor_lag"), std::string::npos) << "lists the known factors: " << what;
  }
  EXPECT_THROW(parseRealismFactors("motor_lag,motor_lag"), std::invalid_argument);
  EXPECT_THROW(parseRealismFactors(""), std::invalid_argument);
  EXPECT_THROW(parseRealismMode("random"), std::invalid_argument);
}

TEST(RealismPlanTest, NominalDrawsNothingAndAblationNeedsRandomized) {
  const TrialRealism nominal = drawTrialRealism(RealismPlan{}, RealismRanges{}, 42, 3);
  EXPECT_EQ(nominal, TrialRealism{});
  EXPECT_TRUE(world::isNominal(nominal.sim));
  RealismPlan bad;
  bad.ablation = true;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

TEST(RealismPlanTest, RandomizedDrawDependsOnTheTrialSeedOnly) {
  const RealismPlan plan = randomized();
  const TrialRealism first = drawTrialRealism(plan, RealismRanges{}, 42, 0);
  EXPECT_EQ(first.group, "all");
  EXPECT_FALSE(world::isNominal(first.sim));
  EXPECT_EQ(drawTrialRealism(plan, RealismRanges{}, 42, 7), first) << "index only picks a group";
  EXPECT_NE(drawTrialRealism(plan, RealismRanges{}, 43, 0), first);
}

TEST(RealismPlanTest, AblationCyclesThroughAllThenEachFactorAlone) {
  const RealismPlan plan = randomized("wheel_track,motor_lag", true);
  EXPECT_EQ(ablationGroups(plan), (std::vector<std::string>{"all", "wheel_track", "motor_lag"}));
  const TrialRealism all = drawTrialRealism(plan, RealismRanges{}, 9, 0);
  const TrialRealism track = drawTrialRealism(plan, RealismRanges{}, 9, 1);
  const TrialRealism lag = drawTrialRealism(plan, RealismRanges{}, 9, 2);
  EXPECT_EQ(all.group, "all");
  EXPECT_NE(all.sim.wheel_track_error, 0.0);
  EXPECT_NE(all.sim.motor_lag_s, 0.0);
  EXPECT_EQ(track.group, "wheel_track");
  EXPECT_EQ(track.sim.wheel_track_error, all.sim.wheel_track_error)
      << "a factor draws the same value alone as together";
  EXPECT_EQ(track.sim.motor_lag_s, 0.0);
  EXPECT_EQ(lag.group, "motor_lag");
  EXPECT_EQ(lag.sim.wheel_track_error, 0.0);
  EXPECT_EQ(drawTrialRealism(plan, RealismRanges{}, 9, 3).group, "all");
}

TEST(RealismJson, RoundTripsAndRejectsWhatIsNotARealismDraw) {
  const TrialRealism drawn = drawTrialRealism(randomized(), RealismRanges{}, 5);
  EXPECT_EQ(trialRealismFromJson(toJson(drawn)), drawn);
  nlohmann::json unknown = toJson(drawn);
  unknown["sim"]["glare"] = 1.0;
  EXPECT_THROW(trialRealismFromJson(unknown), std::invalid_argument);
  nlohmann::json missing = toJson(drawn);
  missing["sim"].erase("motor_lag_s");
  EXPECT_THROW(trialRealismFromJson(missing), std::invalid_argument);
  nlohmann::json mistyped = toJson(drawn);
  mistyped["sim"]["sonar_specular"] = 1.0;
  EXPECT_THROW(trialRealismFromJson(mistyped), std::invalid_argument);
  nlohmann::json extra = toJson(drawn);
  extra["mode"] = "randomized";
  EXPECT_THROW(trialRealismFromJson(extra), std::invalid_argument);
}

TEST(RealismRecords, NominalRecordHasNoRealismKeyARandomizedOneRoundTrips) {
  TrialRecord record;
  record.index = 4;
  record.trial_seed = 77;
  record.result.outcome = Outcome::kDocked;
  EXPECT_FALSE(toJson(record).contains("realism"));
  record.realism = drawTrialRealism(randomized(), RealismRanges{}, 77);
  const nlohmann::json json = toJson(record);
  ASSERT_TRUE(json.contains("realism"));
  const TrialRecord back = trialRecordFromJson(json);
  ASSERT_TRUE(back.realism.has_value());
  EXPECT_EQ(*back.realism, *record.realism);
  nlohmann::json broken = json;
  broken["realism"]["sim"].erase("wheel_track_error");
  EXPECT_THROW(trialRecordFromJson(broken), std::invalid_argument);
}

TEST(RealismSummary, GivesEachGroupItsRateAndMedianTime) {
  std::vector<TrialRecord> records;
  const auto add = [&](const std::string& group, Outcome outcome, double time_s) {
    TrialRecord record;
    record.index = records.size();
    record.realism = TrialRealism{};
    record.realism->group = group;
    record.result.outcome = outcome;
    if (outcome == Outcome::kDocked) record.result.time_to_dock_s = time_s;
    records.push_back(record);
  };
  add("all", Outcome::kDocked, 10.0);
  add("all", Outcome::kTimeout, 0.0);
  add("motor_lag", Outcome::kDocked, 20.0);
  add("motor_lag", Outcome::kDocked, 40.0);
  const nlohmann::json summary = summarizeTrials(records);
  ASSERT_TRUE(summary.contains("realism_groups"));
  const nlohmann::json& groups = summary["realism_groups"];
  EXPECT_EQ(groups["all"]["trials"], 2);
  EXPECT_DOUBLE_EQ(groups["all"]["success_rate"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(groups["motor_lag"]["success_rate"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(groups["motor_lag"]["time_to_dock_p50_s"].get<double>(), 30.0);
  EXPECT_NE(formatSummary(summary).find("motor_lag"), std::string::npos);
  records.resize(0);
  add("all", Outcome::kDocked, 1.0);
  records[0].realism.reset();
  EXPECT_FALSE(summarizeTrials(records).contains("realism_groups"));
}

TEST(RealismConfig, SimRangesComeFromTheRealismSimSection) {
  const Config config = parseConfig("[realism.sim]\nmotor_lag_max_s = 0.2\n", "test.toml");
  EXPECT_DOUBLE_EQ(config.realism.sim.motor_lag_max_s, 0.2);
  EXPECT_NE(configHash(config), configHash(Config{}));
  try {
    parseConfig("[realism.sim]\nmotor_lag_min_s = 0.5\nmotor_lag_max_s = 0.1\n", "test.toml");
    FAIL() << "a reversed range was accepted";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("motor_lag"), std::string::npos) << error.what();
  }
  const RealismPlan plan = randomized("motor_lag");
  const TrialRealism drawn = drawTrialRealism(plan, config.realism, 3);
  EXPECT_GE(drawn.sim.motor_lag_s, config.realism.sim.motor_lag_min_s);
  EXPECT_LE(drawn.sim.motor_lag_s, 0.2);
}

TEST(RealismConfig, TheMapsFabricBoxesAreTheSoftObstacles) {
  const world::LabMap map = world::loadMap(std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map");
  const TrialRealism drawn = drawTrialRealism(randomized("soft_obstacles"), RealismRanges{}, 8);
  const world::SimConfig sim = simConfig(Config{}, map, drawn);
  EXPECT_EQ(sim.soft_obstacle_labels, (std::vector<std::string>{"Chair 1", "Chair 2", "Chair 3"}));
  EXPECT_LT(sim.realism.soft_echo_strength, 1.0);
  EXPECT_EQ(sim.realism, drawn.sim);
}

// A randomized batch records every trial's draw and its identity; the trials are those the same
// plan draws one by one, whichever worker ran them.
TEST(RealismBatch, RecordsEachTrialsDrawAndGroups) {
  const auto out_dir = std::filesystem::temp_directory_path() /
                       ("speedy_realism_batch_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out_dir);
  BatchConfig config;
  config.map_path = std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map";
  config.trials = 3;
  config.seed = 5;
  config.jobs = 2;
  config.out_dir = out_dir;
  config.limits.max_time_s = 5.0;
  config.realism = randomized("wheel_track,sonar_crosstalk", true);
  const BatchReport report = runBatch(config);
  EXPECT_EQ(report.summary["batch"]["realism"]["mode"], "randomized");
  EXPECT_EQ(report.summary["realism_groups"].size(), 3u);
  const TrialLogContents log = readTrialLog(out_dir / "trials.jsonl");
  ASSERT_EQ(log.records.size(), 3u);
  for (const auto& [index, record] : log.records) {
    ASSERT_TRUE(record.realism.has_value()) << index;
    EXPECT_EQ(*record.realism,
              drawTrialRealism(config.realism, config.config.realism, record.trial_seed, index));
  }
  std::filesystem::remove_all(out_dir);
}

}  // namespace
}  // namespace speedy::engine
