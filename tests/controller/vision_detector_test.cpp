// LandmarkDetector on synthetic frames with exact truth: empty floor, tape at the image borders,
// tape partly hidden, distractors, dim / bright / tinted light, and a broad random mix.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "speedy/controller/vision/landmark_detector.hpp"
#include "speedy/controller/vision/synthetic_scene.hpp"
#include "vision_test_support.hpp"

namespace speedy::controller::vision {
namespace {

using testing::landmarksAhead;

double greenError(const Observation& found, const Observation& truth) {
  return std::hypot(found.x - truth.x, found.y - truth.y);
}

LandmarkDetection detectScene(const SyntheticScene& scene, SyntheticFrame* frame_out = nullptr) {
  SyntheticFrame frame = renderSyntheticScene(scene);
  LandmarkDetector detector;
  LandmarkDetection detection = detector.detect(frame.image_bgr, 3.5);
  if (frame_out != nullptr) *frame_out = frame;
  return detection;
}

TEST(YellowUnits, MapsTheImageColumnsToMinus50To50) {
  EXPECT_EQ(yellowUnitsFromPixelX(160.0), 0);
  EXPECT_EQ(yellowUnitsFromPixelX(0.0), -50);
  EXPECT_EQ(yellowUnitsFromPixelX(320.0), 50);
  EXPECT_EQ(yellowUnitsFromPixelX(96.0), -20);   // (96 - 160) * 50 / 160 = -20
  EXPECT_EQ(yellowUnitsFromPixelX(225.0), 20);   // 20.3 rounds to 20
  EXPECT_EQ(yellowUnitsFromPixelX(-30.0), -50);  // clamped
}

TEST(LandmarkDetector, RejectsImagesOfTheWrongSizeOrType) {
  LandmarkDetector detector;
  EXPECT_THROW(detector.detect(cv::Mat(), 0.0), std::invalid_argument);
  EXPECT_THROW(detector.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)), 0.0),
               std::invalid_argument);
  EXPECT_THROW(detector.detect(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), 0.0),
               std::invalid_argument);
  try {
    detector.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)), 0.0);
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("640x480"), std::string::npos) << error.what();
  }
}

TEST(LandmarkDetector, EmptyFloorIsNotSeenInAnyLight) {
  for (const double brightness : {0.4, 1.0, 1.6}) {
    for (const double temperature : {-0.6, 0.0, 0.6}) {
      SyntheticScene scene;
      scene.lighting.brightness = brightness;
      scene.lighting.tint_bgr = SyntheticLighting::temperatureTint(temperature);
      scene.lighting.noise_sigma = 8.0;
      scene.seed = 11;
      const LandmarkDetection detection = detectScene(scene);
      EXPECT_FALSE(detection.green.seen()) << "brightness " << brightness << " t " << temperature;
      EXPECT_FALSE(detection.yellow.seen()) << "brightness " << brightness << " t " << temperature;
      EXPECT_EQ(detection.green.x, kNotSeen);
      EXPECT_EQ(detection.green.y, kNotSeen);
      EXPECT_DOUBLE_EQ(detection.green.taken_at_s, 3.5);
    }
  }
}

TEST(LandmarkDetector, FindsTheLandmarksAheadWithTheirTruth) {
  SyntheticFrame frame;
  const LandmarkDetection detection = detectScene(landmarksAhead(90.0), &frame);
  ASSERT_TRUE(frame.green_truth.seen());
  ASSERT_TRUE(detection.green.seen());
  EXPECT_LE(greenError(detection.green, frame.green_truth), 1.5);
  EXPECT_NEAR(detection.green.x, 160, 3);  // straight ahead: centre column
  EXPECT_NEAR(detection.green.pixel_count, frame.green_truth.pixel_count,
              0.1 * frame.green_truth.pixel_count);
  EXPECT_GT(detection.green.confidence, 0.5);
  EXPECT_DOUBLE_EQ(detection.green.taken_at_s, 3.5);
  ASSERT_TRUE(detection.yellow.seen());
  EXPECT_EQ(detection.yellow.x, frame.yellow_truth.x);
  EXPECT_EQ(detection.yellow.x, 0);
  EXPECT_EQ(detection.yellow.y, kYellowReportedY);
}

