// LandmarkDetector on synthetic frames with exact truth: empty floor, tape at the image borders,
// tape partly hidden, distractors, dim / bright / tinted light, and a broad random mix.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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

TEST(LandmarkDetector, TapeCutByTheTopBorderAtAnyTurnIsSeen) {
  // The standing-face test must leave the rectangle's far part alone however it lies: sides
  // parallel, meeting beyond the border at a right angle, or meeting at its near corner.
  for (const double yaw_deg : {0.0, 20.0, 45.0, 70.0, 90.0, -30.0}) {
    SyntheticFrame frame;
    const LandmarkDetection detection = detectScene(landmarksAhead(134.0, 0.0, yaw_deg), &frame);
    ASSERT_TRUE(frame.green_truth.seen()) << yaw_deg;
    ASSERT_LT(frame.green_visible_fraction, 0.95) << yaw_deg << ": the case must clip";
    if (frame.green_visible_fraction < 0.05) continue;
    ASSERT_TRUE(detection.green.seen())
        << "yaw " << yaw_deg << " visible " << frame.green_visible_fraction;
    EXPECT_LE(greenError(detection.green, frame.green_truth), 3.0) << yaw_deg;
  }
}

// Paints a box standing on the floor (its footprint's corners as floor offsets from the point below
// the lens, mm) in `colour` over `image`: the convex hull of its eight corners seen through
// `camera`, which is its silhouette.
void paintStandingBox(cv::Mat& image, const std::vector<cv::Point2d>& base_mm, double height_mm,
                      const cv::Scalar& colour, const robot::CameraModel& camera = {}) {
  const Eigen::Vector3d lens = camera.lensPositionMm();
  std::vector<cv::Point> corners_px;
  for (const cv::Point2d& corner : base_mm) {
    for (const double z_mm : {0.0, height_mm}) {
      const std::optional<Eigen::Vector2d> pixel =
          camera.pixelOf({lens.x() + corner.x, lens.y() + corner.y, z_mm});
      ASSERT_TRUE(pixel.has_value());
      corners_px.emplace_back(static_cast<int>(std::lround(pixel->x())),
                              static_cast<int>(std::lround(pixel->y())));
    }
  }
  std::vector<cv::Point> hull;
  cv::convexHull(corners_px, hull);
  cv::fillConvexPoly(image, hull, colour, cv::LINE_AA);
}

TEST(LandmarkDetector, TheFootOfABoxOfTheTapesColourAtTheTopBorderIsNotTheTape) {
  // A 400 x 300 x 300 mm box of exactly the tape's colour, its foot near the far edge of the view:
  // what the image shows of it, cut by the top border, is no larger on the floor than the
  // rectangle's far part, but its sides are vertical edges, which spread away from the camera on
  // the floor.
  struct Case {
    const char* what;
    double near_mm, left_mm, yaw_deg;
  };
  // Face on, its foot 13 to 17 rows below the top border: sides long enough to judge. (Turned by
  // 15 deg or more, its foot is a V whose outer vertical edges are only a few rows long, and it is
  // not told from the tape.)
  const std::vector<Case> cases = {{"face on, ahead", 1150.0, 0.0, 0.0},
                                   {"face on, to the left", 1160.0, 200.0, 0.0},
                                   {"face on, to the right", 1140.0, -150.0, 0.0},
                                   {"face on, nearer", 1130.0, 50.0, 0.0}};
  // The lab's tape and a teal one (0x00a651, the detector told so): a box of each's own colour.
  struct Tape {
    world::RgbColor color;
    cv::Scalar bgr;
  };
  const std::vector<Tape> tapes = {{{30, 160, 60}, kSyntheticGreenBgr},
                                   {{0x00, 0xa6, 0x51}, cv::Scalar(0x51, 0xa6, 0x00)}};
  for (const Tape& tape : tapes) {
    for (const Case& c : cases) {
      SyntheticScene scene;
      scene.lighting.noise_sigma = 3.0;
      SyntheticFrame frame = renderSyntheticScene(scene);
      // The footprint: 300 deep, 400 across, its nearest point `near_mm` ahead.
      const double yaw = c.yaw_deg * CV_PI / 180.0;
      std::vector<cv::Point2d> base;
      for (const auto& [forward, left] :
           {std::pair{0.0, -200.0}, {0.0, 200.0}, {300.0, 200.0}, {300.0, -200.0}}) {
        base.emplace_back(forward * std::cos(yaw) - left * std::sin(yaw),
                          forward * std::sin(yaw) + left * std::cos(yaw));
      }
      double nearest = 1e9;
      for (const cv::Point2d& corner : base) nearest = std::min(nearest, corner.x);
      for (cv::Point2d& corner : base) corner += cv::Point2d(c.near_mm - nearest, c.left_mm);
      paintStandingBox(frame.image_bgr, base, 300.0, tape.bgr);
      DetectorParams params;
      params.green_tape_color = tape.color;
      LandmarkDetector detector(params);
      const LandmarkDetection detection = detector.detect(frame.image_bgr, 0.0);
      bool judged_standing = false;
      for (const BlobReport& blob : detector.lastBlobs()) {
        if (blob.landmark != Landmark::kGreen) continue;
        ASSERT_EQ(blob.box_px.y, 0) << c.what << ": the box must reach the top border";
        judged_standing |= std::string(blob.verdict) == "sides spread away like a standing face's";
      }
      EXPECT_FALSE(detection.green.seen())
          << c.what << " at " << detection.green.x << "," << detection.green.y;
      EXPECT_TRUE(judged_standing) << c.what;
    }
  }
}

