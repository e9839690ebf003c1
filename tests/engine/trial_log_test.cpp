#include "speedy/engine/trial_log.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace speedy::engine {
namespace {

std::filesystem::path freshFile(const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("speedy_trial_log_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove(path);
  return path;
}

TrialRecord recordOf(std::uint64_t index, Outcome outcome) {
  TrialRecord record;
  record.index = index;
  record.trial_seed = 100 + index;
  record.result.outcome = outcome;
  return record;
}

// A complete record line, as the batch writes it.
std::string lineOf(std::uint64_t index, Outcome outcome) {
  return toJson(recordOf(index, outcome)).dump();
}

TEST(TrialLog, AppendsRecordsThatReadBackByIndex) {
  const auto path = freshFile("append.jsonl");
  {
    TrialLog log(path);
    log.append(recordOf(2, Outcome::kDocked));
    log.append(recordOf(0, Outcome::kTimeout));
  }
  const TrialLogContents contents = readTrialLog(path);
  ASSERT_EQ(contents.records.size(), 2u);
  EXPECT_EQ(contents.records.at(2).result.outcome, Outcome::kDocked);
  EXPECT_EQ(contents.records.at(2).trial_seed, 102u);
  EXPECT_EQ(contents.records.at(0).result.outcome, Outcome::kTimeout);
  EXPECT_EQ(contents.truncated_lines, 0u);
}

TEST(TrialLog, ACutShortLastLineIsDroppedAndAppendingContinuesCleanly) {
  const auto path = freshFile("truncated.jsonl");
  {
    std::ofstream out(path);
    out << lineOf(0, Outcome::kDocked) << "\n"
        << R"({"index":1,"outc)";
  }
  EXPECT_EQ(readTrialLog(path).truncated_lines, 1u);
  {
    TrialLog log(path);
    log.append(recordOf(1, Outcome::kStuck));
  }
  const TrialLogContents contents = readTrialLog(path);
  EXPECT_EQ(contents.truncated_lines, 0u);
  ASSERT_EQ(contents.records.size(), 2u);
  EXPECT_EQ(contents.records.at(1).result.outcome, Outcome::kStuck);
}

TEST(TrialLog, AMalformedMiddleLineIsAnErrorNamingFileAndLine) {
  const auto path = freshFile("malformed.jsonl");
  {
    std::ofstream out(path);
    out << lineOf(0, Outcome::kDocked) << "\n"
        << "garbage\n"
        << lineOf(2, Outcome::kDocked) << "\n";
  }
  try {
    readTrialLog(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), path.string() + ":2: not a JSON object");
  }
}

TEST(TrialLog, ACompleteLastRecordWithoutItsNewlineIsNotDoneAndIsRemovedBeforeAppending) {
  // One rule for reader and writer: a record is done when its newline is on disk. The reader used
  // to count such a record while the writer deleted it, so its trial was never run again.
  const auto path = freshFile("no_newline.jsonl");
  {
    std::ofstream out(path);
    out << lineOf(0, Outcome::kDocked) << "\n" << lineOf(1, Outcome::kDocked);
  }
  TrialLogContents contents = readTrialLog(path);
  EXPECT_EQ(contents.records.count(1), 0u) << "trial 1 must be run again";
  EXPECT_EQ(contents.truncated_lines, 1u);
  {
    TrialLog log(path);
    log.append(recordOf(1, Outcome::kStuck));
  }
  contents = readTrialLog(path);
  ASSERT_EQ(contents.records.size(), 2u);
  EXPECT_EQ(contents.records.at(1).result.outcome, Outcome::kStuck);
  EXPECT_EQ(contents.truncated_lines, 0u);
}

TEST(TrialLog, UnknownMissingOrMistypedKeysAreErrorsNamingFileLineAndKey) {
  const auto path = freshFile("strict.jsonl");
  const auto expectError = [&](const nlohmann::json& record, const std::string& wanted) {
    {
      std::ofstream out(path);
      out << lineOf(0, Outcome::kDocked) << "\n" << record.dump() << "\n";
    }
    try {
      readTrialLog(path);
      ADD_FAILURE() << "expected an error for " << record.dump();
    } catch (const std::runtime_error& error) {
      EXPECT_EQ(std::string(error.what()), path.string() + ":2: " + wanted);
    }
  };
  nlohmann::json good = toJson(recordOf(1, Outcome::kDocked));
  nlohmann::json unknown = good;
  unknown["colour"] = "red";
  expectError(unknown, "trial record: key \"colour\" is not known");
  nlohmann::json missing = good;
  missing.erase("path_length_mm");
  expectError(missing, "trial record: key \"path_length_mm\" is missing");
  nlohmann::json mistyped = good;
  mistyped["retries"] = "two";
  expectError(mistyped, "trial record: key \"retries\" is not an integer");
  nlohmann::json bad_outcome = good;
  bad_outcome["outcome"] = "PARKED";
  expectError(bad_outcome,
              "trial record: key \"outcome\" is not an outcome: unknown trial outcome 'PARKED'");
  nlohmann::json no_index = good;
  no_index.erase("index");
  expectError(no_index, "trial record: key \"index\" is missing");
}

