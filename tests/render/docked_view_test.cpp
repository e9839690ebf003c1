// The original docked only because the yellow strip stayed in the webcam's bottom band up to the
// stall against the end stops: the simulated camera and station must keep it so.

#include <gtest/gtest.h>

#include "speedy/render/lab_renderer.hpp"
#include "speedy/world/map_loader.hpp"

namespace speedy::render {
namespace {

TEST(DockedView, ARobotOnTheEndStopsStillSeesTheStripCentredInItsBottomBand) {
  const world::LabMap map = world::loadMap(std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map");
  LabRenderer renderer(map);
  const RenderOutput output = renderer.render(map.dock->docked_pose, Lighting{}, 0, true);
  ASSERT_TRUE(output.truth.has_value());
  EXPECT_TRUE(output.truth->yellowSeen());
  EXPECT_LE(std::abs(output.truth->yellow.x), 3);
  EXPECT_GT(output.truth->yellow.pixels, 100);
}

}  // namespace
}  // namespace speedy::render
