#include "speedy/render/camera_realism.hpp"

#include <set>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace speedy::render {
namespace {

TEST(CameraRealism, NoFactorsDrawsNothing) {
  EXPECT_TRUE(isNominal(CameraRealism{}));
  EXPECT_TRUE(isNominal(sampleCameraRealism({}, 5, kNoCameraRealismFactors)));
  EXPECT_FALSE(isNominal(sampleCameraRealism({}, 5)));
}

TEST(CameraRealism, TheSameSeedGivesTheSameDrawAndAnotherSeedAnother) {
  const nlohmann::json first = toJson(sampleCameraRealism({}, 11));
  EXPECT_EQ(first, toJson(sampleCameraRealism({}, 11)));
  EXPECT_NE(first, toJson(sampleCameraRealism({}, 12)));
}

TEST(CameraRealism, EachFactorDrawsTheSameAloneAsWithTheOthers) {
  const nlohmann::json all = toJson(sampleCameraRealism({}, 3));
  const nlohmann::json nominal = toJson(CameraRealism{});
  std::set<std::string> changed_by_some_factor;
  for (const CameraRealismFactorName& entry : kCameraRealismFactorNames) {
    const nlohmann::json alone = toJson(sampleCameraRealism({}, 3, factorBit(entry.factor)));
    int changed = 0;
    for (const auto& [key, value] : alone.items()) {
      if (value == nominal[key]) continue;
      ++changed;
      EXPECT_EQ(value, all[key]) << entry.name << " changes " << key;
      changed_by_some_factor.insert(key);
    }
    EXPECT_GE(changed, 1) << entry.name << " draws nothing";
  }
  // Each field belongs to some factor.
  for (const auto& [key, value] : nominal.items()) {
    EXPECT_TRUE(changed_by_some_factor.count(key)) << key << " is drawn by no factor";
  }
}

TEST(CameraRealism, DrawsStayWithinTheirRanges) {
  const CameraRealismRanges ranges;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    const CameraRealism realism = sampleCameraRealism(ranges, seed);
    EXPECT_LE(std::abs(realism.tilt_error_deg), 3.0);
    EXPECT_LE(std::abs(realism.height_error_mm), 15.0);
    EXPECT_LE(std::abs(realism.yaw_error_deg), 2.0);
    EXPECT_LE(std::abs(realism.roll_error_deg), 1.5);
    EXPECT_LE(std::abs(realism.lateral_error_mm), 10.0);
    EXPECT_GE(realism.distortion_k1, -0.3);
    EXPECT_LE(realism.distortion_k1, 0.0);
    EXPECT_LE(std::abs(realism.focal_length_error), 0.05);
    EXPECT_GE(realism.sensor.latency_s, 0.03);
    EXPECT_LE(realism.sensor.latency_s, 0.15);
    EXPECT_GE(realism.sensor.mjpeg_quality, 50);
    EXPECT_LE(realism.sensor.mjpeg_quality, 90);
    EXPECT_NO_THROW(validate(realism.sensor));
    // Every draw is a camera.
    EXPECT_NO_THROW(trueCamera(robot::speedyWebcam(), realism)) << seed;
  }
}

TEST(CameraRealism, RangesThatMakeNoSenseAreRefusedByName) {
  CameraRealismRanges reversed;
  reversed.latency_min_s = 0.2;
  reversed.latency_max_s = 0.1;
  try {
    validate(reversed);
    FAIL() << "a reversed latency range was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("latency_min .. latency_max"), std::string::npos)
        << error.what();
  }
  CameraRealismRanges negative;
  negative.tilt_error_max_deg = -1.0;
  EXPECT_THROW(validate(negative), std::invalid_argument);
  EXPECT_THROW(sampleCameraRealism(negative, 1), std::invalid_argument);
  EXPECT_NO_THROW(validate(CameraRealismRanges{}));
}

