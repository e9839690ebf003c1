// LandmarkDetector on frames rendered by the OSMesa camera (`speedy dataset --lighting random`,
// seed 3: tests/controller/data/vision/rendered/labels.jsonl holds the renderer's ground truth):
// landmarks near, far and cut by the border, the strip, the green box and yellow mat distractors,
// dim, bright, warm, cold, shadowed frames; and box_top_border_*.png (seed 1's frames 92, 578, 1702)
// where the green storage box, cut by the top border, has the tape's floor footprint.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "speedy/controller/vision/landmark_detector.hpp"
#include "speedy/controller/vision/vision_evaluation.hpp"

namespace speedy::controller::vision {
namespace {

struct RenderedCase {
  std::string file;
  ImageTruth truth;
  nlohmann::json lighting;
};

std::vector<RenderedCase> loadCases() {
  const std::string dir = std::string(SPEEDY_TEST_DATA_DIR) + "/vision/rendered";
  std::ifstream labels(dir + "/labels.jsonl");
  std::vector<RenderedCase> cases;
  std::string line;
  while (std::getline(labels, line)) {
    const nlohmann::json json = nlohmann::json::parse(line);
    RenderedCase c;
    c.file = dir + "/" + json.at("file").get<std::string>();
    const auto& truth = json.at("truth");
    c.truth.green.x = truth.at("green").at("x");
    c.truth.green.y = truth.at("green").at("y");
    c.truth.green_visible_fraction = truth.at("green").at("visible_fraction");
    c.truth.yellow.x = truth.at("yellow").at("x");
    c.truth.yellow.y = truth.at("yellow").at("y");
    c.truth.yellow_pixels = truth.at("yellow").at("pixels");
    c.truth.distractor_pixels = truth.at("distractor_pixels");
    c.lighting = json.at("lighting");
    cases.push_back(c);
  }
  return cases;
}

TEST(LandmarkDetectorRendered, EveryFrameMatchesTheRenderersTruth) {
  const std::vector<RenderedCase> cases = loadCases();
  ASSERT_GE(cases.size(), 10u);
  // The frames show the map's tape colours exactly; told so, the detector's hue test rejects the
  // green box of nearly the tape's hue at the top border (with the default hue uncertainty only
  // its floor footprint could, and at the far edge of the view it cannot).
  DetectorParams exact_tapes;
  exact_tapes.tape_hue_uncertainty_deg = 0.0;
  LandmarkDetector detector(exact_tapes);
  for (const RenderedCase& c : cases) {
    const cv::Mat image = cv::imread(c.file, cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << c.file;
    const LandmarkDetection found = detector.detect(image, 0.0);
    const std::string context = c.file + " lighting " + c.lighting.dump();
    if (c.truth.green.seen() && c.truth.green_visible_fraction >= 0.05) {
      ASSERT_TRUE(found.green.seen()) << context;
      EXPECT_LE(std::hypot(found.green.x - c.truth.green.x, found.green.y - c.truth.green.y), 3.0)
          << context;
    } else if (!c.truth.green.seen()) {
      EXPECT_FALSE(found.green.seen())
          << context << " green at " << found.green.x << "," << found.green.y;
    }
    if (c.truth.yellow.seen() && c.truth.yellow_pixels >= 100) {
      ASSERT_TRUE(found.yellow.seen()) << context;
      EXPECT_LE(std::abs(found.yellow.x - c.truth.yellow.x), 2) << context;
      EXPECT_EQ(found.yellow.y, kYellowReportedY);
    } else if (!c.truth.yellow.seen()) {
      EXPECT_FALSE(found.yellow.seen()) << context << " yellow at " << found.yellow.x;
    }
  }
}

TEST(LandmarkDetectorRendered, TheSetCoversTheHardCases) {
  // Guards the test data itself: distractors without landmarks, dim and warm frames.
  int distractor_only = 0, dim = 0, warm = 0, cold = 0, strip = 0;
  for (const RenderedCase& c : loadCases()) {
    if (!c.truth.green.seen() && !c.truth.yellow.seen() && c.truth.distractor_pixels > 10000) {
      ++distractor_only;
    }
    if (c.lighting.at("brightness").get<double>() < 0.5) ++dim;
    if (c.lighting.at("temperature_shift").get<double>() > 0.5) ++warm;
    if (c.lighting.at("temperature_shift").get<double>() < -0.5) ++cold;
    if (c.truth.yellow.seen()) ++strip;
  }
  EXPECT_GE(distractor_only, 2);
  EXPECT_GE(dim, 1);
  EXPECT_GE(warm, 1);
  EXPECT_GE(cold, 1);
  EXPECT_GE(strip, 3);
}

}  // namespace
}  // namespace speedy::controller::vision
