#include "speedy/render/lab_renderer.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "../../render/src/scene_mesh.hpp"
#include "render_test_support.hpp"

namespace speedy::render {
namespace {

using testlab::colorMask;
using testlab::differ;
using testlab::kGreenCenterX;
using testlab::kGreenCenterY;
using testlab::testLabRenderer;

constexpr double kGreenDepthMm = 180.0;

// A robot facing the green rectangle (heading +y), its centre `distance_mm` before the
// rectangle's centre.
robot::Pose2D facingGreen(double distance_mm, double heading_deg = 90.0) {
  return {kGreenCenterX, kGreenCenterY - distance_mm, heading_deg};
}

GroundTruth truthAt(const robot::Pose2D& pose) {
  return *testLabRenderer().render(pose, Lighting{}, 0, true).truth;
}

TEST(LabRenderer, ImageIs320x240Bgr) {
  const RenderOutput output = testLabRenderer().render(facingGreen(1000.0), Lighting{}, 0, false);
  EXPECT_EQ(output.image_bgr.cols, 320);
  EXPECT_EQ(output.image_bgr.rows, 240);
  EXPECT_EQ(output.image_bgr.type(), CV_8UC3);
  EXPECT_FALSE(output.truth.has_value());
}

TEST(LabRenderer, GreenOneMetreAheadIsNearTheCentreColumnAndFullyVisible) {
  const GroundTruth truth = truthAt(facingGreen(1000.0));
  ASSERT_TRUE(truth.greenSeen());
  EXPECT_NEAR(truth.green.x, 160, 3);
  EXPECT_GT(truth.green.y, 0);
  EXPECT_LT(truth.green.y, 240);
  EXPECT_GT(truth.green.pixels, 2000);
  EXPECT_NEAR(truth.green.visible_fraction, 1.0, 0.03);
}

TEST(LabRenderer, TurningLeftMovesTheGreenToTheRightHalf) {
  const GroundTruth straight = truthAt(facingGreen(1000.0));
  const GroundTruth turned_left = truthAt(facingGreen(1000.0, 100.0));
  ASSERT_TRUE(turned_left.greenSeen());
  EXPECT_GT(turned_left.green.x, 160);
  EXPECT_GT(turned_left.green.x, straight.green.x + 40);
  const GroundTruth turned_right = truthAt(facingGreen(1000.0, 80.0));
  ASSERT_TRUE(turned_right.greenSeen());
  EXPECT_LT(turned_right.green.x, 160);
}

// SPEC section 2: the camera sees the floor up to about 1.4 m from the lens.
TEST(LabRenderer, GreenDisappearsBeyondTheFarEdgeOfTheView) {
  const robot::CameraModel& camera = testLabRenderer().camera();
  const robot::CameraMount& mount = camera.mount();
  // Robot distance at which the rectangle's near edge is `lens_mm` from the lens in a straight line.
  const auto robot_distance = [&mount](double lens_mm) {
    const double floor_mm = std::sqrt(lens_mm * lens_mm - mount.height_mm * mount.height_mm);
    return floor_mm + mount.ahead_of_centre_mm + kGreenDepthMm / 2.0;
  };
  EXPECT_TRUE(truthAt(facingGreen(robot_distance(1350.0))).greenSeen());
  const GroundTruth beyond = truthAt(facingGreen(robot_distance(1450.0)));
  EXPECT_FALSE(beyond.greenSeen());
  EXPECT_EQ(beyond.green.x, kNotSeen);
  EXPECT_EQ(beyond.green.y, kNotSeen);
  EXPECT_EQ(beyond.green.pixels, 0);
  EXPECT_EQ(beyond.green.visible_fraction, 0.0);
  // Approaching, the centroid moves down the image, past GoToGreen's y > 220 "near" test as the
  // rectangle slides under the bottom edge.
  const GroundTruth far = truthAt(facingGreen(robot_distance(1250.0)));
  const double bottom_edge_mm = camera.nearFloorDistanceMm() + mount.ahead_of_centre_mm;
  const GroundTruth near = truthAt(facingGreen(bottom_edge_mm - 40.0));
  EXPECT_LT(far.green.y, 60);
  ASSERT_TRUE(near.greenSeen());
  EXPECT_GT(near.green.y, 220);
}

// A straight line through the rectangle's centre halves it: put the image's left edge there.
TEST(LabRenderer, VisibleFractionCountsOnlyTheRectanglesPartInView) {
  const robot::CameraModel& camera = testLabRenderer().camera();
  const robot::CameraMount& mount = camera.mount();
  const double forward_mm = 1000.0 - mount.ahead_of_centre_mm;  // camera to the rectangle's centre
  const double tilt_rad = mount.tilt_down_deg * std::numbers::pi / 180.0;
  const double depth_mm = forward_mm * std::cos(tilt_rad) + mount.height_mm * std::sin(tilt_rad);
  const double left_edge_mm =
      (camera.intrinsics().width_px / 2.0) * depth_mm / camera.intrinsics().fx_px;
  // Heading +y, "left" is -x: the camera stands left_edge_mm to the right of the centre.
  const GroundTruth half = truthAt({kGreenCenterX + left_edge_mm, kGreenCenterY - 1000.0, 90.0});
  ASSERT_TRUE(half.greenSeen());
  EXPECT_NEAR(half.green.visible_fraction, 0.5, 0.02);
  EXPECT_LT(half.green.x, 60);
}

TEST(LabRenderer, YellowStripUnderTheBottomBandReadsNearZero) {
  const robot::Pose2D on_strip{kGreenCenterX, 2900.0, 90.0};
  const GroundTruth truth = truthAt(on_strip);
  ASSERT_TRUE(truth.yellowSeen());
  EXPECT_NEAR(truth.yellow.x, 0, 1);
  EXPECT_EQ(truth.yellow.y, robot::kYellowReportedY);
  EXPECT_GT(truth.yellow.pixels, 100);
  // The robot 60 mm to the right of the strip sees it on the left: negative x.
  const GroundTruth right_of_strip = truthAt({kGreenCenterX + 60.0, 2900.0, 90.0});
  ASSERT_TRUE(right_of_strip.yellowSeen());
  EXPECT_LT(right_of_strip.yellow.x, -5);
  // Facing away from the strip, nothing.
  EXPECT_FALSE(truthAt({kGreenCenterX, 2900.0, -90.0}).yellowSeen());
}

TEST(LabRenderer, DistractorsAreCountedFromGeometry) {
  // Facing the green floor mat at (1000, 1000): distractor pixels, but no green landmark.
  const GroundTruth truth = truthAt({1000.0, 200.0, 90.0});
  EXPECT_GT(truth.distractor_pixels, 1000);
  EXPECT_FALSE(truth.greenSeen());
  EXPECT_EQ(truthAt(facingGreen(1000.0)).distractor_pixels, 0);
}

// In a render without effects the tape shows exactly its own colour, so a mask of that colour must
// agree with the geometric ground truth.
TEST(LabRenderer, GroundTruthAgreesWithTheTapeColoursInTheImage) {
  const world::LabMap& map = testLabRenderer().map();
  const robot::Pose2D poses[] = {facingGreen(1000.0),
                                 facingGreen(1000.0, 104.0),
                                 facingGreen(700.0, 75.0),
                                 facingGreen(1500.0),
                                 {kGreenCenterX, 2900.0, 90.0},
                                 {kGreenCenterX + 80.0, 3100.0, 95.0},
                                 {kGreenCenterX - 50.0, 2300.0, 88.0}};
  for (const robot::Pose2D& pose : poses) {
    SCOPED_TRACE(::testing::Message()
                 << "pose " << pose.x_mm << "," << pose.y_mm << "," << pose.heading_deg);
    const RenderOutput output = testLabRenderer().render(pose, Lighting{}, 0, true);
    const GroundTruth& truth = *output.truth;

    const cv::Mat green = colorMask(output.image_bgr, map.green->color);
    const int green_pixels = cv::countNonZero(green);
    EXPECT_NEAR(green_pixels, truth.green.pixels, 0.01 * truth.green.pixels + 2);
    if (truth.greenSeen()) {
      const cv::Moments moments = cv::moments(green, true);
      EXPECT_NEAR(moments.m10 / moments.m00, truth.green.x, 2.0);
      EXPECT_NEAR(moments.m01 / moments.m00, truth.green.y, 2.0);
    }

    const cv::Mat band =
        colorMask(output.image_bgr, map.yellow->color).rowRange(240 - robot::kBottomBandRows, 240);
    EXPECT_NEAR(cv::countNonZero(band), truth.yellow.pixels, 0.01 * truth.yellow.pixels + 2);
    if (truth.yellowSeen()) {
      const cv::Moments moments = cv::moments(band, true);
      const double x_px = moments.m10 / moments.m00;
      // 2 px in the image are 0.6 in the -50..50 scale.
      EXPECT_NEAR((x_px - 160.0) * 50.0 / 160.0, truth.yellow.x, 1.0);
    }
  }
}

TEST(LabRenderer, SameInputsRenderBitIdenticalImages) {
  const robot::Pose2D pose = facingGreen(900.0, 97.0);
  Lighting lighting = parseLighting(
      "brightness=1.2,spot_intensity=0.6,shadow_count=4,temperature_shift=0.3,noise_sigma=5,"
      "blur_sigma_px=0.8",
      7);
  const cv::Mat first = testLabRenderer().render(pose, lighting, 12, false).image_bgr;
  // Something else in between, to catch state left behind by a frame.
  testLabRenderer().render({1000.0, 200.0, 45.0}, randomLighting(3, 1), 3, true);
  const cv::Mat second = testLabRenderer().render(pose, lighting, 12, false).image_bgr;
  EXPECT_FALSE(differ(first, second));
  // And a second renderer of the same lab makes the same image.
  LabRenderer other(testlab::testLab());
  EXPECT_FALSE(differ(first, other.render(pose, lighting, 12, false).image_bgr));
}

// The frame buffer has the camera's image size (a size OSMesa cannot take, zero or negative, is
// refused by robot::CameraModel before a context is made), and renderers of different sizes on one
// thread each keep their own context.
TEST(LabRenderer, RendersAtTheCameraModelsImageSize) {
  robot::CameraParams small;
  small.intrinsics.width_px = 160;
  small.intrinsics.height_px = 120;
  small.intrinsics.fx_px /= 2.0;
  small.intrinsics.fy_px /= 2.0;
  small.intrinsics.cx_px = 79.5;
  small.intrinsics.cy_px = 59.5;
  LabRenderer renderer(testlab::testLab(), robot::CameraModel(small));
  const RenderOutput half = renderer.render(facingGreen(1000.0), Lighting{}, 0, true);
  EXPECT_EQ(half.image_bgr.cols, 160);
  EXPECT_EQ(half.image_bgr.rows, 120);
  const GroundTruth full = truthAt(facingGreen(1000.0));
  ASSERT_TRUE(half.truth->greenSeen());
  EXPECT_NEAR(2.0 * half.truth->green.x + 0.5, full.green.x, 2.0);
  EXPECT_NEAR(2.0 * half.truth->green.y + 0.5, full.green.y, 2.0);
  EXPECT_NEAR(half.truth->green.visible_fraction, full.green.visible_fraction, 0.02);
}

TEST(LabRenderer, RejectsBadLightingAndPoses) {
  EXPECT_THROW(testLabRenderer().render(facingGreen(1000.0), Lighting{.brightness = 9.0}, 0, false),
               std::invalid_argument);
  EXPECT_THROW(testLabRenderer().render({NAN, 0.0, 0.0}, Lighting{}, 0, false),
               std::invalid_argument);
}

TEST(LabRenderer, RenderersOnOneThreadDoNotDisturbEachOther) {
  world::LabMap empty_room = testlab::testLab();
  empty_room.green.reset();
  empty_room.yellow.reset();
  LabRenderer other(empty_room);
  const robot::Pose2D pose = facingGreen(1000.0);
  const cv::Mat before = testLabRenderer().render(pose, Lighting{}, 0, false).image_bgr;
  const GroundTruth empty_truth = *other.render(pose, Lighting{}, 0, true).truth;
  EXPECT_FALSE(empty_truth.greenSeen());
  EXPECT_FALSE(differ(before, testLabRenderer().render(pose, Lighting{}, 0, false).image_bgr));
}

TEST(LabRenderer, RendersTheDefaultLabMap) {
  // Smoke test on the real lab: from the docked pose the camera looks into the station.
  const RenderOutput output = [] {
    const world::LabMap map = testlab::loadDefaultLab();
    LabRenderer renderer(map);
    return renderer.render(map.dock->docked_pose, Lighting{}, 0, true);
  }();
  EXPECT_EQ(output.image_bgr.size(), cv::Size(320, 240));
  cv::Scalar mean, stddev;
  cv::meanStdDev(output.image_bgr, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 5.0);  // not a blank frame
}

TEST(LabRenderer, CullingNeverDropsAnObjectInView) {
  // A floor strewn with small flat mats and low boxes, each an object of its own: from many poses,
  // every one whose top centre projects into the image shows there (the renderer draws only the
  // objects that may meet the view; a culling test too tight would leave floor in their place).
  world::LabMap map;
  map.source = "strewn";
  map.min_pos = {0.0, 0.0};
  map.max_pos = {4000.0, 4000.0};
  for (int ix = 0; ix < 40; ++ix) {
    for (int iy = 0; iy < 40; ++iy) {
      world::Distractor item;
      item.footprint = {{50.0 + ix * 100.0, 50.0 + iy * 100.0}, 0.0, 40.0, 40.0};
      item.height_mm = (ix + iy) % 3 == 0 ? 150.0 : 0.0;
      item.color =
          item.height_mm > 0.0 ? world::RgbColor{0, 255, 255} : world::RgbColor{255, 0, 255};
      map.distractors.push_back(item);
    }
  }
  LabRenderer renderer(map);
  const robot::CameraModel& camera = renderer.camera();
  const world::RgbColor floor = scene_style::kFloorColor;
  int checked = 0;
  for (int k = 0; k < 24; ++k) {
    const robot::Pose2D pose{1200.0 + 70.0 * k, 900.0 + 55.0 * k, 15.0 * k + 3.0};
    const cv::Mat image = renderer.render(pose, Lighting{}, 0, false).image_bgr;
    const double heading_rad = pose.heading_deg * std::numbers::pi / 180.0;
    const Eigen::Isometry3d camera_from_robot = camera.robotFromCamera().inverse();
    for (const world::Distractor& item : map.distractors) {
      const double dx = item.footprint.center.x_mm - pose.x_mm;
      const double dy = item.footprint.center.y_mm - pose.y_mm;
      const Eigen::Vector3d in_robot(std::cos(heading_rad) * dx + std::sin(heading_rad) * dy,
                                     -std::sin(heading_rad) * dx + std::cos(heading_rad) * dy,
                                     item.height_mm);
      const Eigen::Vector3d in_camera = camera_from_robot * in_robot;
      if (in_camera.z() <= 0.0) continue;
      const Eigen::Vector2d pixel = camera.pixelFromNormalised(in_camera.head<2>() / in_camera.z());
      const int u = static_cast<int>(std::lround(pixel.x()));
      const int v = static_cast<int>(std::lround(pixel.y()));
      if (u < 2 || v < 2 || u >= image.cols - 2 || v >= image.rows - 2) continue;
      const cv::Vec3b bgr = image.at<cv::Vec3b>(v, u);
      const bool is_floor =
          std::abs(bgr[0] - floor.b) + std::abs(bgr[1] - floor.g) + std::abs(bgr[2] - floor.r) <= 6;
      EXPECT_FALSE(is_floor) << "pose " << k << ": the item at " << item.footprint.center.x_mm
                             << ", " << item.footprint.center.y_mm << " is missing at pixel " << u
                             << ", " << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

}  // namespace
}  // namespace speedy::render
