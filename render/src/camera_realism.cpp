#include "speedy/render/camera_realism.hpp"

#include <bit>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <variant>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "speedy/robot/random_stream.hpp"

namespace speedy::render {

namespace {

void require(bool condition, std::string_view where, const std::string& what) {
  if (!condition) throw std::invalid_argument(fmt::format("{}: {}", where, what));
}

void requireIn(double value, double lowest, double highest, std::string_view where,
               std::string_view name) {
  require(std::isfinite(value) && lowest <= value && value <= highest, where,
          fmt::format("{} must lie in [{}, {}] (got {})", name, lowest, highest, value));
}

void requireRange(double min_value, double max_value, double lowest, double highest,
                  std::string_view name) {
  require(std::isfinite(min_value) && std::isfinite(max_value) && lowest <= min_value &&
              min_value <= max_value && max_value <= highest,
          "CameraRealismRanges",
          fmt::format("{0}_min .. {0}_max must lie in [{1}, {2}] with min <= max", name, lowest,
                      highest));
}

void requireMax(double max_value, double highest, std::string_view name) {
  require(std::isfinite(max_value) && 0.0 <= max_value && max_value <= highest,
          "CameraRealismRanges", fmt::format("{} must lie in [0, {}]", name, highest));
}

std::mt19937_64 streamFor(std::uint64_t seed, CameraRealismFactor factor) {
  return robot::makeRandomStream(seed, "camera-realism",
                                 static_cast<std::uint64_t>(std::countr_zero(factorBit(factor))));
}

double uniform(std::mt19937_64& random, double min_value, double max_value) {
  return std::uniform_real_distribution<double>(min_value, max_value)(random);
}

double symmetric(std::mt19937_64& random, double max_value) {
  return uniform(random, -max_value, max_value);
}

// toJson's fields, in order, each a member of CameraRealism or of its SensorEffects.
using RealismMember = std::variant<double CameraRealism::*, double SensorEffects::*,
                                   bool SensorEffects::*, int SensorEffects::*>;
struct JsonField {
  std::string_view name;
  RealismMember member;
};

const std::array<JsonField, 20> kJsonFields = {{
    {"tilt_error_deg", &CameraRealism::tilt_error_deg},
    {"height_error_mm", &CameraRealism::height_error_mm},
    {"yaw_error_deg", &CameraRealism::yaw_error_deg},
    {"roll_error_deg", &CameraRealism::roll_error_deg},
    {"lateral_error_mm", &CameraRealism::lateral_error_mm},
    {"distortion_k1", &CameraRealism::distortion_k1},
    {"distortion_k2", &CameraRealism::distortion_k2},
    {"focal_length_error", &CameraRealism::focal_length_error},
    {"auto_exposure", &SensorEffects::auto_exposure},
    {"exposure_target_level", &SensorEffects::exposure_target_level},
    {"exposure_time_constant_frames", &SensorEffects::exposure_time_constant_frames},
    {"auto_white_balance", &SensorEffects::auto_white_balance},
    {"white_balance_time_constant_frames", &SensorEffects::white_balance_time_constant_frames},
    {"yuyv", &SensorEffects::yuyv},
    {"mjpeg_quality", &SensorEffects::mjpeg_quality},
    {"exposure_time_s", &SensorEffects::exposure_time_s},
    {"readout_time_s", &SensorEffects::readout_time_s},
    {"latency_s", &SensorEffects::latency_s},
    {"dropped_frame_probability", &SensorEffects::dropped_frame_probability},
    {"repeated_frame_probability", &SensorEffects::repeated_frame_probability},
}};

template <typename Value>
Value& memberOf(CameraRealism& realism, Value CameraRealism::*member) {
  return realism.*member;
}
template <typename Value>
Value& memberOf(CameraRealism& realism, Value SensorEffects::*member) {
  return realism.sensor.*member;
}
template <typename Value>
const Value& memberOf(const CameraRealism& realism, Value CameraRealism::*member) {
  return realism.*member;
}
template <typename Value>
const Value& memberOf(const CameraRealism& realism, Value SensorEffects::*member) {
  return realism.sensor.*member;
}

}  // namespace

bool isNominal(const SensorEffects& effects) {
  return !effects.auto_exposure && !effects.auto_white_balance && !effects.yuyv &&
         effects.mjpeg_quality == 0 && effects.exposure_time_s == 0.0 &&
         effects.readout_time_s == 0.0 && effects.latency_s == 0.0 &&
         effects.dropped_frame_probability == 0.0 && effects.repeated_frame_probability == 0.0;
}

void validate(const SensorEffects& effects) {
  constexpr std::string_view kWhere = "SensorEffects";
  requireIn(effects.exposure_target_level, 1.0, 254.0, kWhere, "exposure_target_level");
  requireIn(effects.exposure_time_constant_frames, 0.0, 1000.0, kWhere,
            "exposure_time_constant_frames");
  requireIn(effects.white_balance_time_constant_frames, 0.0, 1000.0, kWhere,
            "white_balance_time_constant_frames");
  requireIn(effects.mjpeg_quality, 0, 100, kWhere, "mjpeg_quality");
  // Together at most the 0.5 s of pose history world::SimWorld::truePoseAt() keeps.
  requireIn(effects.exposure_time_s, 0.0, 0.1, kWhere, "exposure_time_s");
  requireIn(effects.readout_time_s, 0.0, 0.1, kWhere, "readout_time_s");
  requireIn(effects.latency_s, 0.0, 0.3, kWhere, "latency_s");
  requireIn(effects.dropped_frame_probability, 0.0, 1.0, kWhere, "dropped_frame_probability");
  requireIn(effects.repeated_frame_probability, 0.0, 1.0, kWhere, "repeated_frame_probability");
}

bool changesGeometry(const CameraRealism& realism) {
  return realism.tilt_error_deg != 0.0 || realism.height_error_mm != 0.0 ||
         realism.yaw_error_deg != 0.0 || realism.roll_error_deg != 0.0 ||
         realism.lateral_error_mm != 0.0 || realism.distortion_k1 != 0.0 ||
         realism.distortion_k2 != 0.0 || realism.focal_length_error != 0.0;
}

bool isNominal(const CameraRealism& realism) {
  return !changesGeometry(realism) && isNominal(realism.sensor);
}

robot::CameraParams trueCamera(const robot::CameraParams& believed, const CameraRealism& realism) {
  robot::CameraParams camera = believed;
  camera.mount.tilt_down_deg += realism.tilt_error_deg;
  camera.mount.height_mm += realism.height_error_mm;
  camera.mount.yaw_deg += realism.yaw_error_deg;
  camera.mount.roll_deg += realism.roll_error_deg;
  camera.mount.lateral_mm += realism.lateral_error_mm;
  camera.distortion.k1 += realism.distortion_k1;
  camera.distortion.k2 += realism.distortion_k2;
  camera.intrinsics.fx_px *= 1.0 + realism.focal_length_error;
  camera.intrinsics.fy_px *= 1.0 + realism.focal_length_error;
  const robot::CameraModel validated(camera);
  return validated.params();
}

const std::array<CameraRealismFactorName, 15> kCameraRealismFactorNames = {{
    {CameraRealismFactor::kMountTilt, "mount_tilt"},
    {CameraRealismFactor::kMountHeight, "mount_height"},
    {CameraRealismFactor::kMountYaw, "mount_yaw"},
    {CameraRealismFactor::kMountRoll, "mount_roll"},
    {CameraRealismFactor::kMountLateral, "mount_lateral"},
    {CameraRealismFactor::kLensDistortion, "lens_distortion"},
    {CameraRealismFactor::kFocalLength, "focal_length"},
    {CameraRealismFactor::kAutoExposure, "auto_exposure"},
    {CameraRealismFactor::kAutoWhiteBalance, "auto_white_balance"},
    {CameraRealismFactor::kYuyv, "yuyv"},
    {CameraRealismFactor::kMjpeg, "mjpeg"},
    {CameraRealismFactor::kMotionBlur, "motion_blur"},
    {CameraRealismFactor::kRollingShutter, "rolling_shutter"},
    {CameraRealismFactor::kLatency, "latency"},
    {CameraRealismFactor::kDroppedFrames, "dropped_frames"},
}};

void validate(const CameraRealismRanges& ranges) {
  requireMax(ranges.tilt_error_max_deg, 20.0, "tilt_error_max_deg");
  requireMax(ranges.height_error_max_mm, 200.0, "height_error_max_mm");
  requireMax(ranges.yaw_error_max_deg, 20.0, "yaw_error_max_deg");
  requireMax(ranges.roll_error_max_deg, 20.0, "roll_error_max_deg");
  requireMax(ranges.lateral_error_max_mm, 200.0, "lateral_error_max_mm");
  requireRange(ranges.distortion_k1_min, ranges.distortion_k1_max, -1.0, 1.0, "distortion_k1");
  requireRange(ranges.distortion_k2_min, ranges.distortion_k2_max, -1.0, 1.0, "distortion_k2");
  requireMax(ranges.focal_length_error_max, 0.5, "focal_length_error_max");
  requireRange(ranges.exposure_target_level_min, ranges.exposure_target_level_max, 1.0, 254.0,
               "exposure_target_level");
  requireRange(ranges.exposure_time_constant_min_frames, ranges.exposure_time_constant_max_frames,
               0.0, 1000.0, "exposure_time_constant");
  requireRange(ranges.white_balance_time_constant_min_frames,
               ranges.white_balance_time_constant_max_frames, 0.0, 1000.0,
               "white_balance_time_constant");
  requireRange(ranges.mjpeg_quality_min, ranges.mjpeg_quality_max, 1.0, 100.0, "mjpeg_quality");
  requireRange(ranges.exposure_time_min_s, ranges.exposure_time_max_s, 0.0, 0.1, "exposure_time");
  requireRange(ranges.readout_time_min_s, ranges.readout_time_max_s, 0.0, 0.1, "readout_time");
  requireRange(ranges.latency_min_s, ranges.latency_max_s, 0.0, 0.3, "latency");
  requireRange(ranges.dropped_frame_probability_min, ranges.dropped_frame_probability_max, 0.0, 1.0,
               "dropped_frame_probability");
  requireRange(ranges.repeated_frame_probability_min, ranges.repeated_frame_probability_max, 0.0,
               1.0, "repeated_frame_probability");
}

CameraRealism sampleCameraRealism(const CameraRealismRanges& ranges, std::uint64_t seed,
                                  CameraRealismFactors factors) {
  validate(ranges);
  CameraRealism realism;
  SensorEffects& sensor = realism.sensor;
  // Runs `draw` on the factor's own stream when the factor is on.
  const auto when = [factors, seed](CameraRealismFactor factor, auto draw) {
    if ((factors & factorBit(factor)) == 0) return;
    std::mt19937_64 random = streamFor(seed, factor);
    draw(random);
  };
  using Random = std::mt19937_64;
  when(CameraRealismFactor::kMountTilt, [&](Random& random) {
    realism.tilt_error_deg = symmetric(random, ranges.tilt_error_max_deg);
  });
  when(CameraRealismFactor::kMountHeight, [&](Random& random) {
    realism.height_error_mm = symmetric(random, ranges.height_error_max_mm);
  });
  when(CameraRealismFactor::kMountYaw, [&](Random& random) {
    realism.yaw_error_deg = symmetric(random, ranges.yaw_error_max_deg);
  });
  when(CameraRealismFactor::kMountRoll, [&](Random& random) {
    realism.roll_error_deg = symmetric(random, ranges.roll_error_max_deg);
  });
  when(CameraRealismFactor::kMountLateral, [&](Random& random) {
    realism.lateral_error_mm = symmetric(random, ranges.lateral_error_max_mm);
  });
  when(CameraRealismFactor::kLensDistortion, [&](Random& random) {
    realism.distortion_k1 = uniform(random, ranges.distortion_k1_min, ranges.distortion_k1_max);
    realism.distortion_k2 = uniform(random, ranges.distortion_k2_min, ranges.distortion_k2_max);
  });
  when(CameraRealismFactor::kFocalLength, [&](Random& random) {
    realism.focal_length_error = symmetric(random, ranges.focal_length_error_max);
  });
  when(CameraRealismFactor::kAutoExposure, [&](Random& random) {
    sensor.auto_exposure = true;
    sensor.exposure_target_level =
        uniform(random, ranges.exposure_target_level_min, ranges.exposure_target_level_max);
    sensor.exposure_time_constant_frames = uniform(random, ranges.exposure_time_constant_min_frames,
                                                   ranges.exposure_time_constant_max_frames);
  });
  when(CameraRealismFactor::kAutoWhiteBalance, [&](Random& random) {
    sensor.auto_white_balance = true;
    sensor.white_balance_time_constant_frames =
        uniform(random, ranges.white_balance_time_constant_min_frames,
                ranges.white_balance_time_constant_max_frames);
  });
  when(CameraRealismFactor::kYuyv, [&](Random&) { sensor.yuyv = true; });
  when(CameraRealismFactor::kMjpeg, [&](Random& random) {
    sensor.mjpeg_quality = std::uniform_int_distribution<int>(ranges.mjpeg_quality_min,
                                                              ranges.mjpeg_quality_max)(random);
  });
  when(CameraRealismFactor::kMotionBlur, [&](Random& random) {
    sensor.exposure_time_s =
        uniform(random, ranges.exposure_time_min_s, ranges.exposure_time_max_s);
  });
  when(CameraRealismFactor::kRollingShutter, [&](Random& random) {
    sensor.readout_time_s = uniform(random, ranges.readout_time_min_s, ranges.readout_time_max_s);
  });
  when(CameraRealismFactor::kLatency, [&](Random& random) {
    sensor.latency_s = uniform(random, ranges.latency_min_s, ranges.latency_max_s);
  });
  when(CameraRealismFactor::kDroppedFrames, [&](Random& random) {
    sensor.dropped_frame_probability =
        uniform(random, ranges.dropped_frame_probability_min, ranges.dropped_frame_probability_max);
    sensor.repeated_frame_probability = uniform(random, ranges.repeated_frame_probability_min,
                                                ranges.repeated_frame_probability_max);
  });
  return realism;
}

nlohmann::json toJson(const CameraRealism& realism) {
  nlohmann::json json = nlohmann::json::object();
  for (const JsonField& field : kJsonFields) {
    std::visit([&](auto member) { json[std::string(field.name)] = memberOf(realism, member); },
               field.member);
  }
  return json;
}

CameraRealism cameraRealismFromJson(const nlohmann::json& json) {
  constexpr std::string_view kWhere = "camera realism";
  require(json.is_object(), kWhere, "expected a JSON object");
  for (const auto& [key, value] : json.items()) {
    bool known = false;
    for (const JsonField& field : kJsonFields) known = known || field.name == key;
    require(known, kWhere, fmt::format("unknown key \"{}\"", key));
  }
  CameraRealism realism;
  for (const JsonField& field : kJsonFields) {
    const auto found = json.find(std::string(field.name));
    require(found != json.end(), kWhere, fmt::format("missing key \"{}\"", field.name));
    std::visit(
        [&](auto member) {
          auto& target = memberOf(realism, member);
          using Value = std::remove_reference_t<decltype(target)>;
          if constexpr (std::is_same_v<Value, bool>) {
            require(found->is_boolean(), kWhere,
                    fmt::format("{}: expected true or false", field.name));
          } else if constexpr (std::is_same_v<Value, int>) {
            require(found->is_number_integer(), kWhere,
                    fmt::format("{}: expected an integer", field.name));
          } else {
            require(found->is_number(), kWhere, fmt::format("{}: expected a number", field.name));
          }
          target = found->template get<Value>();
        },
        field.member);
  }
  validate(realism.sensor);
  return realism;
}

}  // namespace speedy::render
