// `speedy view`'s simulated trials (live_simulation.hpp), steered as the page steers them: pause
// holds the simulated clock, step runs one cycle, restart and drop start the next trial where they
// say, and bad control parameters are refused naming what was wrong. And the command itself,
// `batch --keep-traces failures` and the replay folders it leaves.

#include "speedy/engine/live_simulation.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "speedy/engine/replay.hpp"
#include "speedy/robot/pioneer1.hpp"
#include "speedy/world/map_loader.hpp"
#include "support/http_client.hpp"
#include "support/test_files.hpp"

namespace speedy::engine {
namespace {

using test::shell;

const std::string kLabMap = std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map";

// A live simulation on lab.map served on a free port, its trials run on a thread until the test
// ends.
class LiveSimulationTest : public ::testing::Test {
 protected:
  void start(LiveSimulationSettings settings) {
    settings.map_path = kLabMap;
    live_ = std::make_unique<LiveSimulation>(map_, settings, ListenAddress{"127.0.0.1", 0});
    thread_ = std::thread([this] { live_->run([this] { return stop_.load(); }); });
  }
  void TearDown() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  // The newest event of `name` the server holds, through its /state.json ({} before the first).
  nlohmann::json latest(const std::string& name) {
    const int port = std::stoi(live_->url().substr(live_->url().rfind(':') + 1));
    const nlohmann::json state =
        nlohmann::json::parse(test::httpGet(port, "/state.json").body, nullptr, false);
    return state.is_object() && state.contains(name) ? state[name] : nlohmann::json::object();
  }

