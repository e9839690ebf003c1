// Scene realism (render/include/speedy/render/scene_realism.hpp): the sampler's determinism and
// independence, the JSON form, and that each factor does what it says in a rendered frame and in
// its ground truth; with every factor off the renderer draws exactly the nominal frame.

#include "speedy/render/scene_realism.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "../../render/src/light_sources.hpp"
#include "../../render/src/scene_mesh.hpp"
#include "render_test_support.hpp"
#include "speedy/render/lab_renderer.hpp"

namespace speedy::render {
namespace {

using testlab::differ;
using testlab::kGreenCenterX;
using testlab::kGreenCenterY;

// The strip runs from the green rectangle's centre to y = 3950 (test_lab.hpp).
constexpr double kStripStartY = kGreenCenterY;
constexpr double kStripLengthMm = 3950.0 - kGreenCenterY;

// A lab with nothing in it but its bounds: bare floor everywhere.
world::LabMap bareLab() {
  world::LabMap map;
  map.source = "bare";
  map.min_pos = {0.0, 0.0};
  map.max_pos = {5000.0, 4000.0};
  return map;
}

cv::Mat renderImage(LabRenderer& renderer, const robot::Pose2D& pose,
                    const Lighting& lighting = {}) {
  return renderer.render(pose, lighting, 0, false).image_bgr;
}

GroundTruth renderTruth(LabRenderer& renderer, const robot::Pose2D& pose) {
  return *renderer.render(pose, Lighting{}, 0, true).truth;
}

double luminance(const cv::Vec3b& bgr) { return (bgr[0] + bgr[1] + bgr[2]) / 3.0; }

// --- The sampler -------------------------------------------------------------------------------

TEST(SceneRealismSampler, TheSameSeedGivesTheSameDrawAndAnotherSeedAnother) {
  const SceneRealismRanges ranges;
  EXPECT_EQ(sampleSceneRealism(ranges, 5), sampleSceneRealism(ranges, 5));
  EXPECT_FALSE(sampleSceneRealism(ranges, 5) == sampleSceneRealism(ranges, 6));
}

TEST(SceneRealismSampler, NoFactorsIsNominalAndAllFactorsIsNot) {
  EXPECT_TRUE(isNominal(sampleSceneRealism({}, 3, kNoSceneRealismFactors)));
  EXPECT_TRUE(sampleSceneRealism({}, 3, kNoSceneRealismFactors) == SceneRealism{});
  EXPECT_FALSE(isNominal(sampleSceneRealism({}, 3)));
  EXPECT_TRUE(isNominal(SceneRealism{}));
}

TEST(SceneRealismSampler, EachFactorAloneDrawsWhatItDrawsAmongAllTheOthers) {
  const SceneRealismRanges ranges;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const SceneRealism all = sampleSceneRealism(ranges, seed);
    for (const SceneRealismFactorName& entry : kSceneRealismFactorNames) {
      const SceneRealism alone = sampleSceneRealism(ranges, seed, factorBit(entry.factor));
      EXPECT_FALSE(isNominal(alone)) << entry.name;
      // The factor's own fields are those of the all-factors draw: put them into a nominal
      // realism and compare with the lone draw.
      SceneRealism expected;
      switch (entry.factor) {
        case SceneRealismFactor::kFloorTexture:
          expected.floor_texture = all.floor_texture;
          expected.floor_contrast = all.floor_contrast;
          expected.tile_size_mm = all.tile_size_mm;
          expected.grout_width_mm = all.grout_width_mm;
          expected.grout_darkness = all.grout_darkness;
          expected.floor_seed = all.floor_seed;
          break;
        case SceneRealismFactor::kFloorGloss:
          expected.floor_gloss = all.floor_gloss;
          expected.floor_shininess = all.floor_shininess;
          break;
        case SceneRealismFactor::kTapeColor:
          expected.green_color = all.green_color;
          expected.yellow_color = all.yellow_color;
          break;
        case SceneRealismFactor::kTapeScuffs:
          expected.scuff_count = all.scuff_count;
          expected.scuff_size_mm = all.scuff_size_mm;
          expected.scuff_strength = all.scuff_strength;
          expected.wear_seed = all.wear_seed;
          break;
        case SceneRealismFactor::kTornCorner:
          expected.torn_corner_mm = all.torn_corner_mm;
          expected.torn_corner_index = all.torn_corner_index;
          break;
        case SceneRealismFactor::kStripGap:
          expected.strip_gap_mm = all.strip_gap_mm;
          expected.strip_gap_position = all.strip_gap_position;
          break;
        case SceneRealismFactor::kTapeWidth:
          expected.tape_width_scale = all.tape_width_scale;
          break;
        case SceneRealismFactor::kGreenRotation:
          expected.green_rotation_deg = all.green_rotation_deg;
          break;
        case SceneRealismFactor::kFurnitureShadows:
          expected.furniture_shadow_darkness = all.furniture_shadow_darkness;
          break;
        case SceneRealismFactor::kRobotShadow:
          expected.robot_shadow_darkness = all.robot_shadow_darkness;
          break;
        case SceneRealismFactor::kLampPosition:
          expected.lamp_aim_along_mm = all.lamp_aim_along_mm;
          expected.lamp_aim_across_mm = all.lamp_aim_across_mm;
          expected.lamp_height_offset_mm = all.lamp_height_offset_mm;
          break;
        case SceneRealismFactor::kLampPower:
          expected.lamp_power_scale = all.lamp_power_scale;
          break;
      }
      EXPECT_TRUE(alone == expected) << entry.name << " seed " << seed;
    }
  }
}

TEST(SceneRealismSampler, DrawsStayWithinTheirRanges) {
  const SceneRealismRanges ranges;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const SceneRealism r = sampleSceneRealism(ranges, seed);
    EXPECT_NE(r.floor_texture, FloorTexture::kFlat);
    EXPECT_GE(r.floor_contrast, ranges.floor_contrast_min);
    EXPECT_LE(r.floor_contrast, ranges.floor_contrast_max);
    EXPECT_GE(r.tile_size_mm, ranges.tile_size_min_mm);
    EXPECT_LE(r.tile_size_mm, ranges.tile_size_max_mm);
    EXPECT_LE(std::abs(r.tape_width_scale - 1.0), ranges.tape_width_error_max);
    EXPECT_LE(std::abs(r.green_rotation_deg), ranges.green_rotation_max_deg);
    EXPECT_GE(r.scuff_count, ranges.scuff_count_min);
    EXPECT_LE(r.scuff_count, ranges.scuff_count_max);
    EXPECT_GE(r.strip_gap_position, ranges.strip_gap_position_min);
    EXPECT_LE(r.strip_gap_position, ranges.strip_gap_position_max);
    EXPECT_GE(r.robot_shadow_darkness, ranges.robot_shadow_darkness_min);
    EXPECT_LE(r.robot_shadow_darkness, ranges.robot_shadow_darkness_max);
    EXPECT_LE(std::abs(r.lamp_aim_along_mm), ranges.lamp_aim_offset_max_mm);
    EXPECT_LE(std::abs(r.lamp_aim_across_mm), ranges.lamp_aim_offset_max_mm);
    EXPECT_LE(std::abs(r.lamp_height_offset_mm), ranges.lamp_height_offset_max_mm);
    EXPECT_GE(r.lamp_power_scale, ranges.lamp_power_scale_min);
    EXPECT_LE(r.lamp_power_scale, ranges.lamp_power_scale_max);
    EXPECT_NO_THROW(validate(r));
  }
}

