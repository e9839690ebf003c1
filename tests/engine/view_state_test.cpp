// The live viewer's cycle event (view_state.hpp): the navigate profile's cycle carries a sample of
// the localizer's particles and the path it follows; the other profiles' carry both empty.

#include "speedy/engine/view_state.hpp"

#include <string>

#include <gtest/gtest.h>

#include "controller/controller_test_support.hpp"
#include "speedy/world/map_loader.hpp"

namespace speedy::engine {
namespace {

using controller::ControllerConfig;
using controller::CycleRecord;
using controller::DockingController;
using controller::Profile;

// The first cycle of `profile` on the lab map, the robot put down at home and told so.
nlohmann::json firstCycle(Profile profile, const world::LabMap& map) {
  const robot::Pose2D home = *map.home;
  ControllerConfig config;
  config.profile = profile;
  config.map = &map;
  if (profile == Profile::kNavigate) config.known_start = home;
  DockingController controller(config);
  controller::testing::ScriptedRobot robot(home);
  controller::testing::ScriptedVision vision;
  const robot::StatusUpdate update = robot.nextStatus();
  vision.setTime(update.status.time_s);
  const CycleRecord record = controller.step(update.status, vision);
  return cycleJson(1, record, TraceRow{}, update.status);
}

TEST(ViewState, ANavigateCycleCarriesParticlesAndThePlannedPath) {
  const world::LabMap map = world::loadMap(std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map");
  const nlohmann::json cycle = firstCycle(Profile::kNavigate, map);
  const nlohmann::json& particles = cycle.at("particles");
  ASSERT_TRUE(particles.is_array());
  EXPECT_GT(particles.size(), 0u);
  EXPECT_LE(particles.size(), CycleRecord::kMaxParticles);
  for (const nlohmann::json& particle : particles) {
    ASSERT_EQ(particle.size(), 3u);  // x, y, heading
    // Tracking from home: every particle near it.
    EXPECT_NEAR(particle[0].get<double>(), map.home->x_mm, 600.0);
    EXPECT_NEAR(particle[1].get<double>(), map.home->y_mm, 600.0);
  }
  // Told where it is, it follows a path at once: from the estimate (near home, within the known
  // start's spread) to the staging pose.
  const nlohmann::json& path = cycle.at("path");
  ASSERT_GE(path.size(), 2u);
  const double spread_mm = controller::nav::NavigatorParams{}.known_start_spread_mm;
  EXPECT_NEAR(path.front()[0].get<double>(), map.home->x_mm, spread_mm);
  EXPECT_NEAR(path.front()[1].get<double>(), map.home->y_mm, spread_mm);
}

TEST(ViewState, TheImprovedProfilesCycleCarriesNeither) {
  const world::LabMap map = world::loadMap(std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map");
  const nlohmann::json cycle = firstCycle(Profile::kImproved, map);
  EXPECT_EQ(cycle.at("particles"), nlohmann::json::array());
  EXPECT_EQ(cycle.at("path"), nlohmann::json::array());
}

}  // namespace
}  // namespace speedy::engine