// Paints the faces of a box standing on the floor (as paintStandingBox) that look towards the
// lens, each in `colour` scaled by `face_shade(i)` for the face over base edge i (corner i to
// corner i + 1): a lamp lights faces of different normals differently.
template <typename Shade>
void paintBoxFaces(cv::Mat& image, const std::vector<cv::Point2d>& base_mm, double height_mm,
                   const cv::Scalar& colour, Shade face_shade) {
  const robot::CameraModel camera;
  const Eigen::Vector3d lens = camera.lensPositionMm();
  const auto pixel = [&](const cv::Point2d& corner, double z_mm) {
    const std::optional<Eigen::Vector2d> p =
        camera.pixelOf({lens.x() + corner.x, lens.y() + corner.y, z_mm});
    EXPECT_TRUE(p.has_value());
    return p ? cv::Point(static_cast<int>(std::lround(p->x())),
                         static_cast<int>(std::lround(p->y())))
             : cv::Point();
  };
  const std::size_t n = base_mm.size();
  cv::Point2d centre;
  for (const cv::Point2d& corner : base_mm) centre += corner / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Point2d& a = base_mm[i];
    const cv::Point2d& b = base_mm[(i + 1) % n];
    const cv::Point2d middle = (a + b) / 2.0;
    // Seen from the lens (at the footprint's origin) when the face's outward side faces it.
    if ((middle - centre).dot(-middle) <= 0.0) continue;
    const std::vector<cv::Point> face = {pixel(a, 0.0), pixel(b, 0.0), pixel(b, height_mm),
                                         pixel(a, height_mm)};
    cv::fillConvexPoly(image, face, colour * face_shade(i), cv::LINE_AA);
  }
}

TEST(LandmarkDetector, TwoFacesOfABoxMeetingAtItsFootAreNotTheTape) {
  // The 400 x 300 x 300 mm box of the tape's colour turned by 25 deg, its near corner 1.15 m
  // ahead, just below the top border: its foot is a V, like a turned rectangle's near corner, and
  // its outer vertical edges are too short to judge. The lamp lights its two faces differently
  // (by 12 %): the step along the vertical through the V's corner says it is a box. Lit alike, it
  // still passes for the tape (the test's known limit), and so it does with the two-faces test
  // turned off.
  SyntheticScene scene;
  scene.lighting.noise_sigma = 3.0;
  const double yaw = 25.0 * CV_PI / 180.0;
  std::vector<cv::Point2d> base;
  for (const auto& [forward, left] :
       {std::pair{0.0, -200.0}, {0.0, 200.0}, {300.0, 200.0}, {300.0, -200.0}}) {
    base.emplace_back(forward * std::cos(yaw) - left * std::sin(yaw),
                      forward * std::sin(yaw) + left * std::cos(yaw));
  }
  double nearest = 1e9;
  for (const cv::Point2d& corner : base) nearest = std::min(nearest, corner.x);
  for (cv::Point2d& corner : base) corner += cv::Point2d(1150.0 - nearest, 0.0);
  const auto frameWithShades = [&](double first, double second) {
    SyntheticFrame frame = renderSyntheticScene(scene);
    paintBoxFaces(frame.image_bgr, base, 300.0, kSyntheticGreenBgr,
                  [&](std::size_t face) { return face % 2 == 0 ? first : second; });
    return frame.image_bgr;
  };
  const auto verdictOf = [](const cv::Mat& image, double min_step_share) {
    DetectorParams params;
    params.green_face_min_step_share = min_step_share;
    LandmarkDetector detector(params);
    const LandmarkDetection detection = detector.detect(image, 0.0);
    std::string verdict;
    for (const BlobReport& blob : detector.lastBlobs()) {
      if (blob.landmark != Landmark::kGreen) continue;
      EXPECT_EQ(blob.box_px.y, 0) << "the box must reach the top border";
      verdict = blob.verdict;
    }
    EXPECT_EQ(detection.green.seen(), verdict == "landmark") << verdict;
    return verdict;
  };
  const double share = DetectorParams{}.green_face_min_step_share;
  const cv::Mat two_shades = frameWithShades(1.0, 0.88);
  EXPECT_EQ(verdictOf(two_shades, share),
            "two faces meeting at a vertical edge, like a box's corner");
  EXPECT_EQ(verdictOf(two_shades, 1.0), "landmark");
  EXPECT_EQ(verdictOf(frameWithShades(0.94, 0.94), share), "landmark");
}