// HSV of an 8-bit colour: hue in degrees, saturation and value 0..1.
std::array<double, 3> hsv(world::RgbColor color) {
  const double r = color.r / 255.0, g = color.g / 255.0, b = color.b / 255.0;
  const double high = std::max({r, g, b}), low = std::min({r, g, b});
  const double chroma = high - low;
  double hue = 0.0;
  if (chroma > 0.0) {
    if (high == r) {
      hue = 60.0 * std::fmod((g - b) / chroma + 6.0, 6.0);
    } else if (high == g) {
      hue = 60.0 * ((b - r) / chroma + 2.0);
    } else {
      hue = 60.0 * ((r - g) / chroma + 4.0);
    }
  }
  return {hue, high > 0.0 ? chroma / high : 0.0, high};
}

TEST(SceneRealismSampler, TapeColoursStayWithinTheirFamily) {
  const SceneRealismRanges ranges;
  const world::LabMap map = testlab::testLab();
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const SceneRealism r =
        sampleSceneRealism(ranges, seed, factorBit(SceneRealismFactor::kTapeColor));
    for (const auto& [base, shift] : {std::pair{map.green->color, r.green_color},
                                      std::pair{map.yellow->color, r.yellow_color}}) {
      const auto before = hsv(base);
      const auto after = hsv(shiftedColor(base, shift));
      double hue_change = std::fmod(after[0] - before[0] + 540.0, 360.0) - 180.0;
      // 8-bit rounding moves the hue by up to about a degree for these saturated colours.
      EXPECT_LE(std::abs(hue_change), ranges.tape_hue_shift_max_deg + 1.0) << seed;
      EXPECT_GE(after[1], before[1] * ranges.tape_saturation_scale_min - 0.01) << seed;
      EXPECT_LE(after[1], std::min(1.0, before[1] * ranges.tape_saturation_scale_max) + 0.01)
          << seed;
      EXPECT_GE(after[2], before[2] * ranges.tape_value_scale_min - 0.01) << seed;
      EXPECT_LE(after[2], std::min(1.0, before[2] * ranges.tape_value_scale_max) + 0.01) << seed;
    }
  }
}

