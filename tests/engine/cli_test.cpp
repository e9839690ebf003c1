// The subcommands through the real `speedy` binary: each on a small input (its output and exit
// status checked) and on one bad input (a wrong flag value or a missing file: a clear error naming
// it, and a failing exit status). Kept to a few seconds each.

#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/loopback.hpp"
#include "support/test_files.hpp"

namespace speedy::engine {
namespace {

using test::CommandRun;
using test::freshPath;
using test::readFile;
using test::shell;
using test::writeFile;

const std::string kSpeedy = std::string(SPEEDY_BINARY_DIR) + "/speedy";
const std::string kLabMap = std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map";

// Runs `speedy ARGS` (quoted by the caller where needed), stdout and stderr together.
CommandRun speedy(const std::string& args) { return shell(kSpeedy + " " + args + " 2>&1"); }

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The first JSON object in `output` (the commands' --json line, after any log lines).
nlohmann::json firstJson(const std::string& output) {
  const std::size_t brace = output.find('{');
  if (brace == std::string::npos) return nlohmann::json();
  const std::size_t end = output.find('\n', brace);
  return nlohmann::json::parse(output.substr(brace, end == std::string::npos ? end : end - brace),
                               nullptr, false);
}

// A configuration that changes one sensor-noise value, and the hash `speedy config --check`
// prints for it.
struct ConfigFile {
  std::filesystem::path path;
  std::string hash;
};

ConfigFile noisierSonarConfig(const std::filesystem::path& dir) {
  ConfigFile file{dir / "noisier.toml", ""};
  writeFile(file.path, "# a little more sonar noise\n[sim]\nsonar_noise_sd_mm = 20.0\n");
  const std::string output = speedy("config --check " + file.path.string()).output;
  const std::string marker = "configuration hash ";
  const std::size_t at = output.find(marker);
  if (at != std::string::npos) file.hash = output.substr(at + marker.size(), 16);
  return file;
}

TEST(Cli, ConfigPrintsTheDefaultFileAndChecksOne) {
  const CommandRun defaults = speedy("config --print-defaults");
  EXPECT_EQ(defaults.status, 0);
  EXPECT_EQ(defaults.output, readFile(std::string(SPEEDY_SOURCE_DIR) + "/config/speedy.toml"));

  const auto dir = freshPath("config");
  const ConfigFile noisier = noisierSonarConfig(dir);
  const CommandRun good = speedy("config --check " + noisier.path.string());
  EXPECT_EQ(good.status, 0) << good.output;
  EXPECT_EQ(noisier.hash.size(), 16u) << good.output;
  EXPECT_TRUE(contains(good.output, "sim.sonar_noise_sd_mm = 20.0 (default: 10.0)")) << good.output;

  writeFile(dir / "bad.toml", "[robot]\nradius = 1.0\n");
  const CommandRun bad = speedy("config --check " + (dir / "bad.toml").string());
  EXPECT_EQ(bad.status, 1);
  EXPECT_TRUE(contains(bad.output,
                       (dir / "bad.toml").string() + ":2: robot.radius: unknown key in [robot]"))
      << bad.output;
}

TEST(Cli, DockRecordsTheConfigurationItRanUnder) {
  const auto dir = freshPath("dock_config");
  const ConfigFile noisier = noisierSonarConfig(dir);
  const CommandRun plain = speedy("dock --map " + kLabMap + " --max-time 2 --json");
  const CommandRun configured = speedy("dock --map " + kLabMap + " --max-time 2 --json --config " +
                                       noisier.path.string() + " --out " + (dir / "run").string());
  EXPECT_EQ(configured.status, 2) << configured.output;
  const nlohmann::json plain_json = firstJson(plain.output);
  const nlohmann::json configured_json = firstJson(configured.output);
  ASSERT_TRUE(configured_json.is_object()) << configured.output;
  EXPECT_EQ(configured_json["config_hash"], noisier.hash);
  EXPECT_NE(plain_json["config_hash"], noisier.hash);
  const nlohmann::json result =
      nlohmann::json::parse(readFile(dir / "run" / "result.json"), nullptr, false);
  EXPECT_EQ(result["config_hash"], noisier.hash);

  const CommandRun missing =
      speedy("dock --map " + kLabMap + " --config " + (dir / "none.toml").string());
  EXPECT_EQ(missing.status, 1);
  EXPECT_TRUE(contains(missing.output,
                       (dir / "none.toml").string() + ": cannot open the configuration file"))
      << missing.output;
  writeFile(dir / "out_of_range.toml", "[sim]\nphysics_dt_s = -1.0\n");
  const CommandRun out_of_range =
      speedy("dock --map " + kLabMap + " --config " + (dir / "out_of_range.toml").string());
  EXPECT_EQ(out_of_range.status, 1);
  EXPECT_TRUE(contains(out_of_range.output,
                       (dir / "out_of_range.toml").string() + ":2: sim.physics_dt_s: "))
      << out_of_range.output;
}

TEST(Cli, MapCheckPrintsTheMapOrItsError) {
  const CommandRun good = speedy("map-check " + kLabMap);
  EXPECT_EQ(good.status, 0) << good.output;
  EXPECT_TRUE(contains(good.output, "bounds: (0, -750) .. (8000, 6000) mm")) << good.output;
  EXPECT_TRUE(contains(good.output, "walls: 8 segments")) << good.output;

  const CommandRun missing = speedy("map-check /nonexistent/lab.map");
  EXPECT_EQ(missing.status, 1);
  EXPECT_TRUE(contains(missing.output, "/nonexistent/lab.map: cannot open the map file"))
      << missing.output;
}

TEST(Cli, DriveRunsAScriptAndRefusesAnUnknownCommand) {
  const CommandRun good =
      speedy("drive --map " + kLabMap + " --exact --script 'VEL 200 for 1; STOP for 0.5'");
  EXPECT_EQ(good.status, 0) << good.output;
  EXPECT_TRUE(contains(good.output, "-- STOP for 0.5")) << good.output;
  EXPECT_TRUE(contains(good.output, "drove 0.")) << good.output;
  EXPECT_TRUE(contains(good.output, "in 1.5 s")) << good.output;

  const CommandRun bad = speedy("drive --map " + kLabMap + " --script 'FLY 3 for 1'");
  EXPECT_NE(bad.status, 0);
  EXPECT_TRUE(contains(bad.output, "step 1 \"FLY 3 for 1\": unknown command \"FLY\""))
      << bad.output;
}

TEST(Cli, RenderWritesTheImageAndItsLabel) {
  const auto dir = freshPath("render");
  std::filesystem::create_directories(dir);
  const CommandRun good =
      speedy("render --map " + kLabMap + " --pose 2000,3270,90 -o " + (dir / "view.png").string() +
             " --label " + (dir / "view.json").string());
  EXPECT_EQ(good.status, 0) << good.output;
  EXPECT_TRUE(contains(good.output, "truth: green")) << good.output;
  EXPECT_GT(std::filesystem::file_size(dir / "view.png"), 0u);
  std::ifstream label_file(dir / "view.json");
  const nlohmann::json label = nlohmann::json::parse(label_file);
  EXPECT_TRUE(label.is_object());

  const CommandRun bad =
      speedy("render --map " + kLabMap + " --pose 1,2 -o " + (dir / "x.png").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_TRUE(contains(bad.output, "--pose '1,2': expected X_MM,Y_MM,TH_DEG")) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(Cli, DatasetWritesImagesAndLabelsAndVisionEvalScoresThem) {
  const auto dir = freshPath("dataset");
  const CommandRun made =
      speedy("dataset --map " + kLabMap + " --count 3 --seed 2 --out " + dir.string());
  EXPECT_EQ(made.status, 0) << made.output;
  EXPECT_TRUE(contains(made.output, "3 images (3 new)")) << made.output;
  std::ifstream labels(dir / "labels.jsonl");
  int lines = 0;
  for (std::string line; std::getline(labels, line);) ++lines;
  EXPECT_EQ(lines, 3);
  int images = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "images"))
    images += entry.is_regular_file();
  EXPECT_EQ(images, 3);

  const CommandRun bad_light =
      speedy("dataset --map " + kLabMap + " --count 3 --seed 2 --lighting dim --out " +
             (dir.string() + "_dim"));
  EXPECT_NE(bad_light.status, 0);
  EXPECT_TRUE(contains(bad_light.output,
                       "--lighting: unknown lighting mode 'dim' (expected nominal or random)"))
      << bad_light.output;

  const nlohmann::json first_label = firstJson(readFile(dir / "labels.jsonl"));
  const std::string default_hash = first_label.value("config_hash", "");
  EXPECT_EQ(default_hash.size(), 16u) << first_label.dump();

  // Continued under another configuration: refused, the set keeps one configuration.
  const ConfigFile noisier = noisierSonarConfig(dir.string() + "_config");
  const CommandRun other =
      speedy("dataset --map " + kLabMap + " --count 4 --seed 2 --resume --config " +
             noisier.path.string() + " --out " + dir.string());
  EXPECT_EQ(other.status, 1);
  EXPECT_TRUE(contains(other.output, "was made with config_hash \"" + default_hash))
      << other.output;
  // ... and so under another seed or realism plan (dataset.json says what the set is).
  const CommandRun other_seed =
      speedy("dataset --map " + kLabMap + " --count 4 --seed 3 --resume --out " + dir.string());
  EXPECT_EQ(other_seed.status, 1);
  EXPECT_TRUE(contains(other_seed.output, "was made with seed 2, this run has 3"))
      << other_seed.output;
  const CommandRun other_realism =
      speedy("dataset --map " + kLabMap +
             " --count 4 --seed 2 --realism randomized --resume --out " + dir.string());
  EXPECT_EQ(other_realism.status, 1);
  EXPECT_TRUE(contains(other_realism.output, "was made with realism")) << other_realism.output;
  const nlohmann::json identity = nlohmann::json::parse(readFile(dir / "dataset.json"));
  EXPECT_EQ(identity["seed"], 2);
  EXPECT_EQ(identity["lighting"], "nominal");
  EXPECT_EQ(identity["config_hash"], default_hash);
  EXPECT_TRUE(contains(identity["map"].get<std::string>(), "lab.map")) << identity.dump();

  const CommandRun scored = speedy("vision-eval --json --data " + dir.string());
  EXPECT_EQ(scored.status, 0) << scored.output;
  const nlohmann::json score = nlohmann::json::parse(scored.output.substr(scored.output.find('{')));
  EXPECT_EQ(score["images"], 3);
  EXPECT_TRUE(score.contains("green_recall"));
  EXPECT_EQ(score["config_hash"], default_hash);
  // The map comes from the set's dataset.json unless --map names another.
  EXPECT_EQ(score["map"], identity["map"]) << scored.output;
  std::filesystem::remove(dir / "dataset.json");
  const CommandRun without_identity = speedy("vision-eval --json --data " + dir.string());
  EXPECT_EQ(without_identity.status, 0) << without_identity.output;
  EXPECT_TRUE(contains(without_identity.output, "\"map\":")) << without_identity.output;

  const CommandRun missing = speedy("vision-eval --data " + dir.string() + "_none");
  EXPECT_NE(missing.status, 0);
  EXPECT_TRUE(contains(missing.output, "is not a folder")) << missing.output;
}

// --realism: a randomized image set records each image's draw, an ablation spreads the images
// over its groups, and vision-eval scores each group apart; dock records its draw; an unknown
// factor is a clear error.
TEST(Cli, RealismIsDrawnPerImageAndTrialAndScoredByFactor) {
  const auto dir = freshPath("realism");
  const CommandRun made = speedy("dataset --map " + kLabMap +
                                 " --count 6 --seed 4 --realism randomized --ablation "
                                 "--realism-factors mount_tilt,mjpeg,motor_lag --out " +
                                 dir.string());
  ASSERT_EQ(made.status, 0) << made.output;
  std::ifstream labels(dir / "labels.jsonl");
  std::vector<std::string> groups;
  for (std::string line; std::getline(labels, line);) {
    const nlohmann::json label = nlohmann::json::parse(line);
    groups.push_back(label["realism"]["group"]);
    const nlohmann::json& camera = label["realism"]["camera"];
    if (groups.back() == "mjpeg") {
      EXPECT_EQ(camera["tilt_error_deg"], 0.0);
      EXPECT_GT(camera["mjpeg_quality"].get<int>(), 0);
    }
    if (groups.back() == "mount_tilt") {
      EXPECT_NE(camera["tilt_error_deg"], 0.0);
    }
  }
  EXPECT_EQ(groups,
            (std::vector<std::string>{"all", "mount_tilt", "mjpeg", "all", "mount_tilt", "mjpeg"}))
      << "motor_lag changes no image: left out of the set's groups";

  const CommandRun scored = speedy("vision-eval --json --by-factor --data " + dir.string());
  ASSERT_EQ(scored.status, 0) << scored.output;
  const nlohmann::json by_factor = firstJson(scored.output)["by_factor"];
  ASSERT_TRUE(by_factor.is_object()) << scored.output;
  EXPECT_EQ(by_factor.size(), 3u);
  EXPECT_EQ(by_factor["mjpeg"]["images"], 2);

  const CommandRun docked =
      speedy("dock --map " + kLabMap + " --max-time 3 --json --realism randomized");
  const nlohmann::json result = firstJson(docked.output);
  ASSERT_TRUE(result.contains("realism")) << docked.output;
  EXPECT_EQ(result["realism"]["group"], "all");
  EXPECT_NE(result["realism"]["camera"]["latency_s"], 0.0);
  EXPECT_NE(result["realism"]["sim"]["wheel_track_error"], 0.0);

  const CommandRun unknown = speedy(
      "batch --trials 1 --realism randomized --realism-factors "
      "glare --out " +
      (dir / "batch").string());
  EXPECT_NE(unknown.status, 0);
  EXPECT_TRUE(contains(unknown.output, "unknown realism factor 'glare'")) << unknown.output;
  const CommandRun nominal_ablation =
      speedy("batch --trials 1 --ablation --out " + (dir / "batch").string());
  EXPECT_NE(nominal_ablation.status, 0);
  EXPECT_TRUE(contains(nominal_ablation.output, "ablation needs --realism randomized"))
      << nominal_ablation.output;
}

TEST(Cli, CompareRunsBothProfilesFromTheSameStarts) {
  const auto dir = freshPath("compare");
  const CommandRun good = speedy("compare --map " + kLabMap +
                                 " --trials 1 --jobs 1 --max-time 5 --out " + dir.string());
  EXPECT_EQ(good.status, 0) << good.output;
  EXPECT_TRUE(contains(good.output, "same start poses")) << good.output;
  EXPECT_TRUE(contains(good.output, "TIMEOUT")) << good.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "seed" / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "improved" / "summary.json"));