  // Waits up to 20 s for `done`.
  template <typename Done>
  bool waitFor(Done done) {
    for (int tries = 0; tries < 400; ++tries) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  ControlReply control(const std::string& command,
                       const std::map<std::string, std::string>& params = {}) {
    return live_->control(command, params);
  }

  world::LabMap map_ = world::loadMap(kLabMap);
  std::unique_ptr<LiveSimulation> live_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

TEST_F(LiveSimulationTest, PauseHoldsTheClockStepRunsOneCycleResumeGoesOn) {
  LiveSimulationSettings settings;
  settings.speed = 0.0;  // as fast as possible
  start(settings);
  ASSERT_TRUE(waitFor([&] { return latest("cycle").value("t", 0.0) > 1.0; }));
  EXPECT_EQ(control("pause").status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double paused_t = latest("cycle").value("t", -1.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_EQ(latest("cycle").value("t", -2.0), paused_t);
  EXPECT_TRUE(latest("control").value("paused", false));

  EXPECT_EQ(control("step").status, 200);
  EXPECT_TRUE(waitFor([&] { return latest("cycle").value("t", 0.0) > paused_t; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_NEAR(latest("cycle").value("t", 0.0), paused_t + 0.1, 1e-9);

  EXPECT_EQ(control("resume").status, 200);
  EXPECT_TRUE(waitFor([&] { return latest("cycle").value("t", 0.0) > paused_t + 1.0; }));
}

TEST_F(LiveSimulationTest, OneXRunsAtAboutRealTime) {
  start({});
  ASSERT_TRUE(waitFor([&] { return latest("cycle").value("t", 0.0) > 0.0; }));
  const double t0 = latest("cycle").value("t", 0.0);
  const auto wall0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double sim_s = latest("cycle").value("t", 0.0) - t0;
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  EXPECT_NEAR(sim_s / wall_s, 1.0, 0.25) << sim_s << " s simulated in " << wall_s << " s";
}

TEST_F(LiveSimulationTest, RestartAndDropStartTheNextTrialWhereTheySay) {
  LiveSimulationSettings settings;
  settings.speed = 0.0;
  start(settings);
  ASSERT_TRUE(waitFor([&] { return latest("trial").value("trial", 0) == 1; }));
  EXPECT_EQ(control("restart", {{"seed", "7"}}).message, "restarted with seed 7");
  ASSERT_TRUE(waitFor([&] { return latest("trial").value("trial", 0) == 2; }));
  EXPECT_EQ(latest("trial")["seed"], 7);

  EXPECT_EQ(control("drop", {{"x", "6300"}, {"y", "1500"}, {"heading", "45"}}).status, 200);
  ASSERT_TRUE(waitFor([&] { return latest("trial").value("trial", 0) == 3; }));
  const nlohmann::json start_pose = latest("trial")["start"];
  EXPECT_EQ(start_pose["x"], 6300.0);
  EXPECT_EQ(start_pose["y"], 1500.0);
  EXPECT_EQ(start_pose["h"], 45.0);
  ASSERT_TRUE(waitFor([&] { return latest("cycle").value("trial", 0) == 3; }));
  // Unpaced, the trial may have run a while before this look: the robot is no farther from the
  // drop than its top speed takes it in the cycle's time.
  const nlohmann::json cycle = latest("cycle");
  const double reach_mm = 50.0 + robot::pioneer1().max_vel_mm_s * cycle.value("t", 0.0);
  EXPECT_LE(std::hypot(cycle["true"]["x"].get<double>() - 6300.0,
                       cycle["true"]["y"].get<double>() - 1500.0),
            reach_mm)
      << cycle.dump();

  EXPECT_EQ(control("lighting", {{"mode", "random"}}).status, 200);
  ASSERT_TRUE(waitFor([&] { return latest("trial").value("trial", 0) == 4; }));
  EXPECT_EQ(latest("trial")["lighting"], "random");
  EXPECT_EQ(control("realism", {{"mode", "randomized"}}).status, 200);
  ASSERT_TRUE(waitFor([&] { return latest("trial").value("trial", 0) == 5; }));
  EXPECT_EQ(latest("trial")["realism"], "randomized");
}

TEST_F(LiveSimulationTest, RefusesBadControlsNamingWhatWasWrong) {
  LiveSimulationSettings settings;
  settings.paused = true;
  start(settings);
  const auto refused = [&](const std::string& command,
                           const std::map<std::string, std::string>& params) -> std::string {
    try {
      const ControlReply reply = control(command, params);
      return reply.status == 200 ? "accepted" : reply.message;
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
  };
  EXPECT_EQ(refused("speed", {{"x", "fast"}}), "x 'fast' is not a finite number");
  EXPECT_NE(refused("speed", {{"x", "-1"}}).find("give a factor in (0, 1000] or 'max'"),
            std::string::npos);
  EXPECT_EQ(refused("speed", {}), "missing parameter 'x'");
  EXPECT_EQ(refused("pause", {{"now", "1"}}), "pause takes no parameter 'now'");
  EXPECT_NE(refused("drop", {{"x", "-100000"}, {"y", "0"}, {"heading", "0"}})
                .find("the robot does not fit at (-100000 mm, 0 mm, 0 deg)"),
            std::string::npos);
  EXPECT_EQ(refused("drop", {{"x", "1"}, {"y", "nan"}, {"heading", "0"}}),
            "y 'nan' is not a finite number");
  EXPECT_EQ(refused("restart", {{"seed", "1.5"}}), "seed '1.5' is not a whole number >= 0");
  EXPECT_NE(refused("lighting", {{"mode", "dark"}}).find("dark"), std::string::npos);
  EXPECT_NE(refused("realism", {{"mode", "real"}}).find("real"), std::string::npos);
  EXPECT_NE(refused("jump", {}).find("unknown control 'jump'"), std::string::npos);
  EXPECT_EQ(control("resume").status, 200);
  EXPECT_EQ(refused("step", {}), "step: pause first");
}

TEST(ViewCommand, RunsItsTrialsAndRefusesABadAddressOrSpeed) {
  const std::string speedy = std::string(SPEEDY_BINARY_DIR) + "/speedy";
  const test::CommandRun run = shell(speedy + " view --map " + kLabMap +
                                     " --listen 0 --speed max --max-time 3 --trials 1 2>&1");
  EXPECT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("speedy view: serving http://127.0.0.1:"), std::string::npos)
      << run.output;
  const test::CommandRun bad_listen = shell(speedy + " view --listen here 2>&1");
  EXPECT_NE(bad_listen.status, 0);
  EXPECT_NE(bad_listen.output.find("--listen 'here': expected [ADDR:]PORT"), std::string::npos)
      << bad_listen.output;
  const test::CommandRun bad_speed = shell(speedy + " view --speed 0 --listen 0 2>&1");
  EXPECT_NE(bad_speed.status, 0);
  EXPECT_NE(bad_speed.output.find("--speed '0': a positive factor or 'max'"), std::string::npos)
      << bad_speed.output;
}

TEST(ViewCommand, KeepTracesLeavesAReplayFolderForEachTrialThatDidNotDock) {
  const std::string speedy = std::string(SPEEDY_BINARY_DIR) + "/speedy";
  const std::filesystem::path kept = test::freshPath("keep_traces");
  const std::filesystem::path plain = test::freshPath("no_traces");
  const std::string batch = speedy + " batch --map " + kLabMap +
                            " --trials 4 --jobs 2 --seed 3 --max-time 70 2>&1 --out ";
  const test::CommandRun with = shell(batch + kept.string() + " --keep-traces failures");
  ASSERT_EQ(with.status, 0) << with.output;
  const test::CommandRun without = shell(batch + plain.string());
  ASSERT_EQ(without.status, 0) << without.output;

  std::map<int, nlohmann::json> records, plain_records;
  for (const auto& [dir, into] : {std::pair{kept, &records}, std::pair{plain, &plain_records}}) {
    std::stringstream lines(test::readFile(dir / "trials.jsonl"));
    for (std::string line; std::getline(lines, line);) {
      const nlohmann::json record = nlohmann::json::parse(line);
      (*into)[record["index"].get<int>()] = record;
    }
  }
  ASSERT_EQ(records.size(), 4u);
  int failed = 0;
  for (const auto& [index, record] : records) {
    // The records are the same with or without the traces (but for the wall clock).
    EXPECT_EQ(record["outcome"], plain_records[index]["outcome"]) << index;
    EXPECT_EQ(record["sim_time_s"], plain_records[index]["sim_time_s"]) << index;
    const std::filesystem::path folder = kept / "traces" / fmt::format("trial_{:06d}", index);
    const bool docked = record["outcome"] == "DOCKED";
    EXPECT_EQ(std::filesystem::exists(folder), !docked) << folder;
    if (docked) continue;
    ++failed;
    const ReplayFolder replay = readReplayFolder(folder);
    EXPECT_EQ(replay.result["outcome"], record["outcome"]);
    EXPECT_EQ(replay.result["map"], kLabMap);
    EXPECT_NEAR(replay.cycles.back()["t"].get<double>(), record["sim_time_s"].get<double>(), 0.11);
    EXPECT_TRUE(std::filesystem::exists(folder / "trajectory.png"));
    // The camera's video, a frame for each controller cycle, as `speedy dock --video` records it.
    ASSERT_TRUE(replay.video) << folder;
    EXPECT_FALSE(replay.result.contains("video")) << replay.result["video"];
    EXPECT_NEAR(VideoFrames(*replay.video).count(), static_cast<int>(replay.cycles.size()), 1);
  }
  EXPECT_GT(failed, 0) << "every trial docked: lower --max-time";
  EXPECT_FALSE(std::filesystem::exists(plain / "traces"));
}

TEST(ReplayFolderTest, RefusesAFolderThatIsNotADocksNamingTheFileAndLine) {
  const std::filesystem::path dir = test::freshDir("replay_bad");
  try {
    readReplayFolder(dir);
    ADD_FAILURE() << "read an empty folder";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("result.json: cannot read it"), std::string::npos)
        << error.what();
  }
  test::writeFile(dir / "result.json", "{}");
  test::writeFile(dir / "trace.csv", "time_s,state\n0.1,wander\n");
  try {
    readReplayFolder(dir);
    ADD_FAILURE() << "read a trace without its columns";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("trace.csv:1: no column 'true_x_mm'"),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace speedy::engine