TEST(SceneRealismSampler, ABadRangeIsRefusedByName) {
  SceneRealismRanges ranges;
  ranges.tile_size_min_mm = 700.0;  // above its max
  try {
    sampleSceneRealism(ranges, 1);
    FAIL() << "a reversed range was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("tile_size"), std::string::npos) << error.what();
  }
  SceneRealism realism;
  realism.tape_width_scale = 3.0;
  EXPECT_THROW(validate(realism), std::invalid_argument);
  EXPECT_THROW(LabRenderer(bareLab(), {}, realism), std::invalid_argument);
}

// --- JSON --------------------------------------------------------------------------------------

TEST(SceneRealismJson, RoundTripsEveryField) {
  const SceneRealism realism = sampleSceneRealism({}, 11);
  const nlohmann::json json = toJson(realism);
  EXPECT_EQ(json.at("floor_texture").get<std::string>(), floorTextureName(realism.floor_texture));
  EXPECT_TRUE(sceneRealismFromJson(json) == realism);
  EXPECT_TRUE(sceneRealismFromJson(nlohmann::json::object()) == SceneRealism{});
}

TEST(SceneRealismJson, RefusesUnknownKeysWrongTypesAndBadValuesByName) {
  const auto message = [](const nlohmann::json& json) {
    try {
      sceneRealismFromJson(json);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message({{"floor_glos", 0.1}}).find("floor_glos"), std::string::npos);
  EXPECT_NE(message({{"floor_gloss", "high"}}).find("floor_gloss"), std::string::npos);
  EXPECT_NE(message({{"floor_texture", "carpet"}}).find("floor_texture"), std::string::npos);
  EXPECT_NE(message({{"scuff_count", 1.5}}).find("scuff_count"), std::string::npos);
  EXPECT_NE(message({{"green_color", {{"hue", 1.0}}}}).find("green_color.hue"), std::string::npos);
  EXPECT_NE(message({{"strip_gap_position", 1.5}}).find("strip_gap_position"), std::string::npos);
  EXPECT_NE(message({{"floor_seed", -1}}).find("floor_seed"), std::string::npos);
}

// --- Rendering ---------------------------------------------------------------------------------

TEST(SceneRealismRender, AllOffIsBitIdenticalToTheNominalRender) {
  LabRenderer plain(testlab::testLab());
  LabRenderer off(testlab::testLab(), {}, SceneRealism{});
  // A factor drawn at nothing: the sampler's output with no factors.
  LabRenderer none(testlab::testLab(), {}, sampleSceneRealism({}, 9, kNoSceneRealismFactors));
  const Lighting lamp_and_shadows =
      parseLighting("spot_intensity=0.5,shadow_count=5,shadow_darkness=0.6,seed=4");
  for (const robot::Pose2D& pose :
       {robot::Pose2D{kGreenCenterX, kGreenCenterY - 1000.0, 90.0},
        robot::Pose2D{kGreenCenterX, 2700.0, 90.0}, robot::Pose2D{3000.0, 2380.0, 10.0}}) {
    for (const Lighting& lighting : {Lighting{}, lamp_and_shadows}) {
      const RenderOutput expected = plain.render(pose, lighting, 0, true);
      for (LabRenderer* renderer : {&off, &none}) {
        const RenderOutput actual = renderer->render(pose, lighting, 0, true);
        EXPECT_FALSE(differ(expected.image_bgr, actual.image_bgr));
        EXPECT_EQ(toJson(*expected.truth), toJson(*actual.truth));
      }
    }
  }
}

TEST(SceneRealismRender, TheSameDrawRendersTheSameImage) {
  const SceneRealism realism = sampleSceneRealism({}, 21);
  LabRenderer a(testlab::testLab(), {}, realism);
  LabRenderer b(testlab::testLab(), {}, realism);
  LabRenderer other(testlab::testLab(), {}, sampleSceneRealism({}, 22));
  const Lighting lamp = parseLighting("spot_intensity=0.6");
  const robot::Pose2D pose{kGreenCenterX, kGreenCenterY - 900.0, 90.0};
  EXPECT_FALSE(differ(renderImage(a, pose, lamp), renderImage(b, pose, lamp)));
  EXPECT_TRUE(differ(renderImage(a, pose, lamp), renderImage(other, pose, lamp)));
}

TEST(SceneRealismRender, TilesShowDarkerGroutLinesWhereTheTileEdgesLie) {
  SceneRealism tiles;
  tiles.floor_texture = FloorTexture::kTiles;
  tiles.floor_contrast = 0.0;  // grout only
  tiles.tile_size_mm = 300.0;
  tiles.grout_width_mm = 6.0;
  tiles.grout_darkness = 0.5;
  LabRenderer renderer(bareLab(), {}, tiles);
  LabRenderer plain(bareLab());
  const robot::Pose2D pose{1130.0, 1070.0, 20.0};
  const cv::Mat image = renderImage(renderer, pose);
  const cv::Mat bare = renderImage(plain, pose);
  cv::Scalar mean, deviation;
  cv::meanStdDev(bare, mean, deviation);
  EXPECT_EQ(deviation[0] + deviation[1] + deviation[2], 0.0) << "the nominal floor is flat";
  // Each pixel of the nearer half of the frame (where a pixel covers a few mm): on a grout line
  // or well inside a tile, by where its floor point lies.
  const double heading = pose.heading_deg * std::numbers::pi / 180.0;
  double on_sum = 0.0, off_sum = 0.0;
  int on_count = 0, off_count = 0;
  for (int v = image.rows / 2; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const auto floor = renderer.camera().floorPointAt({u, v});
      ASSERT_TRUE(floor.has_value());
      const double x = pose.x_mm + std::cos(heading) * floor->x() - std::sin(heading) * floor->y();
      const double y = pose.y_mm + std::sin(heading) * floor->x() + std::cos(heading) * floor->y();
      const auto to_edge = [](double c) { return std::abs(c - 300.0 * std::round(c / 300.0)); };
      const double edge_mm = std::min(to_edge(x), to_edge(y));
      if (edge_mm < 1.0) {
        on_sum += luminance(image.at<cv::Vec3b>(v, u));
        ++on_count;
      } else if (edge_mm > 15.0) {
        off_sum += luminance(image.at<cv::Vec3b>(v, u));
        ++off_count;
      }
    }
  }
  ASSERT_GT(on_count, 100);
  ASSERT_GT(off_count, 1000);
  const double floor_level = luminance(bare.at<cv::Vec3b>(0, 0));
  // Inside the tiles: the floor's own colour; on the grout: clearly darker.
  EXPECT_NEAR(off_sum / off_count, floor_level, 1.0);
  EXPECT_LT(on_sum / on_count, floor_level - 20.0);
}