TEST(LandmarkDetector, GreenToTheLeftHasASmallerX) {
  const LandmarkDetection left = detectScene(landmarksAhead(100.0, 20.0));
  const LandmarkDetection right = detectScene(landmarksAhead(100.0, -20.0));
  ASSERT_TRUE(left.green.seen());
  ASSERT_TRUE(right.green.seen());
  EXPECT_LT(left.green.x, 140);
  EXPECT_GT(right.green.x, 180);
}

TEST(LandmarkDetector, NearGreenIsLowInTheImage) {
  const LandmarkDetection near = detectScene(landmarksAhead(30.0));
  ASSERT_TRUE(near.green.seen());
  EXPECT_GT(near.green.y, 190);  // the navigation's "close to the rectangle" is y > 220
  const LandmarkDetection far = detectScene(landmarksAhead(125.0));
  ASSERT_TRUE(far.green.seen());
  EXPECT_LT(far.green.y, 20);
}

TEST(LandmarkDetector, TapeCutByEachImageBorder) {
  struct Case {
    const char* where;
    double forward_cm, left_cm, yaw_deg;
  };
  const std::vector<Case> cases = {{"left border", 80.0, 38.0, 0.0},
                                   {"right border", 80.0, -42.0, 0.0},
                                   {"top border", 138.0, 0.0, 0.0},
                                   {"bottom border", 20.0, 0.0, 0.0},
                                   {"bottom-left corner", 28.0, 22.0, 30.0}};
  for (const Case& c : cases) {
    SyntheticFrame frame;
    const LandmarkDetection detection =
        detectScene(landmarksAhead(c.forward_cm, c.left_cm, c.yaw_deg), &frame);
    ASSERT_TRUE(frame.green_truth.seen()) << c.where;
    ASSERT_LT(frame.green_visible_fraction, 0.95) << c.where << ": the case must clip";
    ASSERT_GE(frame.green_visible_fraction, 0.05) << c.where;
    ASSERT_TRUE(detection.green.seen()) << c.where << " visible " << frame.green_visible_fraction;
    EXPECT_LE(greenError(detection.green, frame.green_truth), 3.0) << c.where;
  }
}

TEST(LandmarkDetector, GreenPartlyHiddenReportsTheVisiblePart) {
  SyntheticScene scene = landmarksAhead(95.0);
  ImageShape box;  // a grey box in front of the rectangle's right half
  box.kind = ImageShape::Kind::kRectangle;
  box.centre_px = {205.0, 60.0};
  box.size_px = {90.0, 90.0};
  box.colour_bgr = cv::Scalar(90, 95, 100);
  scene.occluders.push_back(box);
  SyntheticFrame frame;
  const LandmarkDetection detection = detectScene(scene, &frame);
  ASSERT_TRUE(frame.green_truth.seen());
  ASSERT_LT(frame.green_visible_fraction, 0.8);
  ASSERT_TRUE(detection.green.seen());
  EXPECT_LT(detection.green.x, 150);  // the centroid moved left with the visible part
  EXPECT_LE(greenError(detection.green, frame.green_truth), 3.0);
}