  const CommandRun bad = speedy("compare --trials 0 --out " + (dir.string() + "_zero"));
  EXPECT_NE(bad.status, 0);
  EXPECT_TRUE(contains(bad.output, "--trials")) << bad.output;
}

TEST(Cli, CompareRunsTheProfilesItIsGiven) {
  const auto dir = freshPath("compare_profiles");
  const CommandRun three = speedy("compare --map " + kLabMap +
                                  " --profiles improved,navigate,seed --trials 1 --jobs 1 "
                                  "--max-time 3 --out " +
                                  dir.string());
  EXPECT_EQ(three.status, 0) << three.output;
  // The header names the profiles in the order given; the row of trials has one cell each.
  EXPECT_TRUE(contains(three.output,
                       "same start poses                improved        navigate            seed"))
      << three.output;
  EXPECT_TRUE(contains(three.output,
                       "trials                                 1               1"
                       "               1"))
      << three.output;
  for (const char* profile : {"improved", "navigate", "seed"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / profile / "summary.json")) << profile;
  }
  const nlohmann::json navigate =
      nlohmann::json::parse(readFile(dir / "navigate" / "summary.json"), nullptr, false);
  EXPECT_EQ(navigate["batch"]["profile"], "navigate");
  // The same start poses: the first trial's start is the same in every profile's record.
  auto firstStart = [&](const char* profile) {
    return nlohmann::json::parse(readFile(dir / profile / "trials.jsonl"), nullptr,
                                 false)["start_pose"];
  };
  EXPECT_EQ(firstStart("improved"), firstStart("navigate"));