TEST(SceneRealismRender, EachTextureVariesTheFloorAroundItsColour) {
  LabRenderer plain(bareLab());
  const robot::Pose2D pose{2000.0, 1500.0, 45.0};
  const double floor_level = luminance(renderImage(plain, pose).at<cv::Vec3b>(0, 0));
  for (const FloorTexture texture :
       {FloorTexture::kLinoleum, FloorTexture::kTiles, FloorTexture::kConcrete}) {
    SceneRealism realism;
    realism.floor_texture = texture;
    realism.floor_contrast = 0.08;
    realism.floor_seed = 3;
    LabRenderer renderer(bareLab(), {}, realism);
    const cv::Mat image = renderImage(renderer, pose);
    cv::Scalar mean, deviation;
    cv::meanStdDev(image, mean, deviation);
    EXPECT_GT(deviation[1], 1.0) << floorTextureName(texture);
    EXPECT_NEAR(mean[1], floor_level, 0.1 * floor_level) << floorTextureName(texture);
  }
}

TEST(SceneRealismRender, GlossShowsTheLampsHighlightAndNothingWithoutTheLamp) {
  SceneRealism glossy;
  glossy.floor_gloss = 0.5;
  glossy.floor_shininess = 30.0;
  LabRenderer renderer(testlab::testLab(), {}, glossy);
  LabRenderer plain(testlab::testLab());
  // Facing the station and its lamp, 2 m before the contacts.
  const robot::Pose2D pose{kGreenCenterX + 300.0, 1850.0, 90.0};
  const Lighting lamp = parseLighting("spot_intensity=0.6");
  EXPECT_FALSE(differ(renderImage(renderer, pose), renderImage(plain, pose)));
  cv::Mat brighter;
  cv::subtract(renderImage(renderer, pose, lamp), renderImage(plain, pose, lamp), brighter);
  double peak = 0.0;
  cv::minMaxLoc(brighter.reshape(1), nullptr, &peak);
  EXPECT_GT(peak, 40.0);
  cv::Mat darker;
  cv::subtract(renderImage(plain, pose, lamp), renderImage(renderer, pose, lamp), darker);
  EXPECT_LE(cv::norm(darker, cv::NORM_INF), 1.0);
}