TEST(LandmarkDetector, TheNearCornerOfTheTapeCutByTheTopBorderIsStillTheTape) {
  // The rectangle turned by 35 deg, far away, only its near corner below the top border: one
  // surface, one level, under a soft shadow across part of the view as well.
  SyntheticScene scene;
  scene.lighting.noise_sigma = 3.0;
  scene.lighting.shadow_depth = 0.4;
  scene.green = FloorRect{};
  scene.green->centre_forward_cm = 150.0;
  scene.green->yaw_deg = 35.0;
  const SyntheticFrame frame = renderSyntheticScene(scene);
  ASSERT_GE(frame.green_visible_fraction, 0.05);
  LandmarkDetector detector;
  const LandmarkDetection detection = detector.detect(frame.image_bgr, 0.0);
  for (const BlobReport& blob : detector.lastBlobs()) {
    if (blob.landmark == Landmark::kGreen) {
      EXPECT_EQ(blob.box_px.y, 0) << "the tape must reach the top border";
    }
  }
  ASSERT_TRUE(detection.green.seen());
  EXPECT_LE(greenError(detection.green, frame.green_truth), 3.0);
}

TEST(LandmarkDetector, TheStripIsNotPartOfABlueGreenRectangle) {
  // A teal rectangle (0x00a651, the detector told so) with the yellow strip leaving its centre
  // sideways, the strip's colour turned towards green as a magenta floor balanced to grey turns it
  // (rendered teal_tape.map frames on pink tiles): a yellow that passes the yellow strip's tests
  // and also the teal tape's green tests. The strip is strip: the rectangle is found where it
  // is, not a 42 x 18 cm rectangle with a 40 cm tail, larger on the floor than the tape.
  SyntheticScene scene;
  scene.green = FloorRect{};
  scene.green_bgr = cv::Scalar(0x51, 0xa6, 0x00);
  scene.yellow = FloorRect{scene.green->centre_forward_cm, scene.green->centre_left_cm + 30.0, 90.0,
                           60.0, 5.0};
  scene.yellow_bgr = cv::Scalar(40, 200, 150);
  scene.lighting.noise_sigma = 2.0;
  const SyntheticFrame frame = renderSyntheticScene(scene);
  DetectorParams params;
  params.green_tape_color = {0x00, 0xa6, 0x51};
  LandmarkDetector detector(params);
  // The premise: the strip's colour passes both tapes' tests.
  const cv::Vec3d strip(40, 200, 150);
  ASSERT_LE(std::max(strip[0], strip[2]), detector.gates().green_max_other_to_green * strip[1]);
  ASSERT_GE(strip[2], detector.gates().yellow_min_red_to_green * strip[1]);
  const LandmarkDetection found = detector.detect(frame.image_bgr, 0.0);
  ASSERT_TRUE(found.green.seen());
  EXPECT_LE(greenError(found.green, frame.green_truth), 3.0)
      << found.green.x << "," << found.green.y << " truth " << frame.green_truth.x << ","
      << frame.green_truth.y;
}

TEST(LandmarkDetector, SidesShorterThanTheJudgedLengthAreNotJudged) {
  // The face-on box of TheFootOfABoxOfTheTapesColourAtTheTopBorderIsNotTheTape, its foot 13 to 17
  // rows below the top border: told that sides shorter than the whole image are not to be
  // judged, the detector no longer calls it a standing face (and takes it for the tape's far
  // part); with the default length it does.
  SyntheticScene scene;
  scene.lighting.noise_sigma = 3.0;
  SyntheticFrame frame = renderSyntheticScene(scene);
  paintStandingBox(frame.image_bgr,
                   {{1150.0, -200.0}, {1150.0, 200.0}, {1450.0, 200.0}, {1450.0, -200.0}}, 300.0,
                   kSyntheticGreenBgr);
  const auto judgedStanding = [&](double min_side_px) {
    DetectorParams params;
    params.green_min_judged_side_px = min_side_px;
    LandmarkDetector detector(params);
    detector.detect(frame.image_bgr, 0.0);
    for (const BlobReport& blob : detector.lastBlobs()) {
      if (std::string(blob.verdict) == "sides spread away like a standing face's") return true;
    }
    return false;
  };
  EXPECT_TRUE(judgedStanding(DetectorParams{}.green_min_judged_side_px));
  EXPECT_FALSE(judgedStanding(240.0));
}