TEST(TrialRecord, LocalizationFiguresRoundTripAndAreReadStrictly) {
  TrialRecord record = recordOf(5, Outcome::kDocked);
  EXPECT_FALSE(toJson(record).contains("localization"));  // the other profiles' records as before
  LocalizationResult localization;
  localization.converge_time_s = 12.5;
  localization.position_error_p50_mm = 41.0;
  localization.position_error_p95_mm = 130.0;
  localization.heading_error_p50_deg = 1.5;
  localization.heading_error_p95_deg = 6.0;
  localization.longest_wrong_convergence_s = 7.2;
  localization.wrong_convergence = true;
  record.result.localization = localization;
  const nlohmann::json json = toJson(record);
  EXPECT_EQ(json["localization"]["position_error_p95_mm"], 130.0);
  const TrialRecord back = trialRecordFromJson(json);
  ASSERT_TRUE(back.result.localization.has_value());
  EXPECT_EQ(back.result.localization->converge_time_s, 12.5);
  EXPECT_TRUE(back.result.localization->wrong_convergence);
  EXPECT_EQ(toJson(back), json);
  // Never converged: the errors are null.
  record.result.localization = LocalizationResult{};
  EXPECT_EQ(toJson(trialRecordFromJson(toJson(record))), toJson(record));
  nlohmann::json missing = json;
  missing["localization"].erase("wrong_convergence");
  try {
    trialRecordFromJson(missing);
    ADD_FAILURE() << "a missing localization key must be an error";
  } catch (const std::invalid_argument& error) {
    EXPECT_EQ(std::string(error.what()),
              "trial record key \"localization\": key \"wrong_convergence\" is missing");
  }
  nlohmann::json unknown = json;
  unknown["localization"]["spread_mm"] = 3.0;
  EXPECT_THROW(trialRecordFromJson(unknown), std::invalid_argument);
  nlohmann::json mistyped = json;
  mistyped["localization"]["converge_time_s"] = "soon";
  EXPECT_THROW(trialRecordFromJson(mistyped), std::invalid_argument);
  // The four errors come from the same cycles: a record with some of them null is not one.
  nlohmann::json partly = json;
  partly["localization"]["heading_error_p95_deg"] = nullptr;
  try {
    trialRecordFromJson(partly);
    ADD_FAILURE() << "a record with only some localization errors must be an error";
  } catch (const std::invalid_argument& error) {
    EXPECT_EQ(std::string(error.what()),
              "trial record key \"localization\": the position and heading errors (p50, p95) "
              "must be all numbers or all null");
  }
}

TEST(TrialRecord, BothFormsMapToJsonAndBackUnchanged) {
  TrialRecord ran = recordOf(3, Outcome::kDocked);
  ran.result.time_to_dock_s = 41.3;
  ran.result.time_in_state_s = {{"wander", 12.5}, {"keep_yellow", 3.1}};
  ran.result.start_pose = robot::Pose2D{100.5, -20.25, 33.0};
  ran.result.lateral_error_mm = 1.0 / 3.0;
  const nlohmann::json json = toJson(ran);
  EXPECT_EQ(toJson(trialRecordFromJson(json)), json);
  EXPECT_EQ(toJson(trialRecordFromJson(nlohmann::json::parse(json.dump()))), json);

  const nlohmann::json failed = toJson(failedTrialRecord(7, "worker process died with signal 9"));
  EXPECT_EQ(failed,
            nlohmann::json::parse(
                R"({"index":7,"outcome":"ERROR","error":"worker process died with signal 9"})"));
  const TrialRecord back = trialRecordFromJson(failed);
  EXPECT_TRUE(back.failed());
  EXPECT_EQ(back.result.outcome, Outcome::kError);
  EXPECT_EQ(toJson(back), failed);
}

TEST(Shards, PartitionTheTrialsAndParseStrictly) {
  EXPECT_EQ(shardIndices(7, 1, 3), (std::vector<std::uint64_t>{1, 4}));
  EXPECT_EQ(shardIndices(7, 0, 3), (std::vector<std::uint64_t>{0, 3, 6}));
  const ShardSpec spec = parseShard("2/4");
  EXPECT_EQ(spec.shard, 2u);
  EXPECT_EQ(spec.count, 4u);
  EXPECT_THROW(parseShard("4/4"), std::invalid_argument);
  EXPECT_THROW(parseShard("1-4"), std::invalid_argument);
  EXPECT_THROW(parseShard("a/4"), std::invalid_argument);
  EXPECT_THROW(parseShard("1/0"), std::invalid_argument);
}

}  // namespace
}  // namespace speedy::engine
