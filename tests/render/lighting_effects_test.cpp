// Each lighting effect must change the image, and do so the same way every time for the same seed
// (and frame, for the noise).

#include <string>

#include <gtest/gtest.h>

#include "render_test_support.hpp"

namespace speedy::render {
namespace {

using testlab::differ;
using testlab::testLabRenderer;

// On the strip between the green rectangle and the station, facing the station: tape, floor, and
// the lamp's pool all in view.
const robot::Pose2D kOnStrip{testlab::kGreenCenterX, 2600.0, 90.0};

cv::Mat renderWith(const Lighting& lighting, std::uint64_t frame = 0,
                   const robot::Pose2D& pose = kOnStrip) {
  return testLabRenderer().render(pose, lighting, frame, false).image_bgr;
}

double meanLevel(const cv::Mat& image) {
  const cv::Scalar mean = cv::mean(image);
  return (mean[0] + mean[1] + mean[2]) / 3.0;
}

struct EffectCase {
  std::string spec;
};

class LightingEffect : public ::testing::TestWithParam<EffectCase> {};

TEST_P(LightingEffect, ChangesTheImageAndIsDeterministic) {
  const Lighting lighting = parseLighting(GetParam().spec, 5);
  const cv::Mat nominal = renderWith(Lighting{});
  const cv::Mat first = renderWith(lighting);
  EXPECT_TRUE(differ(nominal, first));
  EXPECT_FALSE(differ(first, renderWith(lighting)));
}

INSTANTIATE_TEST_SUITE_P(
    EveryEffect, LightingEffect,
    ::testing::Values(EffectCase{"brightness=0.5"}, EffectCase{"brightness=1.8"},
                      EffectCase{"spot_intensity=0.7"}, EffectCase{"shadow_count=6"},
                      EffectCase{"temperature_shift=0.6"}, EffectCase{"temperature_shift=-0.6"},
                      EffectCase{"noise_sigma=4"}, EffectCase{"blur_sigma_px=1"}),
    [](const ::testing::TestParamInfo<EffectCase>& info) {
      std::string name = info.param.spec;
      for (char& c : name) {
        c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      }
      return name;
    });

TEST(LightingEffects, BrightnessScalesTheImage) {
  const double nominal = meanLevel(renderWith(Lighting{}));
  EXPECT_NEAR(meanLevel(renderWith(Lighting{.brightness = 0.5})), nominal * 0.5, 2.0);
  EXPECT_GT(meanLevel(renderWith(Lighting{.brightness = 1.5})), nominal * 1.3);
}

TEST(LightingEffects, WarmLightIsRedderAndColdLightBluer) {
  const cv::Scalar warm = cv::mean(renderWith(Lighting{.temperature_shift = 0.8}));
  const cv::Scalar cold = cv::mean(renderWith(Lighting{.temperature_shift = -0.8}));
  // BGR order.
  EXPECT_GT(warm[2] - warm[0], cold[2] - cold[0] + 40.0);
}

TEST(LightingEffects, TheLampBrightensTheFloorInFrontOfTheStation) {
  const double nominal = meanLevel(renderWith(Lighting{}));
  EXPECT_GT(meanLevel(renderWith(Lighting{.spot_intensity = 0.5})), nominal + 10.0);
}

TEST(LightingEffects, ShadowsDarkenAndDependOnTheSeed) {
  const Lighting shadows =
      parseLighting("shadow_count=8,shadow_darkness=0.7,shadow_size_mm=800", 1);
  Lighting other_seed = shadows;
  other_seed.seed = 2;
  const cv::Mat image = renderWith(shadows);
  EXPECT_LT(meanLevel(image), meanLevel(renderWith(Lighting{})) - 1.0);
  EXPECT_TRUE(differ(image, renderWith(other_seed)));
}

TEST(LightingEffects, NoiseIsNewEachFrameAndFixedByTheSeed) {
  const Lighting noisy = parseLighting("noise_sigma=6", 3);
  Lighting other_seed = noisy;
  other_seed.seed = 4;
  const cv::Mat frame0 = renderWith(noisy, 0);
  EXPECT_FALSE(differ(frame0, renderWith(noisy, 0)));
  EXPECT_TRUE(differ(frame0, renderWith(noisy, 1)));
  EXPECT_TRUE(differ(frame0, renderWith(other_seed, 0)));
  // Its size: the difference from the clean image has about the requested spread.
  cv::Mat difference;
  cv::subtract(frame0, renderWith(Lighting{}), difference, cv::noArray(), CV_32F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(difference.reshape(1), mean, stddev);
  EXPECT_NEAR(stddev[0], 6.0, 0.6);
  EXPECT_NEAR(mean[0], 0.0, 0.3);
}

TEST(LightingEffects, BlurSoftensEdges) {
  const cv::Mat sharp = renderWith(Lighting{});
  const cv::Mat blurred = renderWith(Lighting{.blur_sigma_px = 1.5});
  cv::Mat sharp_edges, blurred_edges;
  cv::Laplacian(sharp, sharp_edges, CV_32F);
  cv::Laplacian(blurred, blurred_edges, CV_32F);
  EXPECT_LT(cv::norm(blurred_edges), 0.6 * cv::norm(sharp_edges));
}

TEST(LightingEffects, EffectsLeaveTheGroundTruthAlone) {
  const GroundTruth plain = *testLabRenderer().render(kOnStrip, Lighting{}, 0, true).truth;
  const GroundTruth lit = *testLabRenderer().render(kOnStrip, randomLighting(8, 2), 0, true).truth;
  EXPECT_EQ(nlohmann::json(toJson(plain)), nlohmann::json(toJson(lit)));
}

}  // namespace
}  // namespace speedy::render