// The bottom band's floor span along the view's centre column, as distances ahead of the robot.
std::pair<double, double> bottomBandSpanMm(const robot::CameraModel& camera) {
  const int rows = camera.intrinsics().height_px;
  const double centre = (camera.intrinsics().width_px - 1) / 2.0;
  const double near_mm = camera.floorPointAt({centre, rows - 0.5})->x();
  const double far_mm = camera.floorPointAt({centre, rows - robot::kBottomBandRows - 0.5})->x();
  return {near_mm, far_mm};
}

TEST(SceneRealismRender, AGapInTheStripIsFloorInTheImageAndInTheTruth) {
  const robot::Pose2D pose{kGreenCenterX, 2800.0, 90.0};
  LabRenderer plain(testlab::testLab());
  const auto [near_mm, far_mm] = bottomBandSpanMm(plain.camera());
  SceneRealism gap;
  gap.strip_gap_mm = far_mm - near_mm + 40.0;
  gap.strip_gap_position = (pose.y_mm + (near_mm + far_mm) / 2.0 - kStripStartY) / kStripLengthMm;
  LabRenderer renderer(testlab::testLab(), {}, gap);
  EXPECT_GT(renderTruth(plain, pose).yellow.pixels, 100);
  const GroundTruth truth = renderTruth(renderer, pose);
  EXPECT_EQ(truth.yellow.pixels, 0);
  EXPECT_FALSE(truth.yellowSeen());
  // The image's bottom band shows the floor's colour where the strip was.
  const cv::Mat image = renderImage(renderer, pose);
  const cv::Mat band = image.rowRange(image.rows - robot::kBottomBandRows, image.rows);
  EXPECT_EQ(cv::countNonZero(testlab::colorMask(band, testlab::testLab().yellow->color)), 0);
}

TEST(SceneRealismRender, TheStripsWidthInTheTruthsBottomBandScalesWithTheTape) {
  const robot::Pose2D pose{kGreenCenterX, 2800.0, 90.0};
  LabRenderer plain(testlab::testLab());
  const double nominal = renderTruth(plain, pose).yellow.pixels;
  ASSERT_GT(nominal, 100);
  for (const double scale : {0.9, 1.1}) {
    SceneRealism realism;
    realism.tape_width_scale = scale;
    LabRenderer renderer(testlab::testLab(), {}, realism);
    const GroundTruth truth = renderTruth(renderer, pose);
    EXPECT_NEAR(truth.yellow.pixels / nominal, scale, 0.03) << scale;
    EXPECT_EQ(truth.yellow.x, renderTruth(plain, pose).yellow.x) << "still centred";
  }
}

TEST(SceneRealismRender, ATornCornerIsMissingFromTheImageAndTheTruth) {
  const robot::Pose2D pose{kGreenCenterX, kGreenCenterY - 900.0, 90.0};
  LabRenderer plain(testlab::testLab());
  SceneRealism torn;
  torn.torn_corner_mm = 80.0;
  torn.torn_corner_index = 0;
  LabRenderer renderer(testlab::testLab(), {}, torn);
  const GroundTruth nominal = renderTruth(plain, pose);
  const GroundTruth truth = renderTruth(renderer, pose);
  // 80 x 80 / 2 mm^2 of 420 x 180: 4.2 % of the tape (more of its pixels: the corner is near).
  const double lost = 1.0 - static_cast<double>(truth.green.pixels) / nominal.green.pixels;
  EXPECT_GT(lost, 0.03);
  EXPECT_LT(lost, 0.08);
  // The tape still all in view: its visible share counts the tape there is.
  EXPECT_NEAR(truth.green.visible_fraction, nominal.green.visible_fraction, 0.01);
  // Corner 0 is the rectangle's (-x, -y) corner, the lower left in the image: the centroid moves
  // right and up.
  EXPECT_GT(truth.green.x, nominal.green.x);
  EXPECT_LE(truth.green.y, nominal.green.y);
  const world::RgbColor green = testlab::testLab().green->color;
  EXPECT_EQ(cv::countNonZero(testlab::colorMask(renderImage(renderer, pose), green)),
            truth.green.pixels);
}