TEST(LandmarkDetector, SmallOrWronglyShapedColouredThingsAreNotLandmarks) {
  SyntheticScene scene;
  auto add = [&scene](ImageShape::Kind kind, cv::Point2d centre, cv::Size2d size, double angle,
                      cv::Scalar colour) {
    ImageShape shape;
    shape.kind = kind;
    shape.centre_px = centre;
    shape.size_px = size;
    shape.angle_deg = angle;
    shape.colour_bgr = colour;
    scene.distractors.push_back(shape);
  };
  // Landmark-coloured things: a small green disc and square, a long thin green bar (a cable),
  // a green triangle, small yellow bits in and out of the bottom band.
  add(ImageShape::Kind::kDisc, {60, 60}, {18, 18}, 0, kSyntheticGreenBgr);
  add(ImageShape::Kind::kRectangle, {250, 150}, {16, 12}, 20, kSyntheticGreenBgr);
  add(ImageShape::Kind::kRectangle, {160, 110}, {200, 4}, 10, kSyntheticGreenBgr);
  add(ImageShape::Kind::kTriangle, {90, 170}, {20, 20}, 0, kSyntheticGreenBgr);
  add(ImageShape::Kind::kRectangle, {40, 232}, {6, 6}, 0, kSyntheticYellowBgr);
  add(ImageShape::Kind::kDisc, {280, 120}, {16, 16}, 0, kSyntheticYellowBgr);
  // A yellow sliver along the band's top edge (crosses too few of its rows) and a small bit in it.
  add(ImageShape::Kind::kRectangle, {200, 220}, {40, 6}, 0, kSyntheticYellowBgr);
  add(ImageShape::Kind::kRectangle, {120, 232}, {10, 8}, 30, kSyntheticYellowBgr);
  scene.lighting.noise_sigma = 4.0;
  const LandmarkDetection detection = detectScene(scene);
  EXPECT_FALSE(detection.green.seen()) << detection.green.x << "," << detection.green.y;
  EXPECT_FALSE(detection.yellow.seen()) << detection.yellow.x;
}

TEST(LandmarkDetector, AGreenRingIsNotALandmark) {
  // Big enough, but hollow: a floor rectangle is never seen as a ring.
  SyntheticScene scene;
  ImageShape outer;
  outer.kind = ImageShape::Kind::kDisc;
  outer.centre_px = {160, 120};
  outer.size_px = {70, 70};
  outer.colour_bgr = kSyntheticGreenBgr;
  ImageShape hole = outer;
  hole.size_px = {50, 50};
  hole.colour_bgr = cv::Scalar(122, 126, 130);
  scene.distractors = {outer, hole};
  EXPECT_FALSE(detectScene(scene).green.seen());
}

TEST(LandmarkDetector, DistractorsBesideTheLandmarkDoNotMoveItsCentroid) {
  SyntheticScene scene = landmarksAhead(100.0);
  for (const cv::Point2d centre : {cv::Point2d(60, 30), cv::Point2d(270, 80)}) {
    ImageShape disc;
    disc.centre_px = centre;
    disc.size_px = {14, 14};
    disc.colour_bgr = kSyntheticGreenBgr;
    scene.distractors.push_back(disc);
  }
  SyntheticFrame frame;
  const LandmarkDetection detection = detectScene(scene, &frame);
  ASSERT_TRUE(detection.green.seen());
  EXPECT_LE(greenError(detection.green, frame.green_truth), 2.0);
}

TEST(LandmarkDetector, SurvivesDimBrightAndTintedLight) {
  for (const double brightness : {0.4, 0.7, 1.0, 1.3, 1.6}) {
    for (const double temperature : {-0.6, 0.0, 0.6}) {
      SyntheticScene scene = landmarksAhead(85.0, 10.0, 15.0);
      scene.lighting.brightness = brightness;
      scene.lighting.tint_bgr = SyntheticLighting::temperatureTint(temperature);
      scene.lighting.noise_sigma = 6.0;
      scene.lighting.blur_kernel_px = 3;
      SyntheticFrame frame;
      const LandmarkDetection detection = detectScene(scene, &frame);
      ASSERT_TRUE(detection.green.seen()) << "brightness " << brightness << " t " << temperature;
      EXPECT_LE(greenError(detection.green, frame.green_truth), 3.0)
          << "brightness " << brightness << " t " << temperature;
      ASSERT_TRUE(detection.yellow.seen()) << "brightness " << brightness << " t " << temperature;
      EXPECT_LE(std::abs(detection.yellow.x - frame.yellow_truth.x), 1)
          << "brightness " << brightness << " t " << temperature;
    }
  }
}

