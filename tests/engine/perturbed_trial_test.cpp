// The kidnapped robot and the lab that is not the map (--kidnap-at, --map-mismatch): the events in a
// simulated trial, their records, and short batches with each.

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "speedy/engine/batch.hpp"
#include "speedy/engine/sim_trial.hpp"
#include "speedy/engine/trial_record.hpp"
#include "speedy/world/map_loader.hpp"
#include "support/test_files.hpp"

namespace speedy::engine {
namespace {

using test::freshPath;

const std::string kLabMap = std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map";

double distanceMm(const robot::Pose2D& a, const robot::Pose2D& b) {
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm);
}

TEST(Kidnap, TheTruePoseJumpsAtTheTimeAndTheOdometryDoesNot) {
  SimTrialRunner runner(world::loadMap(kLabMap));
  SimTrialConfig config;
  config.start = robot::Pose2D{5040.0, 4010.0, 60.0};
  config.profile = controller::Profile::kNavigate;
  config.seed = 5;
  config.limits.max_time_s = 8.0;
  config.keep_trace = true;
  config.kidnap = world::KidnapEvent{4.0, {1500.0, 1500.0, -30.0}};
  const TrialResult result = runner.run(config);
  ASSERT_GT(result.trace.size(), 60u);
  std::size_t jumps = 0;
  for (std::size_t i = 1; i < result.trace.size(); ++i) {
    const TraceRow& before = result.trace[i - 1];
    const TraceRow& row = result.trace[i];
    // Odometry never jumps: at most a cycle's drive (< 100 mm at the top speed).
    EXPECT_LT(distanceMm(before.odometry, row.odometry), 100.0) << "at " << row.time_s << " s";
    if (distanceMm(before.true_pose, row.true_pose) > 500.0) {
      ++jumps;
      EXPECT_NEAR(row.time_s, 4.1, 0.11);
      EXPECT_LT(distanceMm(row.true_pose, config.kidnap->pose), 100.0);
    }
  }
  EXPECT_EQ(jumps, 1u) << "the true pose jumps once, at the kidnap";
}

TEST(Kidnap, AKidnapAfterTheTrialEndedChangesNothing) {
  SimTrialRunner runner(world::loadMap(kLabMap));
  SimTrialConfig config;
  config.start = robot::Pose2D{5040.0, 4010.0, 60.0};
  config.profile = controller::Profile::kImproved;
  config.seed = 2;
  config.limits.max_time_s = 5.0;
  TrialResult plain = runner.run(config);
  config.kidnap = world::KidnapEvent{50.0, {1500.0, 1500.0, -30.0}};
  TrialResult late = runner.run(config);
  plain.wall_time_s = late.wall_time_s = 0.0;
  EXPECT_EQ(toJson(plain), toJson(late));
}

TEST(MapMismatch, TheSimulatorBuildsTheWorldAndTheControllerKeepsTheMap) {
  const world::LabMap map = world::loadMap(kLabMap);
  // An unmapped box 800 mm ahead of a robot facing east in open floor.
  const robot::Pose2D start{2000.0, 1500.0, 0.0};
  world::MapMismatch mismatch;
  world::BoxObstacle box;
  box.label = "Unmapped box 1";
  box.footprint = {{3000.0, 1500.0}, 0.0, 400.0, 400.0};
  mismatch.added_boxes.push_back(box);
  const world::LabMap world_map = world::mismatchedWorld(map, mismatch);
  TrialSetup setup;
  setup.map = &map;
  setup.start = start;
  auto front_echo = [&](const world::LabMap* world) {
    setup.world_map = world;
    const std::unique_ptr<TrialBackend> backend = openSimulatedBackend(setup);
    const robot::StatusUpdate update = backend->base().nextStatus();
    EXPECT_TRUE(update.ok);
    const auto& ranges = update.status.sonar_range_mm;
    return std::min({ranges[2], ranges[3], ranges[4]});
  };
  // The front sonars sit 130 mm ahead of the centre: the box's face is 670 mm from them.
  EXPECT_GT(front_echo(nullptr), 1500.0);            // the map: open floor ahead
  EXPECT_NEAR(front_echo(&world_map), 670.0, 60.0);  // the world: the box

  // A whole trial in a mismatched world leaves the runner's (the controller's) map as it was.
  SimTrialRunner runner(map);
  const std::string map_text = world::writeMap(runner.map());
  SimTrialConfig config;
  config.start = start;
  config.profile = controller::Profile::kNavigate;
  config.limits.max_time_s = 3.0;
  config.map_mismatch = world::drawMapMismatch(map, world::reachableFromHome(map), 1, 0);
  runner.run(config);
  EXPECT_EQ(world::writeMap(runner.map()), map_text);
}

TEST(TrialRecord, KeepsTheKidnapAndTheMismatch) {
  const world::LabMap map = world::loadMap(kLabMap);
  TrialRecord record;
  record.index = 3;
  record.trial_seed = 77;
  record.result.outcome = Outcome::kDocked;
  record.kidnap = world::KidnapEvent{30.0, {1000.0, 2000.0, 45.0}};
  record.map_mismatch = world::drawMapMismatch(map, world::reachableFromHome(map), 1, 3);
  const nlohmann::json json = toJson(record);
  ASSERT_TRUE(json.contains("kidnap"));
  EXPECT_EQ(json["kidnap"]["at_s"], 30.0);
  EXPECT_EQ(json["kidnap"]["pose"]["heading_deg"], 45.0);
  ASSERT_TRUE(json.contains("map_mismatch"));
  EXPECT_EQ(json["map_mismatch"]["moved"].size(), record.map_mismatch->moved.size());
  EXPECT_FALSE(json["map_mismatch"]["closed_door"].is_null());
  const TrialRecord back = trialRecordFromJson(json);
  EXPECT_EQ(toJson(back), json);
  EXPECT_EQ(world::writeMap(world::mismatchedWorld(map, *back.map_mismatch)),
            world::writeMap(world::mismatchedWorld(map, *record.map_mismatch)));
  // Without them the record is as before.
  record.kidnap.reset();
  record.map_mismatch.reset();
  EXPECT_FALSE(toJson(record).contains("kidnap"));
  EXPECT_FALSE(toJson(record).contains("map_mismatch"));
  nlohmann::json broken = json;
  broken["kidnap"].erase("at_s");
  EXPECT_THROW(trialRecordFromJson(broken), std::invalid_argument);
}

BatchConfig shortBatch(const std::filesystem::path& out_dir) {
  BatchConfig config;
  config.map_path = kLabMap;
  config.trials = 2;
  config.seed = 3;
  config.jobs = 1;
  config.profile = controller::Profile::kNavigate;
  config.out_dir = out_dir;
  config.limits.max_time_s = 4.0;
  return config;
}

TEST(Batch, KidnapAtRecordsEachTrialsEvent) {
  BatchConfig config = shortBatch(freshPath("kidnap"));
  config.perturbations.kidnap_at_s = 2.0;
  const BatchReport report = runBatch(config);
  EXPECT_EQ(report.summary["batch"]["kidnap_at_s"], 2.0);
  const auto records = readTrialLog(config.out_dir / "trials.jsonl").records;
  ASSERT_EQ(records.size(), 2u);
  const world::LabMap map = world::loadMap(kLabMap);
  for (const auto& [index, record] : records) {
    ASSERT_TRUE(record.kidnap.has_value()) << index;
    EXPECT_EQ(record.kidnap->at_s, 2.0);
    const world::KidnapEvent drawn =
        world::drawKidnap(map, world::reachableFromHome(map), 2.0, 3, index);
    EXPECT_EQ(record.kidnap->pose.x_mm, drawn.pose.x_mm);
    EXPECT_FALSE(record.map_mismatch.has_value());
    // The robot ends within the 2 s it drove after being put down (at most 400 mm/s) of where it
    // was put, not where it was driving.
    ASSERT_TRUE(record.result.final_pose.has_value());
    EXPECT_LT(distanceMm(*record.result.final_pose, drawn.pose), 2.0 * 400.0 + 50.0);
  }
  // Plain batches keep their identity (no kidnap key).
  EXPECT_FALSE(batchIdentity(shortBatch(freshPath("plain"))).contains("kidnap_at_s"));
}

TEST(Batch, MapMismatchRecordsEachTrialsWorld) {
  BatchConfig config = shortBatch(freshPath("mismatch"));
  config.perturbations.map_mismatch = true;
  const BatchReport report = runBatch(config);
  EXPECT_EQ(report.summary["batch"]["map_mismatch"], true);
  const auto records = readTrialLog(config.out_dir / "trials.jsonl").records;
  ASSERT_EQ(records.size(), 2u);
  const world::LabMap map = world::loadMap(kLabMap);
  for (const auto& [index, record] : records) {
    ASSERT_TRUE(record.map_mismatch.has_value()) << index;
    EXPECT_EQ(toJson(*record.map_mismatch),
              toJson(world::drawMapMismatch(map, world::reachableFromHome(map), 3, index)));
    EXPECT_FALSE(record.kidnap.has_value());
  }
  EXPECT_FALSE(batchIdentity(shortBatch(freshPath("plain2"))).contains("map_mismatch"));
}

}  // namespace
}  // namespace speedy::engine