TEST(CameraRealism, TrueCameraChangesOnlyWhatTheDrawSays) {
  const robot::CameraParams believed = robot::speedyWebcam();
  const auto same = [](const robot::CameraParams& a, const robot::CameraParams& b) {
    return a.mount.tilt_down_deg == b.mount.tilt_down_deg &&
           a.mount.height_mm == b.mount.height_mm && a.mount.yaw_deg == b.mount.yaw_deg &&
           a.mount.roll_deg == b.mount.roll_deg && a.mount.lateral_mm == b.mount.lateral_mm &&
           a.mount.ahead_of_centre_mm == b.mount.ahead_of_centre_mm &&
           a.distortion.k1 == b.distortion.k1 && a.distortion.k2 == b.distortion.k2 &&
           a.distortion.p1 == b.distortion.p1 && a.distortion.p2 == b.distortion.p2 &&
           a.distortion.k3 == b.distortion.k3 && a.intrinsics.fx_px == b.intrinsics.fx_px &&
           a.intrinsics.fy_px == b.intrinsics.fy_px && a.intrinsics.cx_px == b.intrinsics.cx_px &&
           a.intrinsics.cy_px == b.intrinsics.cy_px &&
           a.intrinsics.width_px == b.intrinsics.width_px;
  };
  EXPECT_TRUE(same(trueCamera(believed, CameraRealism{}), believed));
  // The sensor's effects are not the renderer's business.
  EXPECT_TRUE(
      same(trueCamera(believed, sampleCameraRealism({}, 4,
                                                    factorBit(CameraRealismFactor::kLatency) |
                                                        factorBit(CameraRealismFactor::kMjpeg))),
           believed));

  CameraRealism tilted;
  tilted.tilt_error_deg = 2.5;
  robot::CameraParams expected = believed;
  expected.mount.tilt_down_deg += 2.5;
  EXPECT_TRUE(same(trueCamera(believed, tilted), expected));

  CameraRealism lens;
  lens.distortion_k1 = -0.3;
  lens.distortion_k2 = 0.1;
  lens.focal_length_error = -0.05;
  expected = believed;
  expected.distortion.k1 = -0.3;
  expected.distortion.k2 = 0.1;
  expected.intrinsics.fx_px *= 0.95;
  expected.intrinsics.fy_px *= 0.95;
  EXPECT_TRUE(same(trueCamera(believed, lens), expected));

  CameraRealism everything;
  everything.height_error_mm = -15.0;
  everything.yaw_error_deg = 2.0;
  everything.roll_error_deg = -1.5;
  everything.lateral_error_mm = 10.0;
  const robot::CameraParams moved = trueCamera(believed, everything);
  EXPECT_DOUBLE_EQ(moved.mount.height_mm, 305.0);
  EXPECT_DOUBLE_EQ(moved.mount.yaw_deg, 2.0);
  EXPECT_DOUBLE_EQ(moved.mount.roll_deg, -1.5);
  EXPECT_DOUBLE_EQ(moved.mount.lateral_mm, 10.0);

  CameraRealism underground;
  underground.height_error_mm = -400.0;
  EXPECT_THROW(trueCamera(believed, underground), std::invalid_argument);
}

TEST(CameraRealism, JsonNamesEveryFieldAndReadsBackStrictly) {
  const CameraRealism drawn = sampleCameraRealism({}, 9);
  const nlohmann::json json = toJson(drawn);
  EXPECT_EQ(json.size(), 20u);
  EXPECT_DOUBLE_EQ(json.at("tilt_error_deg").get<double>(), drawn.tilt_error_deg);
  EXPECT_EQ(json.at("auto_exposure").get<bool>(), true);
  EXPECT_EQ(json.at("mjpeg_quality").get<int>(), drawn.sensor.mjpeg_quality);
  EXPECT_DOUBLE_EQ(json.at("latency_s").get<double>(), drawn.sensor.latency_s);
  EXPECT_EQ(toJson(cameraRealismFromJson(json)), json);

  const auto refusal = [](const nlohmann::json& bad) -> std::string {
    try {
      cameraRealismFromJson(bad);
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return "accepted";
  };
  nlohmann::json missing = json;
  missing.erase("yaw_error_deg");
  EXPECT_NE(refusal(missing).find("missing key \"yaw_error_deg\""), std::string::npos);
  nlohmann::json unknown = json;
  unknown["exposure_ms"] = 3;
  EXPECT_NE(refusal(unknown).find("unknown key \"exposure_ms\""), std::string::npos);
  nlohmann::json wrong_type = json;
  wrong_type["yuyv"] = 1;
  EXPECT_NE(refusal(wrong_type).find("yuyv: expected true or false"), std::string::npos);
  nlohmann::json fractional = json;
  fractional["mjpeg_quality"] = 70.5;
  EXPECT_NE(refusal(fractional).find("mjpeg_quality: expected an integer"), std::string::npos);
  nlohmann::json out_of_range = json;
  out_of_range["latency_s"] = -0.1;
  EXPECT_NE(refusal(out_of_range).find("latency_s"), std::string::npos);
  EXPECT_NE(refusal(nlohmann::json::array()).find("expected a JSON object"), std::string::npos);
}

TEST(CameraRealism, FactorNamesAreUniqueAndCoverTheMask) {
  std::set<std::string_view> names;
  CameraRealismFactors bits = 0;
  for (const CameraRealismFactorName& entry : kCameraRealismFactorNames) {
    EXPECT_TRUE(names.insert(entry.name).second) << entry.name;
    bits |= factorBit(entry.factor);
  }
  EXPECT_EQ(bits, kAllCameraRealismFactors);
}

}  // namespace
}  // namespace speedy::render