  const CommandRun one =
      speedy("compare --profiles navigate --trials 1 --out " + (dir.string() + "_one"));
  EXPECT_NE(one.status, 0);
  EXPECT_TRUE(contains(one.output, "--profiles needs two or more profiles")) << one.output;
  const CommandRun unknown =
      speedy("compare --profiles seed,wander --trials 1 --out " + (dir.string() + "_unknown"));
  EXPECT_NE(unknown.status, 0);
  EXPECT_TRUE(contains(unknown.output, "wander")) << unknown.output;
}

TEST(Cli, DockAndBatchTakeTheKidnapAndTheMismatch) {
  const auto dir = freshPath("perturbed");
  const CommandRun dock = speedy("dock --map " + kLabMap +
                                 " --profile navigate --start random --kidnap-at 1 "
                                 "--map-mismatch --max-time 2 --out " +
                                 (dir / "dock").string());
  EXPECT_EQ(dock.status, 2) << dock.output;  // 2 s is too short to dock
  const nlohmann::json result =
      nlohmann::json::parse(readFile(dir / "dock" / "result.json"), nullptr, false);
  ASSERT_TRUE(result.is_object());
  EXPECT_EQ(result["kidnap"]["at_s"], 1.0);
  EXPECT_TRUE(result["kidnap"]["pose"].contains("x_mm"));
  EXPECT_FALSE(result["map_mismatch"]["moved"].empty());
  EXPECT_FALSE(result["map_mismatch"]["closed_door"].is_null());

  const CommandRun batch = speedy("batch --map " + kLabMap +
                                  " --profile navigate --trials 1 --jobs 1 --max-time 2 "
                                  "--kidnap-at 1 --map-mismatch --out " +
                                  (dir / "batch").string());
  EXPECT_EQ(batch.status, 0) << batch.output;
  const nlohmann::json record =
      nlohmann::json::parse(readFile(dir / "batch" / "trials.jsonl"), nullptr, false);
  EXPECT_EQ(record["kidnap"]["at_s"], 1.0);
  EXPECT_TRUE(record.contains("map_mismatch"));

  const CommandRun bad = speedy("dock --map " + kLabMap + " --kidnap-at -3");
  EXPECT_NE(bad.status, 0);
  EXPECT_TRUE(contains(bad.output, "--kidnap-at")) << bad.output;
  const CommandRun robot =
      speedy("dock --map " + kLabMap + " --robot tcp:127.0.0.1:1 --camera file:" +
             (dir / "none.avi").string() + " --kidnap-at 3");
  EXPECT_NE(robot.status, 0);
  EXPECT_TRUE(contains(robot.output, "only apply to --robot sim")) << robot.output;
}

