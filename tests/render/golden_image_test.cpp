// Golden images: a few views of the test lab, compared with PNGs kept in
// tests/render/data/golden/. A different Mesa version may round a few edge pixels differently, so
// the comparison allows a small share of differing pixels and a small mean difference; a change in
// geometry, colours, camera or lighting fails it.
//
// To regenerate after an intended change (then look at the images before committing them):
//   SPEEDY_REGENERATE_GOLDEN=1 build-render/tests/speedy_render_tests --gtest_filter='GoldenImage*'

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "render_test_support.hpp"

namespace speedy::render {
namespace {

struct GoldenView {
  std::string name;
  robot::Pose2D pose;
  std::string light;
};

// Allowed: at most 0.5 % of the pixels differing by more than 8 levels, and a mean absolute
// difference under 0.5 levels.
constexpr double kMaxDifferingShare = 0.005;
constexpr int kDifferingLevels = 8;
constexpr double kMaxMeanDifference = 0.5;

class GoldenImage : public ::testing::TestWithParam<GoldenView> {};

TEST_P(GoldenImage, MatchesTheCommittedImage) {
  const GoldenView& view = GetParam();
  const cv::Mat image = testlab::testLabRenderer()
                            .render(view.pose, parseLighting(view.light, 1), 0, false)
                            .image_bgr;
  const std::filesystem::path path =
      std::filesystem::path(SPEEDY_TEST_DATA_DIR) / "golden" / (view.name + ".png");
  if (std::getenv("SPEEDY_REGENERATE_GOLDEN") != nullptr) {
    std::filesystem::create_directories(path.parent_path());
    ASSERT_TRUE(cv::imwrite(path.string(), image)) << path;
    GTEST_SKIP() << "regenerated " << path;
  }
  const cv::Mat golden = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(golden.empty()) << "missing golden image " << path;
  ASSERT_EQ(golden.size(), image.size());
  cv::Mat difference;
  cv::absdiff(image, golden, difference);
  cv::Mat per_pixel;
  cv::transform(difference, per_pixel, cv::Matx13f(1, 1, 1));  // sum over channels
  cv::Mat differing = per_pixel > kDifferingLevels;
  const double differing_share = cv::countNonZero(differing) / double(image.total());
  const cv::Scalar mean = cv::mean(difference);
  EXPECT_LE(differing_share, kMaxDifferingShare) << view.name;
  EXPECT_LE((mean[0] + mean[1] + mean[2]) / 3.0, kMaxMeanDifference) << view.name;
}

INSTANTIATE_TEST_SUITE_P(
    TestLab, GoldenImage,
    ::testing::Values(
        GoldenView{
            "green_1m", {testlab::kGreenCenterX, testlab::kGreenCenterY - 1000.0, 90.0}, "nominal"},
        GoldenView{"strip_to_dock", {testlab::kGreenCenterX + 40.0, 3050.0, 93.0}, "nominal"},
        GoldenView{"green_mat", {1000.0, 100.0, 80.0}, "nominal"},
        GoldenView{"dock_lamp_shadows",
                   {testlab::kGreenCenterX, 2700.0, 90.0},
                   "spot_intensity=0.5,shadow_count=5,shadow_darkness=0.6,seed=4"},
        GoldenView{
            "yellow_box_warm_dim", {3000.0, 2380.0, 10.0}, "brightness=0.6,temperature_shift=0.5"}),
    [](const ::testing::TestParamInfo<GoldenView>& info) { return info.param.name; });

}  // namespace
}  // namespace speedy::render