TEST(SceneRealismRender, ATurnedRectangleTiltsInTheImage) {
  const robot::Pose2D pose{kGreenCenterX, kGreenCenterY - 900.0, 90.0};
  const world::RgbColor green = testlab::testLab().green->color;
  // The mean row of the green pixels in the left and the right third of its columns.
  const auto slope = [&](double rotation_deg) {
    SceneRealism realism;
    realism.green_rotation_deg = rotation_deg;
    LabRenderer renderer(testlab::testLab(), {}, realism);
    const cv::Mat mask = testlab::colorMask(renderImage(renderer, pose), green);
    const cv::Rect box = cv::boundingRect(mask);
    const auto mean_row = [&mask](cv::Rect part) {
      cv::Moments m = cv::moments(mask(part), true);
      return part.y + m.m01 / m.m00;
    };
    const int third = box.width / 3;
    return mean_row({box.x + 2 * third, box.y, third, box.height}) -
           mean_row({box.x, box.y, third, box.height});
  };
  EXPECT_NEAR(slope(0.0), 0.0, 0.5);
  // Counter-clockwise seen from above: the right end moves away, up the image.
  EXPECT_LT(slope(3.0), -2.0);
  EXPECT_GT(slope(-3.0), 2.0);
}

TEST(SceneRealismRender, TheTapeShowsItsShiftedColour) {
  SceneRealism realism;
  realism.green_color = {6.0, 0.85, 0.9};
  realism.yellow_color = {-5.0, 1.05, 0.95};
  LabRenderer renderer(testlab::testLab(), {}, realism);
  const world::LabMap map = testlab::testLab();
  const robot::Pose2D pose{kGreenCenterX, kGreenCenterY - 700.0, 90.0};
  const cv::Mat image = renderImage(renderer, pose);
  const GroundTruth truth = renderTruth(renderer, pose);
  const world::RgbColor green = shiftedColor(map.green->color, realism.green_color);
  EXPECT_EQ(cv::countNonZero(testlab::colorMask(image, green, 0)), truth.green.pixels);
  EXPECT_EQ(cv::countNonZero(testlab::colorMask(image, map.green->color, 1)), 0);
  const world::RgbColor yellow = shiftedColor(map.yellow->color, realism.yellow_color);
  EXPECT_GT(cv::countNonZero(testlab::colorMask(image, yellow, 0)), 100);
  EXPECT_EQ(cv::countNonZero(testlab::colorMask(image, map.yellow->color, 1)), 0);
}

TEST(SceneRealismRender, ScuffsDarkenPartsOfTheTapeWhichTheTruthStillCountsAsTape) {
  const robot::Pose2D pose{kGreenCenterX, kGreenCenterY - 700.0, 90.0};
  SceneRealism scuffed;
  scuffed.scuff_count = 12;
  scuffed.scuff_size_mm = 40.0;
  scuffed.scuff_strength = 0.6;
  scuffed.wear_seed = 5;
  LabRenderer renderer(testlab::testLab(), {}, scuffed);
  LabRenderer plain(testlab::testLab());
  const world::RgbColor green = testlab::testLab().green->color;
  const GroundTruth nominal = renderTruth(plain, pose);
  const GroundTruth truth = renderTruth(renderer, pose);
  EXPECT_EQ(truth.green.pixels, nominal.green.pixels);
  const int clean = cv::countNonZero(testlab::colorMask(renderImage(renderer, pose), green));
  EXPECT_LT(clean, nominal.green.pixels * 0.95);
  EXPECT_GT(clean, nominal.green.pixels * 0.5);
}

