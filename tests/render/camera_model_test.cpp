#include "speedy/render/camera_model.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace speedy::render {
namespace {

// SPEC section 2: the visible floor reaches about 140 cm, its near edge is about 40 cm, both read as
// straight-line distances from the lens along the centre column (camera_model.hpp says why).
TEST(CameraModel, DefaultsSeeTheFloorFrom400To1400MmFromTheLens) {
  const CameraModel camera;
  EXPECT_NEAR(std::hypot(camera.nearFloorDistanceMm(), camera.mount_height_mm), 400.0, 1.0);
  EXPECT_NEAR(std::hypot(camera.farFloorDistanceMm(), camera.mount_height_mm), 1400.0, 1.0);
  EXPECT_NEAR(camera.nearFloorDistanceMm(), 240.0, 1.0);
  EXPECT_EQ(camera.width_px, 320);
  EXPECT_EQ(camera.height_px, 240);
}

TEST(CameraModel, SquarePixelsGiveAUsualWebcamLens) {
  const CameraModel camera;
  EXPECT_NEAR(camera.focalLengthPx(), 330.4, 0.2);
  EXPECT_NEAR(camera.horizontalFovDeg(), 51.7, 0.1);
}

TEST(CameraModel, TopEdgeAtOrAboveTheHorizonSeesNoFarEdge) {
  CameraModel camera;
  camera.tilt_down_deg = camera.vertical_fov_deg / 2.0 - 1.0;
  EXPECT_EQ(camera.farFloorDistanceMm(), std::numeric_limits<double>::infinity());
}

TEST(CameraModel, RaisingTheCameraPushesTheViewOut) {
  CameraModel camera;
  camera.mount_height_mm *= 2.0;
  EXPECT_NEAR(camera.nearFloorDistanceMm(), 480.0, 2.0);
  EXPECT_NEAR(camera.farFloorDistanceMm(), 2725.9, 2.0);
}

}  // namespace
}  // namespace speedy::render