TEST(Cli, BatchRunsShardsThatMergeAndRefusesAResumeUnderAnotherConfiguration) {
  const auto dir = freshPath("batch");
  const std::string common =
      "batch --map " + kLabMap + " --trials 3 --max-time 3 --jobs 1 --seed 4";
  for (const std::string shard : {"0", "1"}) {
    const CommandRun run =
        speedy(common + " --shard " + shard + "/2 --out " + (dir / shard).string());
    EXPECT_EQ(run.status, 0) << run.output;
    EXPECT_TRUE(contains(run.output, "success rate")) << run.output;
  }
  const nlohmann::json summary =
      nlohmann::json::parse(readFile(dir / "0" / "summary.json"), nullptr, false);
  EXPECT_EQ(summary["trials"], 2);
  EXPECT_EQ(summary["batch"]["config_hash"],
            firstJson(speedy("dock --max-time 1 --json").output)["config_hash"])
      << "the default configuration's hash, as a default dock run records it";

  const CommandRun merged = speedy("merge " + (dir / "0").string() + " " + (dir / "1").string() +
                                   " --out " + (dir / "merged").string());
  EXPECT_EQ(merged.status, 0) << merged.output;
  EXPECT_TRUE(contains(merged.output, "trials        3")) << merged.output;
  const CommandRun partial =
      speedy("merge " + (dir / "0").string() + " --out " + (dir / "part").string());
  EXPECT_EQ(partial.status, 1);
  EXPECT_TRUE(contains(partial.output, "missing shards of 2: 1")) << partial.output;
  const CommandRun allowed =
      speedy("merge " + (dir / "0").string() + " --allow-partial --out " + (dir / "part").string());
  EXPECT_EQ(allowed.status, 0) << allowed.output;
  EXPECT_TRUE(contains(allowed.output, "trials        2")) << allowed.output;

  const ConfigFile noisier = noisierSonarConfig(dir);
  const CommandRun other = speedy(common + " --shard 0/2 --resume --config " +
                                  noisier.path.string() + " --out " + (dir / "0").string());
  EXPECT_EQ(other.status, 1);
  EXPECT_TRUE(contains(other.output, "holds a different batch (config_hash")) << other.output;
  EXPECT_TRUE(contains(other.output,
                       "--resume continues a batch only under the same map content, "
                       "configuration and program version"))
      << other.output;
}