// The floor pixels of `image` darker than the same pixels of `reference`, and brighter.
std::pair<int, int> darkerAndBrighter(const cv::Mat& image, const cv::Mat& reference) {
  cv::Mat darker, brighter;
  cv::subtract(reference, image, darker);
  cv::subtract(image, reference, brighter);
  cv::Mat darker_gray, brighter_gray;
  cv::cvtColor(darker, darker_gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(brighter, brighter_gray, cv::COLOR_BGR2GRAY);
  return {cv::countNonZero(darker_gray > 10), cv::countNonZero(brighter_gray > 1)};
}

TEST(SceneRealismRender, FurnitureCastsShadowsOnTheFloorAwayFromTheRoomLight) {
  // The cabinet (4500, 1000), 1200 mm high: its shadow falls towards +x, +y.
  const robot::Pose2D pose{4200.0, 400.0, 70.0};
  SceneRealism shadows;
  shadows.furniture_shadow_darkness = 0.4;
  LabRenderer renderer(testlab::testLab(), {}, shadows);
  LabRenderer plain(testlab::testLab());
  const auto [darker, brighter] =
      darkerAndBrighter(renderImage(renderer, pose), renderImage(plain, pose));
  EXPECT_GT(darker, 500);
  EXPECT_EQ(brighter, 0);
  // Far from any furniture the floor is untouched.
  const robot::Pose2D open_floor{2500.0, 1200.0, 90.0};
  EXPECT_FALSE(differ(renderImage(renderer, open_floor), renderImage(plain, open_floor)));
}

TEST(SceneRealismRender, TheRobotsShadowFromTheLampFallsAheadWhenItFacesAwayFromIt) {
  SceneRealism shadow;
  shadow.robot_shadow_darkness = 0.4;
  LabRenderer renderer(testlab::testLab(), {}, shadow);
  LabRenderer plain(testlab::testLab());
  const Lighting lamp = parseLighting("spot_intensity=0.6");
  // The lamp stands behind the station (y about 4100, 1.2 m up); the robot faces away from it.
  const robot::Pose2D away{kGreenCenterX + 600.0, 2000.0, -90.0};
  const cv::Mat image = renderImage(renderer, away, lamp);
  const cv::Mat reference = renderImage(plain, away, lamp);
  const auto [darker, brighter] = darkerAndBrighter(image, reference);
  EXPECT_GT(darker, 2000);
  EXPECT_EQ(brighter, 0);
  // The shadow is below the robot: the bottom row darker than the top.
  EXPECT_LT(luminance(image.at<cv::Vec3b>(image.rows - 1, image.cols / 2)),
            luminance(reference.at<cv::Vec3b>(image.rows - 1, image.cols / 2)) - 10.0);
  EXPECT_EQ(image.at<cv::Vec3b>(0, image.cols / 2), reference.at<cv::Vec3b>(0, image.cols / 2));
  // Facing the lamp, the shadow falls behind the robot, out of view.
  const robot::Pose2D facing{kGreenCenterX + 600.0, 2000.0, 90.0};
  EXPECT_FALSE(differ(renderImage(renderer, facing, lamp), renderImage(plain, facing, lamp)));
}

// --- The lamp's position and power -------------------------------------------------------------

TEST(SceneRealismLamp, TheNominalLampIsTheLampOfTheLightingAlone) {
  const world::LabMap map = testlab::testLab();
  const Lighting lighting = parseLighting("spot_intensity=0.6,spot_cone_deg=30");
  const SpotLamp alone = spotLamp(map, lighting);
  const SpotLamp nominal = spotLamp(map, lighting, SceneRealism{});
  EXPECT_EQ(alone.position_mm, nominal.position_mm);
  EXPECT_EQ(alone.direction, nominal.direction);
  EXPECT_EQ(alone.scale, nominal.scale);
}

TEST(SceneRealismLamp, TheLampAimsWhereItIsMovedAndItsPowerScalesItsLight) {
  const world::LabMap map = testlab::testLab();
  const Lighting lighting = parseLighting("spot_intensity=0.6,spot_cone_deg=30");
  const SpotLamp nominal = spotLamp(map, lighting);
  SceneRealism moved;
  moved.lamp_aim_along_mm = 250.0;
  moved.lamp_aim_across_mm = -150.0;
  moved.lamp_height_offset_mm = 200.0;
  const SpotLamp lamp = spotLamp(map, lighting, moved);
  EXPECT_DOUBLE_EQ(lamp.position_mm[2], nominal.position_mm[2] + 200.0);
  // The test lab's station faces +y (the robot docks heading 90 deg): "along", out from the
  // station, is -y; "across", to the left of a robot driving in, is -x.
  const double nominal_aim_x =
      nominal.position_mm[0] - nominal.direction[0] / nominal.direction[2] * nominal.position_mm[2];
  const double nominal_aim_y =
      nominal.position_mm[1] - nominal.direction[1] / nominal.direction[2] * nominal.position_mm[2];
  const double aim_x =
      lamp.position_mm[0] - lamp.direction[0] / lamp.direction[2] * lamp.position_mm[2];
  const double aim_y =
      lamp.position_mm[1] - lamp.direction[1] / lamp.direction[2] * lamp.position_mm[2];
  EXPECT_NEAR(aim_x, nominal_aim_x + 150.0, 1e-6);
  EXPECT_NEAR(aim_y, nominal_aim_y - 250.0, 1e-6);
  // The same lamp higher and farther: weaker at its own aim point than the nominal lamp at its.
  EXPECT_LT(spotLight(lamp, {aim_x, aim_y})[0],
            spotLight(nominal, {nominal_aim_x, nominal_aim_y})[0]);
  EXPECT_NEAR(spotLight(nominal, {nominal_aim_x, nominal_aim_y})[0], 0.6, 1e-9);
  // Power: every point's light scaled.
  SceneRealism strong;
  strong.lamp_power_scale = 1.3;
  const SpotLamp brighter = spotLamp(map, lighting, strong);
  for (const world::Point2 point : {world::Point2{nominal_aim_x, nominal_aim_y},
                                    world::Point2{nominal_aim_x + 300.0, nominal_aim_y - 200.0}}) {
    EXPECT_NEAR(spotLight(brighter, point)[1], 1.3 * spotLight(nominal, point)[1], 1e-12);
  }
}

TEST(SceneRealismRender, TheLampsPositionAndPowerChangeItsPoolAndNothingWithoutTheLamp) {
  SceneRealism moved;
  moved.lamp_aim_along_mm = 300.0;
  moved.lamp_aim_across_mm = 300.0;
  SceneRealism strong;
  strong.lamp_power_scale = 1.4;
  LabRenderer moved_renderer(testlab::testLab(), {}, moved);
  LabRenderer strong_renderer(testlab::testLab(), {}, strong);
  LabRenderer plain(testlab::testLab());
  // Facing the station and its lamp, 2 m before the contacts: the pool is in view.
  const robot::Pose2D pose{kGreenCenterX + 300.0, 1850.0, 90.0};
  const Lighting lamp = parseLighting("spot_intensity=0.4");
  EXPECT_FALSE(differ(renderImage(moved_renderer, pose), renderImage(plain, pose)));
  EXPECT_FALSE(differ(renderImage(strong_renderer, pose), renderImage(plain, pose)));
  const cv::Mat reference = renderImage(plain, pose, lamp);
  EXPECT_TRUE(differ(renderImage(moved_renderer, pose, lamp), reference));
  const auto [darker, brighter] =
      darkerAndBrighter(renderImage(strong_renderer, pose, lamp), reference);
  EXPECT_GT(brighter, 2000);
  EXPECT_EQ(darker, 0);
}

// --- Re-using one renderer ----------------------------------------------------------------------

TEST(LabRendererReuse, ASceneOrCameraSetOnARendererRendersAsANewRendererWould) {
  const world::LabMap map = testlab::testLab();
  robot::CameraParams tilted;
  tilted.mount.tilt_down_deg += 2.5;
  tilted.mount.height_mm -= 12.0;
  tilted.distortion.k1 = -0.2;
  robot::CameraParams small;
  small.intrinsics.width_px = 160;
  small.intrinsics.height_px = 120;
  small.intrinsics.fx_px /= 2.0;
  small.intrinsics.fy_px /= 2.0;
  small.intrinsics.cx_px = (160 - 1) / 2.0;
  small.intrinsics.cy_px = (120 - 1) / 2.0;
  const std::vector<robot::CameraModel> cameras = {robot::CameraModel{}, robot::CameraModel(tilted),
                                                   robot::CameraModel(small), robot::CameraModel{}};
  const std::vector<SceneRealism> scenes = {sampleSceneRealism({}, 11), SceneRealism{},
                                            sampleSceneRealism({}, 12),
                                            sampleSceneRealism({}, 13, kAllSceneRealismFactors)};
  const std::vector<Lighting> lightings = {
      Lighting{}, parseLighting("spot_intensity=0.6,shadow_count=3,noise_sigma=4,seed=2"),
      parseLighting("spot_intensity=0.3,spot_cone_deg=40,blur_sigma_px=1")};
  const std::vector<robot::Pose2D> poses = {{kGreenCenterX + 300.0, 1850.0, 90.0},
                                            {kGreenCenterX, kGreenCenterY - 700.0, 88.0},
                                            {kGreenCenterX + 600.0, 2000.0, -90.0}};
  LabRenderer reused(map);
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    reused.setScene(scenes[k]);
    reused.setCamera(cameras[k]);
    LabRenderer fresh(map, cameras[k], scenes[k]);
    EXPECT_TRUE(reused.sceneRealism() == scenes[k]);
    // The previous scene's last lighting first: what the renderer built for the lighting alone
    // must not outlive the scene.
    for (const Lighting& lighting : {lightings[1], lightings[0], lightings[2], lightings[1]}) {
      for (const robot::Pose2D& pose : poses) {
        const RenderOutput a = reused.render(pose, lighting, 3, true);
        const RenderOutput b = fresh.render(pose, lighting, 3, true);
        EXPECT_FALSE(differ(a.image_bgr, b.image_bgr)) << "scene " << k;
        EXPECT_EQ(a.truth->green.pixels, b.truth->green.pixels) << "scene " << k;
        EXPECT_EQ(a.truth->green.visible_fraction, b.truth->green.visible_fraction);
        EXPECT_EQ(a.truth->yellow.pixels, b.truth->yellow.pixels) << "scene " << k;
      }
    }
  }
  SceneRealism bad;
  bad.lamp_power_scale = 5.0;
  EXPECT_THROW(reused.setScene(bad), std::invalid_argument);
}

}  // namespace
}  // namespace speedy::render
