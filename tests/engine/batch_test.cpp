// Batches: worker-count independence, shards and merging, crash safety and resuming.

#include "speedy/engine/batch.hpp"

#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>
#include <tuple>

#include <gtest/gtest.h>

#include "speedy/engine/output_folder.hpp"
#include "support/test_files.hpp"

namespace speedy::engine {
namespace {

using test::freshPath;

const std::string kLabMap = std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map";

BatchConfig smallBatch(const std::filesystem::path& out_dir, int jobs) {
  BatchConfig config;
  config.map_path = kLabMap;
  config.trials = 4;
  config.seed = 21;
  config.jobs = jobs;
  config.out_dir = out_dir;
  config.limits.max_time_s = 20.0;
  return config;
}

std::map<std::uint64_t, nlohmann::json> recordsIn(const std::filesystem::path& dir) {
  std::map<std::uint64_t, nlohmann::json> records;
  for (const auto& [index, record] : readTrialLog(dir / "trials.jsonl").records) {
    records[index] = toJson(withoutWallClock(record));
  }
  return records;
}

TEST(Batch, OneAndTwoWorkersGiveIdenticalRecords) {
  const auto one = freshPath("one");
  const auto two = freshPath("two");
  runBatch(smallBatch(one, 1));
  const BatchReport report = runBatch(smallBatch(two, 2));
  EXPECT_EQ(report.ran_now, 4u);
  EXPECT_EQ(report.summary["trials"], 4);
  const auto records = recordsIn(one);
  ASSERT_EQ(records.size(), 4u);
  EXPECT_EQ(records, recordsIn(two));
  EXPECT_TRUE(std::filesystem::exists(two / "summary.json"));
  // What the run cost, the parent's peak memory with the workers'.
  const nlohmann::json run = nlohmann::json::parse(test::readFile(two / "summary.json"))["run"];
  EXPECT_EQ(run["jobs"], 2) << run.dump();
  EXPECT_EQ(run["trials_run"], 4) << run.dump();
  EXPECT_GT(run["parent_peak_rss_mb"].get<double>(), 1.0) << run.dump();
  EXPECT_LT(run["parent_peak_rss_mb"].get<double>(), 4096.0) << run.dump();
  EXPECT_EQ(run["peak_worker_rss_mb"].get<double>(), report.peak_worker_rss_mb) << run.dump();
  EXPECT_GT(run["wall_time_s"].get<double>(), 0.0) << run.dump();
  EXPECT_TRUE(std::filesystem::exists(two / "heatmap_success.png"));
  EXPECT_TRUE(std::filesystem::exists(two / "heatmap_time.png"));
}

TEST(Batch, MergedShardsEqualTheWholeBatch) {
  const auto whole = freshPath("whole");
  runBatch(smallBatch(whole, 2));
  std::vector<std::filesystem::path> shards;
  for (std::uint64_t shard = 0; shard < 3; ++shard) {
    BatchConfig config = smallBatch(freshPath("shard" + std::to_string(shard)), 1);
    config.shard = ShardSpec{shard, 3};
    runBatch(config);
    shards.push_back(config.out_dir);
  }
  const auto merged = freshPath("merged");
  const nlohmann::json summary = mergeBatches(shards, merged);
  EXPECT_EQ(summary["trials"], 4);
  EXPECT_EQ(recordsIn(merged), recordsIn(whole));
}

TEST(Batch, AFolderHoldingAnotherBatchOrUnresumedTrialsIsRefused) {
  const auto dir = freshPath("refuse");
  runBatch(smallBatch(dir, 1));
  BatchConfig other = smallBatch(dir, 1);
  other.seed = 22;
  EXPECT_THROW(runBatch(other), std::runtime_error);
  try {
    runBatch(smallBatch(dir, 1));
    FAIL() << "a second run without --resume must be refused";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("--resume"), std::string::npos) << error.what();
  }
  BatchConfig resume = smallBatch(dir, 1);
  resume.resume = true;
  EXPECT_EQ(runBatch(resume).ran_now, 0u) << "every trial was already recorded";
}

// Starts the real `speedy batch` on `out` (6 trials of smallBatch) in its own process group.
pid_t startBatchProcess(const std::filesystem::path& out) {
  const std::string speedy = std::string(SPEEDY_BINARY_DIR) + "/speedy";
  const std::vector<std::string> args = {speedy,       "batch",  "--map", kLabMap,     "--trials",
                                         "6",          "--seed", "21",    "--jobs",    "1",
                                         "--max-time", "20",     "--out", out.string()};
  const pid_t child = ::fork();
  if (child == 0) {
    ::setpgid(0, 0);
    std::vector<char*> argv;
    for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    ::freopen("/dev/null", "w", stdout);
    ::freopen("/dev/null", "w", stderr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return child;
}

// Waits until `out` holds at least `count` records (at most two minutes).
void waitForRecords(const std::filesystem::path& out, std::size_t count) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (readTrialLog(out / "trials.jsonl").records.size() < count &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

TEST(Batch, KilledPartWayAndResumedEndsWithTheRecordsOfAnUninterruptedRun) {
  const auto reference = freshPath("reference");
  BatchConfig config = smallBatch(reference, 1);
  config.trials = 6;
  runBatch(config);

  // The real command line, killed (SIGKILL, no clean-up) once some trials are on disk.
  const auto killed = freshPath("killed");
  const pid_t child = startBatchProcess(killed);
  ASSERT_GE(child, 0);
  waitForRecords(killed, 2);
  ::kill(-child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  const std::size_t before = readTrialLog(killed / "trials.jsonl").records.size();
  ASSERT_GE(before, 2u);
  ASSERT_LT(before, 6u) << "the batch finished before it could be killed";

  BatchConfig resume = smallBatch(killed, 2);
  resume.trials = 6;
  resume.resume = true;
  const BatchReport report = runBatch(resume);
  EXPECT_EQ(report.ran_now, 6u - before);
  EXPECT_EQ(recordsIn(killed), recordsIn(reference));
}

// SIGTERM to the parent only, as `kill PID` or Slurm's preemption sends it; SIGINT to the whole
// process group, as Ctrl-C on a terminal sends it (the workers ignore it, the parent stops them).
TEST(Batch, SigtermOrCtrlCStopsTheBatchCleanlyKeepingEveryFinishedTrial) {
  const auto reference = freshPath("term_reference");
  BatchConfig config = smallBatch(reference, 1);
  config.trials = 6;
  runBatch(config);

  for (const auto& [name, signal, to_group] :
       {std::tuple{"SIGTERM", SIGTERM, false}, std::tuple{"SIGINT", SIGINT, true}}) {
    const auto stopped = freshPath(std::string("stopped_") + name);
    const pid_t child = startBatchProcess(stopped);
    ASSERT_GE(child, 0);
    waitForRecords(stopped, 2);
    ::kill(to_group ? -child : child, signal);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << name << ": killed by the signal instead of stopping";
    EXPECT_EQ(WEXITSTATUS(status), 130) << name;
    const std::size_t kept = readTrialLog(stopped / "trials.jsonl").records.size();
    ASSERT_GE(kept, 2u) << name;
    ASSERT_LT(kept, 6u) << name << ": the batch finished before it could be stopped";
    std::ifstream summary_file(stopped / "summary.json");
    const nlohmann::json summary = nlohmann::json::parse(summary_file);
    EXPECT_EQ(summary["trials"], kept) << name << ": the summary covers the finished trials";
    EXPECT_EQ(summary["errors"], 0) << name << ": the trial in flight is dropped, not an error";

    BatchConfig resume = smallBatch(stopped, 1);
    resume.trials = 6;
    resume.resume = true;
    EXPECT_EQ(runBatch(resume).ran_now, 6u - kept) << name;
    EXPECT_EQ(recordsIn(stopped), recordsIn(reference)) << name;
  }
}

TEST(Batch, ASecondWriterOnTheSameFolderIsRefusedNamingTheHolder) {
  const auto dir = freshPath("locked");
  const FolderLock holder(dir);  // as a first `speedy batch` running on it
  try {
    runBatch(smallBatch(dir, 1));
    FAIL() << "a second writer must be refused";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what())
                  .find("in use by another speedy batch (pid " + std::to_string(::getpid()) + ","),
              std::string::npos)
        << error.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "trials.jsonl")) << "nothing written";
}

TEST(Batch, AStoppedWorkerIsKilledAtTheDeadlineAndRetryErrorsRunsItsTrialAgain) {
  const auto reference = freshPath("deadline_reference");
  runBatch(smallBatch(reference, 1));

  // The worker of trial 1 stops itself as `kill -STOP` would; the batch used to wait for ever.
  const auto dir = freshPath("deadline");
  BatchConfig config = smallBatch(dir, 2);
  config.trial_deadline_s = 3.0;
  ::setenv("SPEEDY_TEST_STOP_TRIAL", "1", 1);
  const BatchReport report = runBatch(config);
  ::unsetenv("SPEEDY_TEST_STOP_TRIAL");
  EXPECT_EQ(report.summary["errors"], 1);
  EXPECT_EQ(report.summary["judged"], 3);
  const TrialLogContents contents = readTrialLog(dir / "trials.jsonl");
  ASSERT_EQ(contents.records.size(), 4u);
  ASSERT_TRUE(contents.records.at(1).failed());
  EXPECT_NE(contents.records.at(1).error->find("wall-clock deadline of 3 s"), std::string::npos)
      << *contents.records.at(1).error;

  BatchConfig resume = smallBatch(dir, 2);
  resume.resume = true;
  EXPECT_EQ(runBatch(resume).ran_now, 0u) << "without --retry-errors the error stays";
  resume.retry_errors = true;
  const BatchReport retried = runBatch(resume);
  EXPECT_EQ(retried.ran_now, 1u);
  EXPECT_EQ(retried.summary["errors"], 0);
  EXPECT_EQ(recordsIn(dir), recordsIn(reference));
}

TEST(Batch, TheDefaultDeadlineFollowsTheTimeCap) {
  EXPECT_DOUBLE_EQ(trialDeadlineS({600.0, 60.0}), kTrialDeadlineSlackS + 600.0 / kMinSimSpeedup);
  EXPECT_LT(trialDeadlineS({20.0, 60.0}), trialDeadlineS({600.0, 60.0}));
  // Costlier frames (random lighting, randomized realism): a slower healthy pace.
  EXPECT_DOUBLE_EQ(trialDeadlineS({600.0, 60.0}, kRealisticFramesCostRatio),
                   kTrialDeadlineSlackS + 600.0 * kRealisticFramesCostRatio / kMinSimSpeedup);
  // A paced client: the slower of the computed and the paced speed.
  EXPECT_DOUBLE_EQ(trialDeadlineS({600.0, 60.0}, 1.0, 1.0),
                   kTrialDeadlineSlackS + 600.0 / kMinPacedShare);
}

TEST(Batch, IdentityHoldsTheMapContentAndVersionAndAChangedMapIsRefused) {
  const auto dir = freshPath("identity");
  const auto map_copy = freshPath("identity_map");
  std::filesystem::create_directories(map_copy);
  std::filesystem::copy_file(kLabMap, map_copy / "lab.map");
  BatchConfig config = smallBatch(dir, 1);
  config.trials = 1;
  config.map_path = map_copy / "lab.map";
  runBatch(config);
  const nlohmann::json identity = batchIdentity(config);
  EXPECT_EQ(identity["program_version"], programVersion());
  EXPECT_EQ(identity["config_hash"], configHash(Config{}));
  EXPECT_FALSE(identity.contains("map")) << "the path is no part of the identity";

  // The same map elsewhere is the same batch.
  BatchConfig moved = config;
  moved.map_path = kLabMap;
  moved.resume = true;
  EXPECT_EQ(batchIdentity(moved), identity);
  EXPECT_EQ(runBatch(moved).ran_now, 0u);

  // A changed map under the same path is not.
  std::ofstream(map_copy / "lab.map", std::ios::app) << "\n";
  BatchConfig changed = config;
  changed.resume = true;
  try {
    runBatch(changed);
    FAIL() << "a resume on a changed map must be refused";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("holds a different batch (map_content_hash"),
              std::string::npos)
        << error.what();
  }
}

TEST(Batch, AResumeUnderAnotherConfigurationIsRefusedSayingSo) {
  const auto dir = freshPath("other_config");
  BatchConfig config = smallBatch(dir, 1);
  config.trials = 2;
  config.limits.max_time_s = 5.0;
  runBatch(config);
  BatchConfig other = config;
  other.resume = true;
  other.config.sim.sonar_noise_sd_mm = 20.0;
  ASSERT_NE(configHash(other.config), configHash(config.config));
  try {
    runBatch(other);
    FAIL() << "a resume under another configuration must be refused";
  } catch (const std::runtime_error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("config_hash \"" + configHash(config.config) + "\" there, \"" +
                        configHash(other.config) + "\" here"),
              std::string::npos)
        << what;
    EXPECT_NE(
        what.find("the effective configuration (--config) is not the one the batch ran under"),
        std::string::npos)
        << what;
  }
  // The same configuration resumes.
  BatchConfig same = config;
  same.resume = true;
  EXPECT_EQ(runBatch(same).ran_now, 0u);
}