TEST(LandmarkDetector, AWholeFloorPatchOfTheMapIsNotTheTape) {
  // A 200 x 200 mm sticker of the tape's own colour lying alone in view (maps/cluttered.map's
  // "Green sticker"): big enough for a partly hidden rectangle, but the map says a sticker of just
  // that footprint lies in the lab, and nothing hides the tape.
  world::Distractor sticker;
  sticker.label = "Green sticker";
  sticker.footprint.length_mm = 200.0;
  sticker.footprint.width_mm = 200.0;
  sticker.color = {30, 160, 60};
  DetectorParams knows_sticker;
  knows_sticker.floor_patches = {sticker};
  for (const auto& [forward_cm, left_cm, yaw_deg] :
       {std::tuple{70.0, 0.0, 0.0}, {95.0, -20.0, 30.0}, {55.0, 15.0, 10.0}}) {
    SyntheticScene scene;
    FloorRect square;
    square.centre_forward_cm = forward_cm;
    square.centre_left_cm = left_cm;
    square.yaw_deg = yaw_deg;
    square.length_cm = 20.0;
    square.width_cm = 20.0;
    scene.green = square;
    scene.lighting.noise_sigma = 3.0;
    const SyntheticFrame frame = renderSyntheticScene(scene);
    ASSERT_GE(frame.green_visible_fraction, 0.99) << forward_cm << ": the sticker must be whole";
    LandmarkDetector without_map;
    EXPECT_TRUE(without_map.detect(frame.image_bgr).green.seen())
        << forward_cm << ": without the map it passes for a partly hidden rectangle";
    LandmarkDetector detector(knows_sticker);
    EXPECT_FALSE(detector.detect(frame.image_bgr).green.seen()) << forward_cm;
  }
  // The tape itself, whole, cut by a border or with a corner hidden, is still seen by the
  // detector that knows the sticker; only a partly hidden rectangle of the sticker's size is not.
  LandmarkDetector detector(knows_sticker);
  for (const double forward_cm : {60.0, 95.0, 134.0}) {
    const SyntheticFrame frame = renderSyntheticScene(landmarksAhead(forward_cm));
    EXPECT_TRUE(detector.detect(frame.image_bgr).green.seen()) << forward_cm;
  }
  SyntheticScene hidden = landmarksAhead(95.0);
  ImageShape box;  // a grey box in front of the rectangle's right end
  box.kind = ImageShape::Kind::kRectangle;
  box.centre_px = {245.0, 60.0};
  box.size_px = {90.0, 90.0};
  box.colour_bgr = cv::Scalar(90, 95, 100);
  hidden.occluders.push_back(box);
  const SyntheticFrame frame = renderSyntheticScene(hidden);
  ASSERT_LT(frame.green_visible_fraction, 0.95);
  EXPECT_TRUE(detector.detect(frame.image_bgr).green.seen()) << frame.green_visible_fraction;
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

// openBlobs works on the mask's non-zero bounding box only; it must give what the opening and the
// contours over the whole mask give, blobs at every border and lone speckles included.
TEST(OpenBlobs, GivesTheWholeMasksOpeningAndContours) {
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::RNG rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    cv::Mat raw(120, 160, CV_8UC1, cv::Scalar(0));
    const int blobs = rng.uniform(0, 4);
    for (int k = 0; k < blobs; ++k) {
      const cv::Point corner(rng.uniform(-10, 160), rng.uniform(-10, 120));
      cv::rectangle(raw, cv::Rect(corner, cv::Size(rng.uniform(1, 40), rng.uniform(1, 30))),
                    cv::Scalar(255), cv::FILLED);
    }
    const int speckles = rng.uniform(0, 30);
    for (int k = 0; k < speckles; ++k) {
      raw.at<uchar>(rng.uniform(0, 120), rng.uniform(0, 160)) = 255;
    }
    if (trial % 4 == 3) {  // a patch of dense noise: every local pattern, at a border or not
      const cv::Rect patch = cv::Rect(rng.uniform(-20, 150), rng.uniform(-20, 110),
                                      rng.uniform(5, 60), rng.uniform(5, 60)) &
                             cv::Rect(0, 0, raw.cols, raw.rows);
      if (!patch.empty()) {
        cv::Mat noise(patch.size(), CV_8UC1);
        rng.fill(noise, cv::RNG::UNIFORM, 0, 2);
        raw(patch).setTo(255, noise);
      }
    }
    cv::Mat expected;
    cv::morphologyEx(raw, expected, cv::MORPH_OPEN, kernel);
    std::vector<std::vector<cv::Point>> expected_contours;
    cv::findContours(expected, expected_contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);

    cv::Mat opened(5, 5, CV_8UC1, cv::Scalar(255));  // a stale buffer of another size
    std::vector<std::vector<cv::Point>> contours{{cv::Point(1, 1)}};
    openBlobs(raw, opened, contours);
    ASSERT_EQ(opened.size(), raw.size()) << "trial " << trial;
    EXPECT_EQ(cv::countNonZero(opened != expected), 0) << "trial " << trial;
    EXPECT_EQ(contours, expected_contours) << "trial " << trial;
  }
}