TEST(LandmarkDetector, YellowInAShadowIsStillFound) {
  SyntheticScene scene = landmarksAhead(120.0);
  scene.lighting.shadow_depth = 0.6;
  scene.lighting.brightness = 0.6;
  scene.lighting.noise_sigma = 4.0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    scene.seed = seed;
    SyntheticFrame frame;
    const LandmarkDetection detection = detectScene(scene, &frame);
    ASSERT_TRUE(detection.yellow.seen()) << "seed " << seed;
    EXPECT_LE(std::abs(detection.yellow.x - frame.yellow_truth.x), 1) << "seed " << seed;
  }
}

TEST(LandmarkDetector, YellowOffCentreMapsToUnits) {
  SyntheticScene scene;
  FloorRect strip;  // a strip under the camera, running ahead, 6 cm to the left
  strip.centre_forward_cm = 35.0;
  strip.centre_left_cm = 6.0;
  strip.length_cm = 60.0;
  strip.width_cm = 5.0;
  scene.yellow = strip;
  SyntheticFrame frame;
  const LandmarkDetection detection = detectScene(scene, &frame);
  ASSERT_TRUE(detection.yellow.seen());
  EXPECT_LT(detection.yellow.x, -10);  // left of centre is negative
  EXPECT_EQ(detection.yellow.x, frame.yellow_truth.x);
  EXPECT_FALSE(detection.green.seen());
}

// A broad mix (landmarks near, far, cut, hidden or absent; distractors; random light within the
// ranges the detector must survive). Guards the aggregate quality, not one case.
TEST(LandmarkDetector, RandomSyntheticScenesMeetTheAccuracyTargets) {
  LandmarkDetector detector;
  int green_cases = 0, green_found = 0, empty_cases = 0, false_alarms = 0;
  int yellow_cases = 0, yellow_found = 0;
  std::vector<double> green_errors, yellow_errors;
  for (std::uint64_t index = 0; index < 300; ++index) {
    const SyntheticFrame frame = renderSyntheticScene(randomSyntheticScene(2024, index));
    const LandmarkDetection detection = detector.detect(frame.image_bgr, 0.0);
    if (frame.green_truth.seen() && frame.green_visible_fraction >= 0.05) {
      ++green_cases;
      if (detection.green.seen()) {
        ++green_found;
        green_errors.push_back(greenError(detection.green, frame.green_truth));
      }
    }
    if (frame.yellow_truth.seen() && frame.yellow_truth.pixel_count >= 100) {
      ++yellow_cases;
      if (detection.yellow.seen()) {
        ++yellow_found;
        yellow_errors.push_back(std::abs(detection.yellow.x - frame.yellow_truth.x));
      }
    }
    if (!frame.green_truth.seen() && !frame.yellow_truth.seen()) {
      ++empty_cases;
      if (detection.green.seen() || detection.yellow.seen()) ++false_alarms;
    }
  }
  auto p95 = [](std::vector<double> values) {
    std::sort(values.begin(), values.end());
    return values.empty() ? 0.0 : values[static_cast<std::size_t>(0.95 * (values.size() - 1))];
  };
  ASSERT_GT(green_cases, 150);
  ASSERT_GT(yellow_cases, 70);
  ASSERT_GT(empty_cases, 30);
  EXPECT_GE(green_found, 0.98 * green_cases) << green_found << " of " << green_cases;
  EXPECT_GE(yellow_found, 0.98 * yellow_cases) << yellow_found << " of " << yellow_cases;
  EXPECT_LE(p95(green_errors), 3.0);
  EXPECT_LE(p95(yellow_errors), 2.0);
  EXPECT_EQ(false_alarms, 0) << "of " << empty_cases;
}