TEST(Batch, MergeRefusesMissingDuplicatedOrPartialShardsUnlessAllowed) {
  std::vector<std::filesystem::path> shards;
  for (std::uint64_t shard = 0; shard < 2; ++shard) {
    BatchConfig config = smallBatch(freshPath("merge_shard" + std::to_string(shard)), 1);
    config.trials = 3;
    config.shard = ShardSpec{shard, 2};
    runBatch(config);
    shards.push_back(config.out_dir);
  }
  const auto errorOf = [](const std::vector<std::filesystem::path>& dirs, const std::string& out) {
    try {
      mergeBatches(dirs, freshPath(out));
    } catch (const std::runtime_error& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_NE(errorOf({shards[0]}, "merge_missing").find("missing shards of 2: 1"),
            std::string::npos);
  EXPECT_NE(
      errorOf({shards[0], shards[0], shards[1]}, "merge_twice").find("shard 0/2 is given twice"),
      std::string::npos);
  // Shard 0 (trials 0 and 2) loses trial 2's record.
  {
    const std::filesystem::path log = shards[0] / "trials.jsonl";
    std::ifstream in(log);
    std::string first;
    std::getline(in, first);
    in.close();
    std::ofstream(log, std::ios::trunc) << first << "\n";
  }
  EXPECT_NE(errorOf(shards, "merge_partial").find("(shard 0/2) lacks 1 trials: 2"),
            std::string::npos)
      << errorOf(shards, "merge_partial");
  EXPECT_EQ(mergeBatches(shards, freshPath("merge_allowed"), true)["trials"], 2);
}

// A full disk: a tiny tmpfs, filled. The write must fail loudly and leave the good copy.
TEST(OutputFolder, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  const auto mount_point = freshPath("tmpfs");
  std::filesystem::create_directories(mount_point);
  if (::mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=64k") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root): " << std::strerror(errno);
  }
  const auto summary = mount_point / "summary.json";
  writeFileAtomically(summary, "{\"good\": true}\n");
  {
    std::ofstream filler(mount_point / "filler", std::ios::binary);
    const std::string block(4096, 'x');
    while (filler.write(block.data(), block.size())) {
    }
  }
  std::string error_text;
  try {
    writeFileAtomically(summary, "{\"good\": false}\n");  // small: it would sit in a buffer
  } catch (const std::runtime_error& error) {
    error_text = error.what();
  }
  std::ifstream in(summary);
  const std::string contents((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  std::vector<std::string> left;
  for (const auto& entry : std::filesystem::directory_iterator(mount_point)) {
    left.push_back(entry.path().filename().string());
  }
  ::umount(mount_point.c_str());
  EXPECT_NE(error_text.find("cannot write " + summary.string()), std::string::npos) << error_text;
  EXPECT_EQ(contents, "{\"good\": true}\n");
  EXPECT_EQ(left.size(), 2u) << "summary.json and the filler only, no temporary file";
}

}  // namespace
}  // namespace speedy::engine