// The detector computes the white balance's 20x15 thumbnail by hand; its gains must be those of
// the OpenCV calls the thumbnail's steps stand for (cv::resize nearest, cv::transform,
// cv::cvtColor, cv::inRange, cv::mean), to the last bit, in any light.
TEST(LandmarkDetector, WhiteBalanceGainsAreThoseOfOpenCvsCalls) {
  const double max_gain = DetectorParams{}.max_white_balance_gain;
  const auto greyWorld = [max_gain](const cv::Scalar& mean_bgr) {
    const double level = (mean_bgr[0] + mean_bgr[1] + mean_bgr[2]) / 3.0;
    cv::Vec3d gains{1.0, 1.0, 1.0};
    if (level < 1.0) return gains;
    for (int channel = 0; channel < 3; ++channel) {
      gains[channel] =
          std::clamp(level / std::max(mean_bgr[channel], 1e-3), 1.0 / max_gain, max_gain);
    }
    return gains;
  };
  const auto referenceGains = [&](const cv::Mat& image_bgr) {
    cv::Mat half, thumb, balanced, hsv, neutral;
    cv::resize(image_bgr, half, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
    cv::resize(half, thumb, cv::Size(20, 15), 0, 0, cv::INTER_NEAREST);
    cv::Vec3d gains{1.0, 1.0, 1.0};
    bool found = false;
    for (const int max_saturation : {110, 48}) {
      cv::transform(thumb, balanced, cv::Matx33d(gains[0], 0, 0, 0, gains[1], 0, 0, 0, gains[2]));
      cv::cvtColor(balanced, hsv, cv::COLOR_BGR2HSV);
      cv::inRange(hsv, cv::Scalar(0, 0, 12), cv::Scalar(180, max_saturation, 255), neutral);
      if (cv::countNonZero(neutral) < 60) break;
      gains = greyWorld(cv::mean(thumb, neutral));
      found = true;
    }
    return found ? gains : greyWorld(cv::mean(thumb));
  };
  LandmarkDetector detector;
  const auto check = [&](const cv::Mat& image, const std::string& what) {
    detector.detect(image, 0.0);
    const cv::Vec3d expected = referenceGains(image);
    for (int channel = 0; channel < 3; ++channel) {
      EXPECT_EQ(detector.lastWhiteBalanceGains()[channel], expected[channel])
          << what << " channel " << channel;
    }
  };
  for (std::uint64_t index = 0; index < 150; ++index) {
    check(renderSyntheticScene(randomSyntheticScene(11, index)).image_bgr,
          "random scene " + std::to_string(index));
  }
  for (const char* set : {"rendered", "rendered_teal"}) {
    std::vector<cv::String> files;
    cv::glob(std::string(SPEEDY_TEST_DATA_DIR) + "/vision/" + set + "/images/*.png", files);
    EXPECT_FALSE(files.empty()) << set;
    for (const cv::String& file : files) check(cv::imread(file, cv::IMREAD_COLOR), file);
  }
  // Flat frames: a grey floor under tinted light, a saturated colour (too few neutral pixels),
  // black.
  check(cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 120, 160)), "warm grey");
  check(cv::Mat(240, 320, CV_8UC3, cv::Scalar(20, 200, 30)), "green");
  check(cv::Mat(240, 320, CV_8UC3, cv::Scalar(0, 0, 0)), "black");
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
