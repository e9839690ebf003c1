#include "speedy/render/sim_camera.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "render_test_support.hpp"
#include "speedy/render/camera_realism.hpp"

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

TEST(SimCamera, CountsItsRenderingAndEffectsTimeOnItsThread) {
  const robot::Pose2D pose{testlab::kGreenCenterX, 1400.0, 90.0};
  SensorEffects effects;
  effects.yuyv = true;
  effects.mjpeg_quality = 70;
  SimCamera plain(
      testLabRenderer(), [&pose] { return pose; }, [] { return 0.0; });
  SimCamera webcam(
      testLabRenderer(), [&pose](double) { return pose; }, [] { return 0.0; }, Lighting{}, effects,
      1);
  const CameraTimes before = cameraTimesOnThisThread();
  for (int frame = 0; frame < 5; ++frame) ASSERT_TRUE(plain.grab().ok);
  const CameraTimes after_plain = cameraTimesOnThisThread();
  EXPECT_GT(after_plain.render_s, before.render_s);
  for (int frame = 0; frame < 5; ++frame) ASSERT_TRUE(webcam.grab().ok);
  const CameraTimes after_webcam = cameraTimesOnThisThread();
  EXPECT_GT(after_webcam.render_s, after_plain.render_s);
  // YUYV and JPEG take time of their own; without effects there is next to nothing to do.
  EXPECT_GT(after_webcam.effects_s - after_plain.effects_s,
            10.0 * (after_plain.effects_s - before.effects_s));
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

// Sensor effects (SimCamera's second constructor).

// A robot that passes `start` at time 0 turning left at `turn_deg_s` and driving forward at
// `speed_mm_s`, as seen at time t.
struct MovingRobot {
  robot::Pose2D start;
  double turn_deg_s = 0.0;
  double speed_mm_s = 0.0;

  robot::Pose2D at(double time_s) const {
    const double heading_deg = start.heading_deg + turn_deg_s * time_s;
    const double heading_rad = start.heading_deg * M_PI / 180.0;
    return {start.x_mm + speed_mm_s * time_s * std::cos(heading_rad),
            start.y_mm + speed_mm_s * time_s * std::sin(heading_rad), heading_deg};
  }
};

const robot::Pose2D kFacingGreen{testlab::kGreenCenterX, testlab::kGreenCenterY - 1000.0, 90.0};

SimCamera cameraWith(const SensorEffects& effects, const MovingRobot& robot, const double& now_s,
                     const Lighting& lighting = {}, std::uint64_t seed = 1) {
  return SimCamera(
      testLabRenderer(), [robot](double time_s) { return robot.at(time_s); },
      [&now_s] { return now_s; }, lighting, effects, seed);
}

double meanLevel(const cv::Mat& image_bgr) {
  const cv::Scalar means = cv::mean(image_bgr);
  return (means[0] + means[1] + means[2]) / 3.0;
}

cv::Mat grey32(const cv::Mat& image_bgr, int first_row, int rows) {
  cv::Mat grey;
  cv::cvtColor(image_bgr.rowRange(first_row, first_row + rows), grey, cv::COLOR_BGR2GRAY);
  cv::Mat grey_f;
  grey.convertTo(grey_f, CV_32F);
  return grey_f;
}

// Energy of the grey image's horizontal gradient: an edge of height h smeared over w pixels
// contributes about h^2 / w, so it falls as the image blurs sideways.
double horizontalDetail(const cv::Mat& image_bgr) {
  const cv::Mat grey = grey32(image_bgr, 0, image_bgr.rows);
  cv::Mat dx;
  cv::Sobel(grey, dx, CV_32F, 1, 0);
  return cv::norm(dx, cv::NORM_L2SQR);
}

TEST(SimCameraEffects, AllEffectsOffGiveTheFramesOfACameraWithout) {
  const Lighting lighting = parseLighting("noise_sigma=3,blur_sigma_px=0.7", 2);
  const robot::Pose2D pose = kFacingGreen;
  double now_s = 3.0;
  SimCamera plain(
      testLabRenderer(), [&pose] { return pose; }, [&now_s] { return now_s; }, lighting);
  SimCamera with_effects = cameraWith(SensorEffects{}, {pose}, now_s, lighting);
  for (int frame = 0; frame < 3; ++frame) {
    const robot::CameraFrame a = plain.grab();
    const robot::CameraFrame b = with_effects.grab();
    ASSERT_TRUE(a.ok && b.ok);
    EXPECT_EQ(a.captured_at_s, b.captured_at_s);
    EXPECT_FALSE(differ(a.image_bgr, b.image_bgr));
  }
}

TEST(SimCameraEffects, AutoExposureIsOverBrightAfterTheSceneBrightensThenSettles) {
  SensorEffects effects;
  effects.auto_exposure = true;
  effects.exposure_target_level = 110.0;
  effects.exposure_time_constant_frames = 3.0;
  double now_s = 0.0;
  SimCamera camera = cameraWith(effects, {kFacingGreen}, now_s, parseLighting("brightness=0.5", 1));
  // Settled from the first frame on.
  const double settled = meanLevel(camera.grab().image_bgr);
  EXPECT_NEAR(settled, 110.0, 3.0);
  EXPECT_NEAR(meanLevel(camera.grab().image_bgr), 110.0, 3.0);
  // The light doubles: the next frame is about twice as bright, then the gain follows.
  camera.setLighting(parseLighting("brightness=1.0", 1));
  std::vector<double> levels;
  for (int frame = 0; frame < 15; ++frame) levels.push_back(meanLevel(camera.grab().image_bgr));
  EXPECT_GT(levels[0], 1.6 * settled);
  for (std::size_t frame = 1; frame < levels.size(); ++frame) {
    EXPECT_LT(levels[frame], levels[frame - 1] + 0.5) << frame;
  }
  // After one time constant about 1/e of the excess is left, after five almost none.
  EXPECT_NEAR(levels[3] - settled, (levels[0] - settled) / std::exp(1.0), 6.0);
  EXPECT_NEAR(levels[14], 110.0, 3.0);
  EXPECT_LT(camera.exposureGain(), 1.2);
}

// Exposure acts before the sensor clips: a frame too bright for the sensor is exposed down (the
// render at brightness x gain), not clipped and then greyed by a gain below 1.
TEST(SimCameraEffects, AutoExposureExposesABrightSceneDownInsteadOfGreyingItsClippedLight) {
  SensorEffects effects;
  effects.auto_exposure = true;
  effects.exposure_target_level = 100.0;
  double now_s = 0.0;
  const Lighting bright = parseLighting("brightness=2.0", 1);
  SimCamera camera = cameraWith(effects, {kFacingGreen}, now_s, bright);
  const cv::Mat exposed = camera.grab().image_bgr;
  EXPECT_LT(camera.exposureGain(), 0.8);
  EXPECT_NEAR(meanLevel(exposed), 100.0, 5.0);
  const cv::Mat clipped = testLabRenderer().render(kFacingGreen, bright, 0, false).image_bgr;
  cv::Mat exposed_grey, clipped_grey;
  cv::extractChannel(exposed, exposed_grey, 1);
  cv::extractChannel(clipped, clipped_grey, 1);
  EXPECT_LT(cv::countNonZero(exposed_grey >= 250), cv::countNonZero(clipped_grey >= 250) / 2 + 1);
  // The tape keeps its hue (b - r) / (g - r): clipped then greyed, its green would fall short.
  const cv::Mat nominal = testLabRenderer().render(kFacingGreen, Lighting{}, 0, false).image_bgr;
  const auto tapeHue = [&nominal](const cv::Mat& image) {
    cv::Mat channels[3];
    cv::split(nominal, channels);
    const cv::Mat tape = (channels[1] - cv::max(channels[0], channels[2])) > 60;
    const cv::Scalar mean = cv::mean(image, tape);
    return (mean[0] - mean[2]) / (mean[1] - mean[2]);
  };
  EXPECT_NEAR(tapeHue(exposed), tapeHue(nominal), 0.03);
}

TEST(SimCameraEffects, AutoWhiteBalanceTurnsATintedSceneGreyOverSeveralFrames) {
  SensorEffects effects;
  effects.auto_white_balance = true;
  effects.white_balance_time_constant_frames = 4.0;
  double now_s = 0.0;
  SimCamera camera = cameraWith(effects, {kFacingGreen}, now_s);
  const auto redOverBlue = [](const cv::Mat& image) {
    const cv::Scalar means = cv::mean(image);
    return means[2] / means[0];
  };
  // Grey world: the first frame's red and blue means are alike.
  EXPECT_NEAR(redOverBlue(camera.grab().image_bgr), 1.0, 0.03);
  // Warm light: the next frame is red, then the balance follows.
  camera.setLighting(parseLighting("temperature_shift=0.5", 1));
  const double first = redOverBlue(camera.grab().image_bgr);
  EXPECT_GT(first, 1.15);
  double last = first;
  for (int frame = 0; frame < 20; ++frame) last = redOverBlue(camera.grab().image_bgr);
  EXPECT_NEAR(last, 1.0, 0.03);
  EXPECT_LT(camera.whiteBalanceGains()[2], 1.0);
  EXPECT_GT(camera.whiteBalanceGains()[0], 1.0);
}

TEST(SimCameraEffects, YuyvSharesChromaBetweenPairsOfColumns) {
  SensorEffects effects;
  effects.yuyv = true;
  double now_s = 0.0;
  SimCamera camera = cameraWith(effects, {kFacingGreen}, now_s);
  const cv::Mat image = camera.grab().image_bgr;
  const cv::Mat clean = testLabRenderer().render(kFacingGreen, Lighting{}, 0, false).image_bgr;
  cv::Mat ycrcb;
  cv::cvtColor(image, ycrcb, cv::COLOR_BGR2YCrCb);
  cv::Mat clean_ycrcb;
  cv::cvtColor(clean, clean_ycrcb, cv::COLOR_BGR2YCrCb);
  int pairs_apart = 0;
  int clean_pairs_apart = 0;
  for (int row = 0; row < ycrcb.rows; ++row) {
    for (int col = 0; col + 1 < ycrcb.cols; col += 2) {
      for (int channel = 1; channel < 3; ++channel) {
        const auto gap = [&](const cv::Mat& m) {
          return std::abs(m.at<cv::Vec3b>(row, col)[channel] -
                          m.at<cv::Vec3b>(row, col + 1)[channel]);
        };
        pairs_apart += gap(ycrcb) > 2;
        clean_pairs_apart += gap(clean_ycrcb) > 2;
      }
    }
  }
  EXPECT_EQ(pairs_apart, 0);
  EXPECT_GT(clean_pairs_apart, 50);  // the tape's edges
  // Brightness stays: only chroma is shared.
  EXPECT_LT(cv::norm(grey32(image, 0, image.rows), grey32(clean, 0, clean.rows), cv::NORM_L1) /
                image.total(),
            1.0);
}

// Mean |horizontal step| of the grey image across the 8-pixel block borders (columns 8, 16, ...)
// over the mean step within blocks: about 1 for an image without block structure.
double blockBorderRatio(const cv::Mat& image_bgr) {
  const cv::Mat grey = grey32(image_bgr, 0, image_bgr.rows);
  double across = 0.0;
  double within = 0.0;
  int across_count = 0;
  int within_count = 0;
  for (int row = 0; row < grey.rows; ++row) {
    for (int col = 1; col < grey.cols; ++col) {
      const double step = std::abs(grey.at<float>(row, col) - grey.at<float>(row, col - 1));
      if (col % 8 == 0) {
        across += step;
        ++across_count;
      } else {
        within += step;
        ++within_count;
      }
    }
  }
  return (across / across_count) / (within / within_count);
}

TEST(SimCameraEffects, MjpegArtefactsAreBoundedAndAlignedToEightByEightBlocks) {
  SensorEffects effects;
  effects.mjpeg_quality = 50;
  double now_s = 0.0;
  // Sensor noise is what JPEG at quality 50 smooths within blocks and not across them.
  const Lighting noisy = parseLighting("noise_sigma=4", 1);
  SimCamera camera = cameraWith(effects, {kFacingGreen}, now_s, noisy);
  const cv::Mat image = camera.grab().image_bgr;
  const cv::Mat clean = testLabRenderer().render(kFacingGreen, noisy, 0, false).image_bgr;
  ASSERT_TRUE(differ(image, clean));
  // Bounded: within a few levels of the frame.
  EXPECT_GT(cv::PSNR(image, clean), 30.0);
  // Blocks: the rendered frame has no 8-pixel structure; the decoded one steps at block borders
  // (4.2 times the step within blocks when measured).
  EXPECT_NEAR(blockBorderRatio(clean), 1.0, 0.1);
  EXPECT_GT(blockBorderRatio(image), 2.0);
}

TEST(SimCameraEffects, MotionBlurGrowsWithTheTurnRateAndIsNothingWithoutATurn) {
  SensorEffects effects;
  effects.exposure_time_s = 0.03;
  double now_s = 0.0;
  const cv::Mat still_render =
      testLabRenderer().render(MovingRobot{kFacingGreen}.at(0.0), Lighting{}, 0, false).image_bgr;
  // Driving straight without turning: no blur at all (only the turn is modelled).
  SimCamera straight = cameraWith(effects, {kFacingGreen, 0.0, 300.0}, now_s);
  const cv::Mat straight_image = straight.grab().image_bgr;
  EXPECT_FALSE(differ(straight_image, testLabRenderer()
                                          .render(MovingRobot{kFacingGreen, 0.0, 300.0}.at(0.0),
                                                  Lighting{}, 0, false)
                                          .image_bgr));
  std::vector<double> detail;
  for (const double turn_deg_s : {0.0, 20.0, 60.0}) {
    SimCamera camera = cameraWith(effects, {kFacingGreen, turn_deg_s}, now_s);
    const cv::Mat image = camera.grab().image_bgr;
    if (turn_deg_s == 0.0) {
      EXPECT_FALSE(differ(image, still_render));
    }
    detail.push_back(horizontalDetail(image));
  }
  EXPECT_LT(detail[1], 0.9 * detail[0]);
  EXPECT_LT(detail[2], 0.8 * detail[1]);
}

TEST(SimCameraEffects, RollingShutterShiftsRowsByTheirReadoutTimeWhileTurning) {
  SensorEffects effects;
  effects.readout_time_s = 0.03;
  double now_s = 0.0;
  const MovingRobot turning{kFacingGreen, 60.0};
  // Noise gives every band a texture to correlate (the same noise: frame 0 of each).
  const Lighting noisy = parseLighting("noise_sigma=8", 1);
  SimCamera camera = cameraWith(effects, turning, now_s, noisy);
  const cv::Mat image = camera.grab().image_bgr;
  // The frame's pose is the last row's: the bottom rows are as rendered, the top rows were read
  // 30 ms earlier, when the robot had turned 1.8 deg less far left, so the scene there lies further
  // left. fx cos(tilt) 1.8 deg = 330 * 0.84 * 0.0314 = 8.7 px at the image centre.
  const cv::Mat reference = testLabRenderer().render(turning.at(0.0), noisy, 0, false).image_bgr;
  const auto shiftOf = [&](int first_row) {
    return cv::phaseCorrelate(grey32(reference, first_row, 40), grey32(image, first_row, 40)).x;
  };
  const double top_shift = shiftOf(0);
  const double middle_shift = shiftOf(100);
  const double bottom_shift = shiftOf(200);
  EXPECT_LT(top_shift, -6.0);
  EXPECT_GT(top_shift, -12.0);
  EXPECT_LT(middle_shift, top_shift / 3.0);
  EXPECT_GT(middle_shift, top_shift * 2.0 / 3.0);
  EXPECT_NEAR(bottom_shift, 0.0, 1.5);
  // Turning the other way shifts the other way.
  SimCamera mirrored = cameraWith(effects, {kFacingGreen, -60.0}, now_s, noisy);
  const cv::Mat mirrored_image = mirrored.grab().image_bgr;
  const cv::Mat mirrored_reference =
      testLabRenderer().render(MovingRobot{kFacingGreen, -60.0}.at(0.0), noisy, 0, false).image_bgr;
  EXPECT_GT(cv::phaseCorrelate(grey32(mirrored_reference, 0, 40), grey32(mirrored_image, 0, 40)).x,
            6.0);
}

TEST(SimCameraEffects, LatencyShowsTheEarlierPoseStampedWithItsTime) {
  SensorEffects effects;
  effects.latency_s = 0.12;
  double now_s = 2.0;
  const MovingRobot driving{{testlab::kGreenCenterX, 800.0, 90.0}, 0.0, 400.0};
  SimCamera camera = cameraWith(effects, driving, now_s);
  const robot::CameraFrame frame = camera.grab();
  ASSERT_TRUE(frame.ok);
  EXPECT_DOUBLE_EQ(frame.captured_at_s, 1.88);
  // 48 mm behind where the robot is now.
  EXPECT_FALSE(differ(
      frame.image_bgr,
      testLabRenderer().render(driving.at(frame.captured_at_s), Lighting{}, 0, false).image_bgr));
  EXPECT_TRUE(differ(frame.image_bgr,
                     testLabRenderer().render(driving.at(2.0), Lighting{}, 0, false).image_bgr));
}

TEST(SimCameraEffects, DropsAndRepeatsFramesAtTheirProbabilities) {
  SensorEffects effects;
  effects.dropped_frame_probability = 0.2;
  effects.repeated_frame_probability = 0.1;
  double now_s = 0.0;
  SimCamera camera = cameraWith(effects, {kFacingGreen, 30.0}, now_s, {}, 5);
  const int grabs = 400;
  int dropped = 0;
  int repeated = 0;
  robot::CameraFrame previous;
  for (int grab = 0; grab < grabs; ++grab) {
    now_s = 0.1 * grab;
    const robot::CameraFrame frame = camera.grab();
    if (!frame.ok) {
      ++dropped;
      EXPECT_TRUE(frame.image_bgr.empty());
      EXPECT_NE(frame.error.find("dropped"), std::string::npos);
      continue;
    }
    if (frame.captured_at_s != now_s) {
      ++repeated;
      // The last frame delivered, image and stamp.
      EXPECT_EQ(frame.captured_at_s, previous.captured_at_s);
      EXPECT_FALSE(differ(frame.image_bgr, previous.image_bgr));
    }
    previous = frame;
  }
  // Binomial: 80 +- 8 dropped, 40 +- 6 repeated (4 standard deviations allowed).
  EXPECT_NEAR(dropped, 80, 32);
  EXPECT_NEAR(repeated, 40, 24);
  EXPECT_EQ(camera.framesGrabbed(), static_cast<std::uint64_t>(grabs));
}

TEST(SimCameraEffects, TheSameSeedDropsTheSameFrames) {
  SensorEffects effects;
  effects.dropped_frame_probability = 0.5;
  double now_s = 0.0;
  SimCamera a = cameraWith(effects, {kFacingGreen}, now_s, {}, 8);
  SimCamera b = cameraWith(effects, {kFacingGreen}, now_s, {}, 8);
  SimCamera c = cameraWith(effects, {kFacingGreen}, now_s, {}, 9);
  std::string pattern_a, pattern_b, pattern_c;
  for (int grab = 0; grab < 30; ++grab) {
    pattern_a += a.grab().ok ? '1' : '0';
    pattern_b += b.grab().ok ? '1' : '0';
    pattern_c += c.grab().ok ? '1' : '0';
  }
  EXPECT_EQ(pattern_a, pattern_b);
  EXPECT_NE(pattern_a, pattern_c);
}

TEST(SimCameraEffects, RejectsEffectsOutOfRange) {
  SensorEffects bad;
  bad.latency_s = 0.5;
  double now_s = 0.0;
  EXPECT_THROW(cameraWith(bad, {kFacingGreen}, now_s), std::invalid_argument);
  bad = {};
  bad.mjpeg_quality = 101;
  EXPECT_THROW(cameraWith(bad, {kFacingGreen}, now_s), std::invalid_argument);
  EXPECT_THROW(SimCamera(
                   testLabRenderer(), std::function<robot::Pose2D(double)>(), [] { return 0.0; },
                   Lighting{}, SensorEffects{}, 0),
               std::invalid_argument);
}

TEST(SimCameraEffects, ARandomizedDrawRendersThroughItsTrueCameraWithEveryEffect) {
  // The strongest lens the ranges allow, with the rest drawn: the renderer and every effect run.
  CameraRealism realism = sampleCameraRealism({}, 21);
  realism.distortion_k1 = -0.3;
  realism.focal_length_error = -0.05;
  LabRenderer renderer(testlab::testLab(),
                       robot::CameraModel(trueCamera(robot::speedyWebcam(), realism)));
  double now_s = 1.0;
  const MovingRobot turning{kFacingGreen, 50.0, 200.0};
  SimCamera camera(
      renderer, [turning](double time_s) { return turning.at(time_s); }, [&now_s] { return now_s; },
      Lighting{}, realism.sensor, 21);
  int delivered = 0;
  for (int grab = 0; grab < 8; ++grab) {
    now_s += 0.1;
    const robot::CameraFrame frame = camera.grab();
    if (!frame.ok) {
      EXPECT_NE(frame.error.find("dropped"), std::string::npos) << frame.error;
      continue;
    }
    ++delivered;
    EXPECT_EQ(frame.image_bgr.size(), cv::Size(robot::kImageWidthPx, robot::kImageHeightPx));
    EXPECT_LE(frame.captured_at_s, now_s - 0.03);
  }
  EXPECT_GE(delivered, 6);
}

}  // namespace
}  // namespace speedy::render