TEST(LandmarkDetector, SameImageSameAnswer) {
  const SyntheticFrame frame = renderSyntheticScene(randomSyntheticScene(5, 3));
  LandmarkDetector first, second;
  const LandmarkDetection a = first.detect(frame.image_bgr, 0.0);
  first.detect(renderSyntheticScene(randomSyntheticScene(5, 4)).image_bgr, 0.0);
  const LandmarkDetection b = first.detect(frame.image_bgr, 0.0);
  const LandmarkDetection c = second.detect(frame.image_bgr, 0.0);
  EXPECT_EQ(a.green.x, b.green.x);
  EXPECT_EQ(a.green.y, b.green.y);
  EXPECT_EQ(a.yellow.x, c.yellow.x);
  EXPECT_EQ(a.green.pixel_count, c.green.pixel_count);
}

// The footprint checks measure blobs on the floor through DetectorParams::camera: a camera mounted
// lower than Speedy's (200 mm, tilted 28 deg) shows the tape larger in the image, which Speedy's
// geometry puts larger than the tape on the floor; a detector told the camera finds it.
TEST(LandmarkDetector, JudgesFootprintsThroughTheCameraItIsGiven) {
  robot::CameraParams params;
  params.mount.height_mm = 200.0;
  params.mount.tilt_down_deg = 28.0;
  const robot::CameraModel camera(params);
  const SyntheticFrame frame = renderSyntheticScene(landmarksAhead(60.0), camera);
  ASSERT_TRUE(frame.green_truth.seen());
  DetectorParams speedy_exactly;  // Speedy's mount, taken as known to the millimetre and degree
  speedy_exactly.mount_tilt_uncertainty_deg = 0.0;
  speedy_exactly.mount_height_uncertainty_mm = 0.0;
  LandmarkDetector assuming_speedy(speedy_exactly);
  const LandmarkDetection wrong = assuming_speedy.detect(frame.image_bgr, 0.0);
  DetectorParams told;
  told.camera = camera;
  LandmarkDetector detector(told);
  const LandmarkDetection right = detector.detect(frame.image_bgr, 0.0);
  ASSERT_TRUE(right.green.seen());
  EXPECT_LE(greenError(right.green, frame.green_truth), 1.5);
  EXPECT_TRUE(right.yellow.seen());
  // Seen through Speedy's geometry both tapes come out too large on the floor.
  EXPECT_FALSE(wrong.green.seen());
  EXPECT_FALSE(wrong.yellow.seen());
}

// A webcam clamped 3 deg steeper and 15 mm lower than the configuration says (the sim-to-real
// issue's mount error) shows the tape larger on the floor than it is: a detector that takes its
// mount as exact rejects it, one told the mount's uncertainty (the default) finds it.
TEST(LandmarkDetector, AMountWithinItsUncertaintyStillShowsTheTape) {
  robot::CameraParams params;
  params.mount.tilt_down_deg += 3.0;
  params.mount.height_mm -= 15.0;
  const SyntheticFrame frame =
      renderSyntheticScene(landmarksAhead(110.0), robot::CameraModel(params));
  ASSERT_TRUE(frame.green_truth.seen());
  DetectorParams exact;
  exact.mount_tilt_uncertainty_deg = 0.0;
  exact.mount_height_uncertainty_mm = 0.0;
  EXPECT_FALSE(LandmarkDetector(exact).detect(frame.image_bgr, 0.0).green.seen());
  const LandmarkDetection found = LandmarkDetector().detect(frame.image_bgr, 0.0);
  ASSERT_TRUE(found.green.seen());
  EXPECT_LE(greenError(found.green, frame.green_truth), 2.0);
}

TEST(LandmarkDetector, RejectsAMountUncertaintyThatMakesNoCamera) {
  DetectorParams params;
  params.mount_height_uncertainty_mm = params.camera.mount().height_mm + 1.0;
  EXPECT_THROW(LandmarkDetector{params}, std::invalid_argument);
}

}  // namespace
}  // namespace speedy::controller::vision
