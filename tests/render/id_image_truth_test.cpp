// The ground truth's counts over an object-id image: the vector path that skips pixels showing
// nothing counted gives what the plain pixel-by-pixel count gives, field for field, on id images
// and on BGRA read-backs, and both give the truth counted here directly.

#include "../../render/src/id_image_truth.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "../../render/src/scene_mesh.hpp"
#include "speedy/robot/vision_conventions.hpp"

namespace speedy::render {
namespace {

// Ids in runs (mostly floor, as a frame is), every id 0..7 among them, some runs a single pixel.
cv::Mat randomIds(cv::Size size, cv::RNG& random) {
  cv::Mat ids(size, CV_8UC1);
  std::uint8_t id = static_cast<std::uint8_t>(ObjectId::kFloor);
  int left = 0;
  for (std::size_t i = 0; i < ids.total(); ++i) {
    if (left == 0) {
      id = random.uniform(0, 2) == 0 ? static_cast<std::uint8_t>(ObjectId::kFloor)
                                     : static_cast<std::uint8_t>(random.uniform(0, 8));
      left = random.uniform(0, 3) == 0 ? 1 : random.uniform(1, 80);
    }
    ids.data[i] = id;
    --left;
  }
  return ids;
}

// The truth counted directly, pixel by pixel, as SPEC's conventions define it.
GroundTruth directTruth(const cv::Mat& ids, const cv::Mat& area_mm2, double green_area_mm2) {
  std::int64_t green = 0, green_x = 0, green_y = 0, yellow = 0, yellow_x = 0, distractor = 0;
  double seen_mm2 = 0.0;
  for (int row = 0; row < ids.rows; ++row) {
    for (int col = 0; col < ids.cols; ++col) {
      const auto id = static_cast<ObjectId>(ids.at<std::uint8_t>(row, col));
      if (id == ObjectId::kGreenTape) {
        ++green;
        green_x += col;
        green_y += row;
        seen_mm2 += area_mm2.at<double>(row, col);
      } else if (id == ObjectId::kYellowTape && row >= ids.rows - robot::kBottomBandRows) {
        ++yellow;
        yellow_x += col;
      } else if (id == ObjectId::kDistractor) {
        ++distractor;
      }
    }
  }
  GroundTruth truth;
  if (green > 0) {
    truth.green.x = static_cast<int>(std::lround(static_cast<double>(green_x) / green));
    truth.green.y = static_cast<int>(std::lround(static_cast<double>(green_y) / green));
    truth.green.pixels = static_cast<int>(green);
    truth.green.visible_fraction = std::min(1.0, seen_mm2 / green_area_mm2);
  }
  if (yellow > 0) {
    truth.yellow.x = robot::yellowUnitsFromPixelX(static_cast<double>(yellow_x) / yellow, ids.cols);
    truth.yellow.y = robot::kYellowReportedY;
    truth.yellow.pixels = static_cast<int>(yellow);
  }
  truth.distractor_pixels = static_cast<int>(distractor);
  return truth;
}

void expectSame(const GroundTruth& a, const GroundTruth& b, const std::string& what) {
  EXPECT_EQ(a.green.x, b.green.x) << what;
  EXPECT_EQ(a.green.y, b.green.y) << what;
  EXPECT_EQ(a.green.pixels, b.green.pixels) << what;
  EXPECT_EQ(a.green.visible_fraction, b.green.visible_fraction) << what;
  EXPECT_EQ(a.yellow.x, b.yellow.x) << what;
  EXPECT_EQ(a.yellow.y, b.yellow.y) << what;
  EXPECT_EQ(a.yellow.pixels, b.yellow.pixels) << what;
  EXPECT_EQ(a.distractor_pixels, b.distractor_pixels) << what;
}

TEST(IdImageTruth, VectorPathIsThePlainCountOnIdImagesAndReadBacks) {
  // Widths below, at and above the 8 BGRA pixels and the 32 ids of a vector; heights below and
  // above the bottom band; a frame's size.
  cv::RNG random(21);
  int cases = 0;
  for (const cv::Size size :
       {cv::Size(1, 1), cv::Size(7, 3), cv::Size(8, 25), cv::Size(9, 21), cv::Size(31, 22),
        cv::Size(32, 40), cv::Size(33, 20), cv::Size(65, 24), cv::Size(320, 240)}) {
    for (int draw = 0; draw < 6; ++draw) {
      const cv::Mat ids = randomIds(size, random);
      cv::Mat area_mm2(size, CV_64FC1);
      random.fill(area_mm2, cv::RNG::UNIFORM, 0.0, 100.0);
      // The read-back: the id in byte 2, the other bytes random (counted ids among them).
      cv::Mat bgra(size, CV_8UC4);
      random.fill(bgra, cv::RNG::UNIFORM, 0, 8);
      cv::insertChannel(ids, bgra, 2);
      const double green_area_mm2 = 0.5 * cv::sum(area_mm2)[0] + 1.0;
      const GroundTruth expected = directTruth(ids, area_mm2, green_area_mm2);
      cases += expected.distractor_pixels > 0 && expected.green.pixels > 0;
      for (const bool wide : {true, false}) {
        const std::string what = std::to_string(size.width) + "x" + std::to_string(size.height) +
                                 " draw " + std::to_string(draw) + " wide " + std::to_string(wide);
        expectSame(truthFromIdImage({ids.data, 1, ids.step, size.width, size.height}, area_mm2,
                                    green_area_mm2, wide),
                   expected, what + " ids");
        expectSame(truthFromIdImage({bgra.data + 2, 4, bgra.step, size.width, size.height},
                                    area_mm2, green_area_mm2, wide),
                   expected, what + " bgra");
      }
    }
  }
  EXPECT_GT(cases, 20);  // the images show green and distractors together, as frames do
}

TEST(IdImageTruth, RefusesOtherLayouts) {
  const cv::Mat ids(4, 4, CV_8UC1, cv::Scalar(1));
  const cv::Mat area(4, 4, CV_64FC1, cv::Scalar(1.0));
  EXPECT_THROW(truthFromIdImage({ids.data, 3, ids.step, 4, 4}, area, 1.0), std::invalid_argument);
  EXPECT_THROW(truthFromIdImage({ids.data, 1, ids.step, 4, 4}, cv::Mat(4, 3, CV_64FC1), 1.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace speedy::render