// A requeued array task finds its shard folder holding the trials of its first run: the script
// continues it (--resume) instead of being refused.
TEST(Cli, TheSlurmArrayScriptContinuesTheShardOfARequeuedTask) {
  const auto dir = freshPath("slurm_requeue");
  const std::string script = std::string(SPEEDY_SOURCE_DIR) + "/scripts/slurm/batch_array.sh";
  const std::string task = "SPEEDY=" + kSpeedy +
                           " SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_COUNT=2 bash " + script + " " +
                           dir.string() + " 2 3 --map " + kLabMap + " --max-time 2 2>&1";
  for (const std::string run : {"first", "requeued"}) {
    const CommandRun task_run = shell(task);
    EXPECT_EQ(task_run.status, 0) << run << ": " << task_run.output;
    EXPECT_TRUE(contains(task_run.output, run == "first" ? "ran 1 trials" : "ran 0 trials"))
        << run << ": " << task_run.output;
  }
  EXPECT_EQ(nlohmann::json::parse(readFile(dir / "shard-0" / "summary.json"))["trials"], 1);
}

TEST(Cli, BatchAndMergeReportTheirInputErrors) {
  const auto dir = freshPath("batch_bad");
  const CommandRun bad_shard =
      speedy("batch --map " + kLabMap + " --trials 2 --shard 2/2 --out " + dir.string());
  EXPECT_NE(bad_shard.status, 0);
  EXPECT_TRUE(contains(bad_shard.output, "--shard '2/2': expected K/N with 0 <= K < N"))
      << bad_shard.output;
  const CommandRun retry_alone = speedy("batch --retry-errors --out " + dir.string());
  EXPECT_NE(retry_alone.status, 0);
  EXPECT_TRUE(contains(retry_alone.output, "--retry-errors requires --resume"))
      << retry_alone.output;
  const CommandRun not_a_batch = speedy("merge /tmp --out " + dir.string());
  EXPECT_NE(not_a_batch.status, 0);
  EXPECT_TRUE(contains(not_a_batch.output, "/tmp: no batch.json")) << not_a_batch.output;
}

