// LabPlot's picture size: the asked scale for a lab, a bounded picture for a map of the largest
// bounds a map may have; its axes' tick spacing and its colour scale.

#include "speedy/engine/lab_plot.hpp"

#include <gtest/gtest.h>

#include "world/map/map_test_labs.hpp"

namespace speedy::engine {
namespace {

TEST(LabPlot, ALabIsDrawnAtTheAskedScale) {
  LabPlot plot(world::testing::walledRoom(0, 0, 8000, 6000));
  EXPECT_DOUBLE_EQ(plot.scalePxPerMm(), 0.1);
  EXPECT_EQ(plot.image().cols, 800 + LabPlot::kLeftPx + LabPlot::kRightPx);
  EXPECT_EQ(plot.image().rows, 600 + LabPlot::kTopPx + LabPlot::kAxisPx + LabPlot::kLegendPx);
}

TEST(LabPlot, AMapOfTheLargestBoundsIsDrawnSmallerInsteadOfTakingGigabytes) {
  // +-1e6 mm, the limit of a map's numbers: 200000 x 200000 px at 0.1 px/mm (120 GB).
  LabPlot plot(world::testing::walledRoom(-1e6, -1e6, 1e6, 1e6));
  EXPECT_NEAR(plot.scalePxPerMm(), 0.002, 1e-12);
  EXPECT_EQ(plot.image().cols, 4000 + LabPlot::kLeftPx + LabPlot::kRightPx);
  EXPECT_EQ(plot.image().rows, 4000 + LabPlot::kTopPx + LabPlot::kAxisPx + LabPlot::kLegendPx);
}

TEST(LabPlot, TicksAreOneTwoOrFiveTimesAPowerOfTen) {
  EXPECT_DOUBLE_EQ(niceTickStep(8.0), 1.0);
  EXPECT_DOUBLE_EQ(niceTickStep(15.0), 2.0);
  EXPECT_DOUBLE_EQ(niceTickStep(2000.0), 200.0);
  EXPECT_DOUBLE_EQ(niceTickStep(600.0, 20), 50.0);
  EXPECT_DOUBLE_EQ(niceTickStep(0.0), 1.0);
}

TEST(LabPlot, TheColourScaleRunsFromItsLowToItsHighColourUnderTheMap) {
  LabPlot plot(world::testing::walledRoom(0, 0, 8000, 6000));
  plot.drawColorScale("share docked", successColor, {{0.0, "0 %"}, {1.0, "100 %"}});
  // The bar's row: the lower legend row, below the map and the x axis.
  const int row = LabPlot::kTopPx + 600 + LabPlot::kAxisPx + LabPlot::kLegendPx / 2 + 5;
  const cv::Vec3b low = plot.image().at<cv::Vec3b>(row, LabPlot::kLeftPx + 2);
  const cv::Vec3b high = plot.image().at<cv::Vec3b>(row, LabPlot::kLeftPx + 237);
  EXPECT_GT(low[2], 200);  // red (BGR)
  EXPECT_LT(low[1], 40);
  EXPECT_GT(high[1], 180);  // green
  EXPECT_LT(high[2], 40);
}

}  // namespace
}  // namespace speedy::engine
