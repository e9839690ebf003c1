// End-to-end simulated trials: real physics, rendering, vision and controller.

#include "speedy/engine/sim_trial.hpp"

#include <gtest/gtest.h>

#include "speedy/controller/vision/seed_detector.hpp"
#include "speedy/engine/batch.hpp"
#include "speedy/world/map_loader.hpp"
#include "speedy/world/reachable_floor.hpp"

namespace speedy::engine {
namespace {

const std::string kLabMap = std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map";
// The green rectangle of lab.map is centred at (2000, 4270); the strip runs north from it.
constexpr robot::Pose2D kFacingGreenFromOneMetre{2000.0, 3270.0, 90.0};

SimTrialRunner& labRunner() {
  static SimTrialRunner runner(world::loadMap(kLabMap));
  return runner;
}

TEST(SimTrial, FacingTheGreenRectangleOneMetreAwayDocksInBothProfiles) {
  for (const controller::Profile profile :
       {controller::Profile::kImproved, controller::Profile::kSeed}) {
    SimTrialConfig config;
    config.start = kFacingGreenFromOneMetre;
    config.profile = profile;
    config.seed = 3;
    config.limits.max_time_s = 180.0;
    const TrialResult result = labRunner().run(config);
    EXPECT_EQ(result.outcome, Outcome::kDocked)
        << controller::toString(profile) << ": " << toString(result.outcome) << " ("
        << result.detail << ") after " << result.sim_time_s << " s";
    ASSERT_TRUE(result.lateral_error_mm.has_value());
    EXPECT_LE(std::abs(*result.lateral_error_mm), kDockLateralToleranceMm);
    EXPECT_TRUE(result.controller_declared_docked);
    EXPECT_GT(result.time_in_state_s.size(), 1u) << "the trial should pass through several states";
    EXPECT_FALSE(result.localization.has_value()) << "no localizer in this profile";
  }
}

// The far side of the lab from the station, facing away from it, behind the central desks.
constexpr robot::Pose2D kFarFromTheStation{5040.0, 4010.0, 60.0};

TEST(SimTrial, TheNavigateProfileDrivesToTheStationFromAKnownFarStart) {
  SimTrialConfig config;
  config.start = kFarFromTheStation;
  config.profile = controller::Profile::kNavigate;
  config.start_known = true;
  config.seed = 5;
  config.limits.max_time_s = 120.0;
  const TrialResult result = labRunner().run(config);
  ASSERT_EQ(result.outcome, Outcome::kDocked) << toString(result.outcome) << " (" << result.detail
                                              << ") after " << result.sim_time_s << " s";
  // The path is about 5 m: driven, not searched for (the improved search takes minutes here).
  ASSERT_TRUE(result.time_to_dock_s.has_value());
  EXPECT_LT(*result.time_to_dock_s, 60.0);
  EXPECT_GT(result.time_in_state_s.at("navigate"), 5.0);
  // Tracked from the start: converged at once; the figures are those of the trial's estimate
  // against the truth (measured here: position error p50 208 mm, and the estimate more than
  // 500 mm off for over 5 s at one point, a wrong convergence, though it docked).
  ASSERT_TRUE(result.localization.has_value());
  ASSERT_TRUE(result.localization->converge_time_s.has_value());
  EXPECT_LT(*result.localization->converge_time_s, 1.0);
  ASSERT_TRUE(result.localization->position_error_p95_mm.has_value());
  EXPECT_GT(*result.localization->position_error_p50_mm, 0.0);
  EXPECT_LE(*result.localization->position_error_p50_mm,
            *result.localization->position_error_p95_mm);
  EXPECT_LE(*result.localization->heading_error_p50_deg,
            *result.localization->heading_error_p95_deg);
  EXPECT_EQ(result.localization->wrong_convergence,
            result.localization->longest_wrong_convergence_s > kWrongConvergenceS);
}

TEST(SimTrial, TheNavigateProfileLocalizesFromAnUnknownStartAndDocks) {
  SimTrialConfig config;
  config.start = kFarFromTheStation;
  config.profile = controller::Profile::kNavigate;
  config.seed = 5;
  config.limits.max_time_s = 240.0;
  const TrialResult result = labRunner().run(config);
  ASSERT_EQ(result.outcome, Outcome::kDocked) << toString(result.outcome) << " (" << result.detail
                                              << ") after " << result.sim_time_s << " s";
  EXPECT_GT(result.time_in_state_s.at("navigate"), 1.0);
}

TEST(SimTrial, TheEffectiveConfigurationDrivesTheDetectorTheSimulatorAndTheController) {
  SimTrialConfig config;
  config.start = kFacingGreenFromOneMetre;
  config.seed = 3;
  config.limits.max_time_s = 60.0;
  TrialResult nominal = labRunner().run(config);
  ASSERT_EQ(nominal.outcome, Outcome::kDocked) << nominal.detail;
  nominal.wall_time_s = 0.0;

  // A detector that takes no blob for green never finds the dock.
  SimTrialConfig blind = config;
  blind.config.detector.green_min_area_px = 1000000;
  EXPECT_NE(labRunner().run(blind).outcome, Outcome::kDocked);

  // A finer physics step ([sim]), a slower robot ([robot], read by the controller and the
  // simulator): other trajectories.
  SimTrialConfig finer_step = config;
  finer_step.config.sim.physics_dt_s = 0.005;
  SimTrialConfig slower = config;
  slower.config.robot.max_vel_mm_s = 50.0;
  for (const auto& [name, changed] : {std::pair{"finer step", finer_step}, {"slower", slower}}) {
    TrialResult result = labRunner().run(changed);
    result.wall_time_s = 0.0;
    EXPECT_NE(toJson(result), toJson(nominal)) << name;
  }
}

// `--profile seed --detector seed`, the original system end to end, docks from the easy pose in the
// nominal light its colour boxes were set for.
TEST(SimTrial, TheSeedProfileWithTheSeedDetectorDocksFacingTheGreenRectangle) {
  SimTrialConfig config;
  config.start = kFacingGreenFromOneMetre;
  config.profile = controller::Profile::kSeed;
  config.detector = controller::vision::DetectorKind::kSeed;
  config.seed = 3;
  config.limits.max_time_s = 180.0;
  const TrialResult result = labRunner().run(config);
  EXPECT_EQ(result.outcome, Outcome::kDocked) << toString(result.outcome) << " (" << result.detail
                                              << ") after " << result.sim_time_s << " s";
}

// The seed detector's default boxes are centred on lab.map's tape colours.
TEST(SimTrial, TheSeedDetectorsTapeColoursAreThoseOfLabMap) {
  const world::LabMap& map = labRunner().map();
  ASSERT_TRUE(map.green.has_value());
  ASSERT_TRUE(map.yellow.has_value());
  auto rgb = [](const world::RgbColor& color) {
    return (std::uint32_t{color.r} << 16) | (std::uint32_t{color.g} << 8) | color.b;
  };
  EXPECT_EQ(rgb(map.green->color), controller::vision::kLabGreenTapeRgb);
  EXPECT_EQ(rgb(map.yellow->color), controller::vision::kLabYellowTapeRgb);
}

TEST(SimTrial, TheSameTrialTwiceGivesIdenticalRecordsApartFromWallClock) {
  const world::LabMap& map = labRunner().map();
  const SimTrialConfig config =
      batchTrialConfig(map, world::reachableFromHome(map), 5, 2, controller::Profile::kImproved,
                       LightingMode::kRandom, {60.0, 60.0});
  TrialResult first = labRunner().run(config);
  TrialResult second = labRunner().run(config);
  first.wall_time_s = second.wall_time_s = 0.0;
  EXPECT_EQ(toJson(first), toJson(second));
}

TEST(SimTrial, AStallAgainstAWallWhileFollowingYellowIsNotDocked) {
  // The tape of this variant leads into a bare wall, far from the station.
  SimTrialRunner runner(world::loadMap(std::string(SPEEDY_TEST_DATA_DIR) + "/tape_into_wall.map"));
  for (const controller::Profile profile :
       {controller::Profile::kImproved, controller::Profile::kSeed}) {
    SimTrialConfig config;
    config.start = robot::Pose2D{6600.0, 3270.0, 90.0};
    config.profile = profile;
    config.limits.max_time_s = 120.0;
    const TrialResult result = runner.run(config);
    EXPECT_NE(result.outcome, Outcome::kDocked)
        << controller::toString(profile) << ": " << result.detail;
  }
}

TEST(SimTrial, StartPosesAreOnFreeFloorAndDependOnlyOnSeedAndIndex) {
  const world::LabMap& map = labRunner().map();
  const world::ReachableFloor floor = world::reachableFromHome(map);
  for (std::uint64_t index = 0; index < 50; ++index) {
    const robot::Pose2D pose = sampleStartPose(map, floor, 9, index);
    EXPECT_TRUE(world::robotFitsAt(map, pose, kStartMarginMm));
    const robot::Pose2D again = sampleStartPose(map, floor, 9, index);
    EXPECT_EQ(pose.x_mm, again.x_mm);
    EXPECT_EQ(pose.heading_deg, again.heading_deg);
  }
  EXPECT_NE(sampleStartPose(map, floor, 9, 0).x_mm, sampleStartPose(map, floor, 10, 0).x_mm);
}

TEST(SimTrial, StartPosesAreInsideTheRoom) {
  // lab.map's bounds reach 750 mm south of the room (the door's recess): free floor outside the
  // walls, where the robot would never see the landmark.
  const world::LabMap& map = labRunner().map();
  const world::ReachableFloor floor = world::reachableFromHome(map);
  for (std::uint64_t index = 0; index < 500; ++index) {
    const robot::Pose2D pose = sampleStartPose(map, floor, 3, index);
    const bool in_room = pose.y_mm > 0.0 || (pose.x_mm > 6000.0 && pose.x_mm < 6900.0);
    EXPECT_TRUE(in_room) << "trial " << index << " starts outside the room at (" << pose.x_mm
                         << ", " << pose.y_mm << ")";
  }
}

TEST(SimTrial, ARandomlyLitTrialHasItsSeedsLightAndANominalOneTheNominalLight) {
  render::RandomLightingRanges ranges;
  ranges.brightness_min = 0.5;
  ranges.brightness_max = 0.6;
  EXPECT_EQ(trialLighting(LightingMode::kNominal, 4, ranges), render::Lighting{});
  const render::Lighting lit = trialLighting(LightingMode::kRandom, 4, ranges);
  EXPECT_EQ(lit, render::randomLighting(4, 0, ranges));
  EXPECT_GE(lit.brightness, 0.5);
  EXPECT_LE(lit.brightness, 0.6);
  EXPECT_NE(lit, trialLighting(LightingMode::kRandom, 5, ranges));
}

TEST(DockError, MeasuresFromTheDockedPose) {
  const world::DockStation& dock = *labRunner().map().dock;
  robot::Pose2D pose = dock.docked_pose;
  EXPECT_TRUE(isDocked(dock, {pose, true, true}));
  EXPECT_FALSE(isDocked(dock, {pose, false, true})) << "contacts must touch";
  pose.heading_deg += 20.0;
  EXPECT_FALSE(isDocked(dock, {pose, true, true}));
  const DockError error = dockError(dock, pose);
  EXPECT_NEAR(error.heading_deg, 20.0, 1e-9);
  EXPECT_NEAR(error.lateral_mm, 0.0, 1e-9);
}

}  // namespace
}  // namespace speedy::engine