TEST(Cli, OptionsSayWhatTheyExpectedAndWhatCame) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"batch --trials -2", "--trials: a whole number above 0, got '-2'"},
      {"batch --trials 1.5", "--trials: a whole number above 0, got '1.5'"},
      {"batch --jobs 0", "--jobs: a whole number above 0, got '0'"},
      {"batch --max-time abc", "--max-time: a number above 0, got 'abc'"},
      {"dock --max-time 0", "--max-time: a number above 0, got '0'"},
      {"dock --kidnap-at -3", "--kidnap-at: a number above 0, got '-3'"},
      {"vision-eval --data /tmp --show-misses -1",
       "--show-misses: a whole number of at least 0, got '-1'"},
      {"view --profile wander",
       "--profile: unknown controller profile 'wander' (expected 'seed', 'improved' or "
       "'navigate')"},
      {"batch --profile wander", "--profile: unknown controller profile 'wander'"},
      // Each name set has its one home in its parse function, whichever command asks.
      {"emulate --lighting bright",
       "--lighting: lighting 'bright': expected key=value (or 'nominal', 'random', "
       "'random:INDEX')"},
      {"bench trial --lighting bright",
       "--lighting: unknown lighting mode 'bright' (expected nominal or random)"},
      {"dock --detector vislib",
       "--detector: unknown detector 'vislib' (expected seed or improved)"},
      {"view --realism exact",
       "--realism: unknown realism mode 'exact' (expected nominal or randomized)"},
      {"batch --realism exact", "--realism: unknown realism mode 'exact'"},
  };
  for (const auto& [arguments, message] : cases) {
    const CommandRun run = speedy(arguments);
    EXPECT_NE(run.status, 0) << arguments;
    EXPECT_TRUE(contains(run.output, message)) << arguments << ": " << run.output;
    EXPECT_FALSE(contains(run.output, "not in range")) << arguments << ": " << run.output;
  }
}

