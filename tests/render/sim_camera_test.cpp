#include "speedy/render/sim_camera.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

#include "render_test_support.hpp"

namespace speedy::render {
namespace {

using testlab::differ;
using testlab::testLabRenderer;

TEST(SimCamera, GrabsTheViewFromTheTruePoseStampedWithTheClock) {
  robot::Pose2D pose{testlab::kGreenCenterX, testlab::kGreenCenterY - 1000.0, 90.0};
  double now_s = 12.5;
  SimCamera camera(
      testLabRenderer(), [&pose] { return pose; }, [&now_s] { return now_s; });
  EXPECT_EQ(camera.name(), "sim-camera");

  const robot::CameraFrame frame = camera.grab();
  ASSERT_TRUE(frame.ok) << frame.error;
  EXPECT_EQ(frame.captured_at_s, 12.5);
  EXPECT_EQ(frame.image_bgr.size(), cv::Size(robot::kImageWidthPx, robot::kImageHeightPx));
  EXPECT_EQ(frame.image_bgr.type(), CV_8UC3);
  EXPECT_FALSE(
      differ(frame.image_bgr, testLabRenderer().render(pose, Lighting{}, 0, false).image_bgr));

  // The robot moves and time passes: the next frame follows both.
  pose.heading_deg = 100.0;
  now_s = 12.6;
  const robot::CameraFrame next = camera.grab();
  EXPECT_EQ(next.captured_at_s, 12.6);
  EXPECT_TRUE(differ(frame.image_bgr, next.image_bgr));
  EXPECT_EQ(camera.framesGrabbed(), 2u);
}

TEST(SimCamera, FramesKeepTheirOwnImages) {
  robot::Pose2D pose{testlab::kGreenCenterX, 1400.0, 90.0};
  SimCamera camera(
      testLabRenderer(), [&pose] { return pose; }, [] { return 0.0; });
  const robot::CameraFrame first = camera.grab();
  const cv::Mat copy = first.image_bgr.clone();
  pose.x_mm += 300.0;
  camera.grab();
  EXPECT_FALSE(differ(first.image_bgr, copy));
}

TEST(SimCamera, NoiseChangesFromFrameToFrame) {
  const robot::Pose2D pose{testlab::kGreenCenterX, 1400.0, 90.0};
  SimCamera camera(
      testLabRenderer(), [&pose] { return pose; }, [] { return 0.0; },
      parseLighting("noise_sigma=3", 1));
  EXPECT_TRUE(differ(camera.grab().image_bgr, camera.grab().image_bgr));
}

TEST(SimCamera, RejectsMissingFunctionsAndBadLighting) {
  EXPECT_THROW(SimCamera(testLabRenderer(), nullptr, [] { return 0.0; }), std::invalid_argument);
  EXPECT_THROW(SimCamera(
                   testLabRenderer(), [] { return robot::Pose2D{}; }, nullptr),
               std::invalid_argument);
  EXPECT_THROW(SimCamera(
                   testLabRenderer(), [] { return robot::Pose2D{}; }, [] { return 0.0; },
                   Lighting{.noise_sigma = -1.0}),
               std::invalid_argument);
}

TEST(SimCamera, AFailedRenderIsAFrameWithAnErrorNotAnException) {
  SimCamera camera(
      testLabRenderer(),
      [] {
        return robot::Pose2D{NAN, 0.0, 0.0};
      },
      [] { return 1.0; });
  const robot::CameraFrame frame = camera.grab();
  EXPECT_FALSE(frame.ok);
  EXPECT_NE(frame.error.find("finite"), std::string::npos) << frame.error;
}

}  // namespace
}  // namespace speedy::render