// A TCP client of the vision server: sends `request` and reads one reply line.
std::string ask(int fd, const std::string& request) {
  if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) != ssize_t(request.size()))
    return "";
  std::string reply;
  char byte = 0;
  while (::recv(fd, &byte, 1, 0) == 1) {
    reply += byte;
    if (byte == '\n') break;
  }
  return reply;
}

TEST(Cli, VisionServerAnswersRequestsAndEndsOnFinish) {
  const auto dir = freshPath("vision_server");
  ASSERT_EQ(speedy("render --map " + kLabMap + " --pose 2000,3270,90 -o " + (dir.string() + ".png"))
                .status,
            0);
  std::mt19937 random(static_cast<unsigned>(::getpid()));
  const int port = 30000 + static_cast<int>(random() % 20000);
  const std::string log = dir.string() + ".log";
  const pid_t server = ::fork();
  ASSERT_GE(server, 0);
  if (server == 0) {
    ::freopen(log.c_str(), "w", stdout);
    ::freopen(log.c_str(), "a", stderr);
    const std::string camera = "file:" + dir.string() + ".png";
    const std::string port_text = std::to_string(port);
    ::execl(kSpeedy.c_str(), kSpeedy.c_str(), "vision-server", "--camera", camera.c_str(), "--port",
            port_text.c_str(), "--exit-on-finish", nullptr);
    ::_exit(127);
  }
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    fd = test::connectLoopback(port);
    if (fd < 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GE(fd, 0) << "the server did not listen on port " << port;
  // The image faces the green rectangle one metre away: "0" (green) sees it, in the -50..50 range.
  std::string green;
  for (int i = 0; i < 20 && (green.empty() || green.rfind("999", 0) == 0); ++i) {
    green = ask(fd, "0\n");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_FALSE(green.rfind("999", 0) == 0) << green;
  EXPECT_EQ(ask(fd, "1\n"), "999 999\r\n") << "no yellow strip in view";
  ask(fd, "2\n");
  ::close(fd);
  int status = 0;
  for (int i = 0; i < 100 && ::waitpid(server, &status, WNOHANG) == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (::waitpid(server, &status, WNOHANG) == 0) {
    ::kill(server, SIGKILL);
    ::waitpid(server, &status, 0);
    FAIL() << "the server did not end on finish";
  }
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::ifstream log_file(log);
  const std::string log_text((std::istreambuf_iterator<char>(log_file)),
                             std::istreambuf_iterator<char>());
  EXPECT_TRUE(contains(log_text, "stopped after finish")) << log_text;

  const CommandRun bad = speedy("vision-server --camera bogus:x --port " + std::to_string(port));
  EXPECT_NE(bad.status, 0);
  EXPECT_TRUE(contains(bad.output, "camera 'bogus:x': expected v4l2:/dev/videoN or file:PATH"))
      << bad.output;
}

TEST(Cli, EmulateServesForItsDurationAndRefusesToServeNothing) {
  const CommandRun good = speedy("emulate --map " + kLabMap + " --port 0 --duration 0.3 --quiet");
  EXPECT_EQ(good.status, 0) << good.output;
  EXPECT_TRUE(contains(good.output, "speedy emulate: robot Speedy at (6900 mm, 1000 mm, 135 deg)"))
      << good.output;
  EXPECT_TRUE(contains(good.output, "speedy emulate: done after")) << good.output;

  const CommandRun bad = speedy("emulate --map " + kLabMap + " --no-tcp");
  EXPECT_NE(bad.status, 0);
  EXPECT_TRUE(contains(bad.output, "--no-tcp needs --pty")) << bad.output;
}

TEST(Cli, BenchPrintsEachFigureAsJson) {
  const std::vector<std::pair<std::string, std::string>> benches = {
      {"physics --seconds 5", "realtime_factor"},
      {"render --frames 5", "fps"},
      {"vision --frames 5 --seconds 0.1 --requests 5", "roundtrip_p50_ms"},
      {"trial --trials 2 --max-time 5", "scaling_2_workers"}};
  for (const auto& [args, key] : benches) {
    const CommandRun run = speedy("bench " + args + " --map " + kLabMap + " --json");
    EXPECT_EQ(run.status, 0) << args << ": " << run.output;
    const std::size_t brace = run.output.find('{');
    ASSERT_NE(brace, std::string::npos) << args << ": " << run.output;
    const nlohmann::json figures = nlohmann::json::parse(run.output.substr(brace), nullptr, false);
    ASSERT_FALSE(figures.is_discarded()) << args << ": " << run.output;
    EXPECT_TRUE(figures.contains(key)) << args << ": " << run.output;
  }
  // The navigate profile's trials report the localizer's and planner's cost per cycle.
  const CommandRun navigate =
      speedy("bench trial --trials 2 --max-time 5 --profile navigate --map " + kLabMap + " --json");
  EXPECT_EQ(navigate.status, 0) << navigate.output;
  const std::size_t brace = navigate.output.find('{');
  ASSERT_NE(brace, std::string::npos) << navigate.output;
  const nlohmann::json figures =
      nlohmann::json::parse(navigate.output.substr(brace), nullptr, false);
  ASSERT_FALSE(figures.is_discarded()) << navigate.output;
  EXPECT_EQ(figures.value("profile", ""), "navigate");
  const nlohmann::json& parts = figures["cycle_parts_1_worker"];
  for (const char* key : {"localizer_us", "planner_us", "localizer_planner_p95_us", "navigator_us",
                          "navigator_setup_us"}) {
    ASSERT_TRUE(parts.contains(key)) << key << ": " << navigate.output;
  }
  // The localizer runs every few cycles, the planner at least once; both within the controller.
  EXPECT_GT(parts["localizer_us"].get<double>(), 0.0);
  EXPECT_GT(parts["navigator_setup_us"].get<double>(), 0.0);
  EXPECT_LE(parts["localizer_us"].get<double>() + parts["planner_us"].get<double>(),
            parts["navigator_us"].get<double>());
  EXPECT_LE(parts["navigator_us"].get<double>(), parts["controller_us"].get<double>());
  const CommandRun bad_profile = speedy("bench trial --profile fast --map " + kLabMap);
  EXPECT_NE(bad_profile.status, 0);
  EXPECT_TRUE(contains(bad_profile.output,
                       "--profile: unknown controller profile 'fast' (expected 'seed', 'improved' "
                       "or 'navigate')"))
      << bad_profile.output;
  for (const char* profile : {"seed", "improved"}) {
    const CommandRun known = speedy("bench trial --trials 1 --max-time 1 --start-known --profile " +
                                    std::string(profile) + " --map " + kLabMap);
    EXPECT_NE(known.status, 0) << profile;
    EXPECT_TRUE(contains(known.output,
                         "--start-known: only the navigate profile is told its start "
                         "pose (--profile " +
                             std::string(profile) + " never is)"))
        << known.output;
  }
  const CommandRun bad = speedy("bench physics --map /nonexistent/lab.map");
  EXPECT_NE(bad.status, 0);
  EXPECT_TRUE(contains(bad.output, "/nonexistent/lab.map: cannot open the map file")) << bad.output;
}

TEST(Cli, DockRefusesBackendFlagsThatCannotWork) {
  const CommandRun bad_robot = speedy("dock --map " + kLabMap + " --robot usb:/dev/x");
  EXPECT_NE(bad_robot.status, 0);
  EXPECT_TRUE(contains(bad_robot.output, "--robot 'usb:/dev/x': unknown robot"))
      << bad_robot.output;
  const CommandRun bad_mix =
      speedy("dock --map " + kLabMap + " --robot sim --camera v4l2:/dev/video9");
  EXPECT_NE(bad_mix.status, 0);
  EXPECT_TRUE(contains(bad_mix.output, "--robot sim runs the whole trial in-process"))
      << bad_mix.output;
  // Refused before any link is opened (nothing listens on port 9).
  const CommandRun video_of_a_server =
      speedy("dock --map " + kLabMap + " --robot tcp:127.0.0.1:9 --vision tcp:127.0.0.1:9 " +
             "--video --out " + test::freshPath("video_of_a_server").string());
  EXPECT_NE(video_of_a_server.status, 0);
  EXPECT_TRUE(contains(video_of_a_server.output, "--video needs the camera in this process"))
      << video_of_a_server.output;
  const CommandRun short_run = speedy("dock --map " + kLabMap + " --max-time 2 --json");
  EXPECT_EQ(short_run.status, 2) << "not docked in 2 s: " << short_run.output;
  EXPECT_TRUE(contains(short_run.output, "\"outcome\":\"TIMEOUT\"")) << short_run.output;
}

}  // namespace
}  // namespace speedy::engine
