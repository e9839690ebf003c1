#include "speedy/render/scene_realism.hpp"

#include <bit>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "speedy/robot/random_stream.hpp"

namespace speedy::render {

namespace {

constexpr std::array<FloorTexture, 4> kFloorTextures = {
    FloorTexture::kFlat, FloorTexture::kLinoleum, FloorTexture::kTiles, FloorTexture::kConcrete};

void requireIn(double value, double lowest, double highest, std::string_view name) {
  if (!std::isfinite(value) || value < lowest || value > highest) {
    throw std::invalid_argument(
        fmt::format("scene realism {} = {} is outside {}..{}", name, value, lowest, highest));
  }
}

void requireRange(double min_value, double max_value, double lowest, double highest,
                  std::string_view name) {
  if (!std::isfinite(min_value) || !std::isfinite(max_value) || min_value < lowest ||
      max_value > highest || min_value > max_value) {
    throw std::invalid_argument(
        fmt::format("SceneRealismRanges: {0}_min .. {0}_max ({1} .. {2}) must lie in [{3}, {4}] "
                    "with min <= max",
                    name, min_value, max_value, lowest, highest));
  }
}

void validate(const TapeColorShift& shift, std::string_view tape) {
  requireIn(shift.hue_shift_deg, -180.0, 180.0, fmt::format("{}_color.hue_shift_deg", tape));
  requireIn(shift.saturation_scale, 0.0, 2.0, fmt::format("{}_color.saturation_scale", tape));
  requireIn(shift.value_scale, 0.0, 2.0, fmt::format("{}_color.value_scale", tape));
}

// What the renderer accepts for the lamp: its aim within 2 m of the nominal one, its height
// within 1 m of the nominal 1.2 m (it stays above the floor), its power up to three times.
constexpr double kMaxLampAimOffsetMm = 2000.0;
constexpr double kMaxLampHeightOffsetMm = 1000.0;
constexpr double kMaxLampPowerScale = 3.0;

std::mt19937_64 streamFor(std::uint64_t seed, SceneRealismFactor factor) {
  return robot::makeRandomStream(seed, "scene-realism",
                                 static_cast<std::uint64_t>(std::countr_zero(factorBit(factor))));
}

double uniform(std::mt19937_64& random, double min_value, double max_value) {
  return std::uniform_real_distribution<double>(min_value, max_value)(random);
}

int uniformInt(std::mt19937_64& random, int min_value, int max_value) {
  return std::uniform_int_distribution<int>(min_value, max_value)(random);
}

TapeColorShift sampleShift(std::mt19937_64& random, const SceneRealismRanges& ranges) {
  TapeColorShift shift;
  shift.hue_shift_deg =
      uniform(random, -ranges.tape_hue_shift_max_deg, ranges.tape_hue_shift_max_deg);
  shift.saturation_scale =
      uniform(random, ranges.tape_saturation_scale_min, ranges.tape_saturation_scale_max);
  shift.value_scale = uniform(random, ranges.tape_value_scale_min, ranges.tape_value_scale_max);
  return shift;
}

nlohmann::json toJson(const TapeColorShift& shift) {
  return {{"hue_shift_deg", shift.hue_shift_deg},
          {"saturation_scale", shift.saturation_scale},
          {"value_scale", shift.value_scale}};
}

double numberAt(const nlohmann::json& value, std::string_view key) {
  if (!value.is_number()) {
    throw std::invalid_argument(
        fmt::format("scene realism {}: expected a number, got {}", key, value.dump()));
  }
  return value.get<double>();
}

int integerAt(const nlohmann::json& value, std::string_view key) {
  if (!value.is_number_integer()) {
    throw std::invalid_argument(
        fmt::format("scene realism {}: expected an integer, got {}", key, value.dump()));
  }
  return value.get<int>();
}

std::uint64_t seedAt(const nlohmann::json& value, std::string_view key) {
  if (!value.is_number_unsigned()) {
    throw std::invalid_argument(fmt::format(
        "scene realism {}: expected a non-negative integer, got {}", key, value.dump()));
  }
  return value.get<std::uint64_t>();
}

TapeColorShift shiftFromJson(const nlohmann::json& json, std::string_view key) {
  if (!json.is_object()) {
    throw std::invalid_argument(fmt::format("scene realism {}: expected an object", key));
  }
  TapeColorShift shift;
  for (const auto& [name, value] : json.items()) {
    const std::string full = fmt::format("{}.{}", key, name);
    if (name == "hue_shift_deg") {
      shift.hue_shift_deg = numberAt(value, full);
    } else if (name == "saturation_scale") {
      shift.saturation_scale = numberAt(value, full);
    } else if (name == "value_scale") {
      shift.value_scale = numberAt(value, full);
    } else {
      throw std::invalid_argument(fmt::format("scene realism: unknown key {}", full));
    }
  }
  return shift;
}

}  // namespace

std::string_view floorTextureName(FloorTexture texture) {
  switch (texture) {
    case FloorTexture::kFlat: return "flat";
    case FloorTexture::kLinoleum: return "linoleum";
    case FloorTexture::kTiles: return "tiles";
    case FloorTexture::kConcrete: return "concrete";
  }
  return "flat";
}

const std::array<SceneRealismFactorName, 12> kSceneRealismFactorNames = {{
    {SceneRealismFactor::kFloorTexture, "floor_texture"},
    {SceneRealismFactor::kFloorGloss, "floor_gloss"},
    {SceneRealismFactor::kTapeColor, "tape_color"},
    {SceneRealismFactor::kTapeScuffs, "tape_scuffs"},
    {SceneRealismFactor::kTornCorner, "torn_corner"},
    {SceneRealismFactor::kStripGap, "strip_gap"},
    {SceneRealismFactor::kTapeWidth, "tape_width"},
    {SceneRealismFactor::kGreenRotation, "green_rotation"},
    {SceneRealismFactor::kFurnitureShadows, "furniture_shadows"},
    {SceneRealismFactor::kRobotShadow, "robot_shadow"},
    {SceneRealismFactor::kLampPosition, "lamp_position"},
    {SceneRealismFactor::kLampPower, "lamp_power"},
}};

bool isNominal(const SceneRealism& realism) {
  const SceneRealism nominal;
  return (realism.floor_texture == FloorTexture::kFlat || realism.floor_contrast == 0.0) &&
         realism.floor_gloss == 0.0 && realism.green_color == nominal.green_color &&
         realism.yellow_color == nominal.yellow_color &&
         (realism.scuff_count == 0 || realism.scuff_strength == 0.0) &&
         realism.torn_corner_mm == 0.0 && realism.strip_gap_mm == 0.0 &&
         realism.tape_width_scale == 1.0 && realism.green_rotation_deg == 0.0 &&
         realism.furniture_shadow_darkness == 0.0 && realism.robot_shadow_darkness == 0.0 &&
         realism.lamp_aim_along_mm == 0.0 && realism.lamp_aim_across_mm == 0.0 &&
         realism.lamp_height_offset_mm == 0.0 && realism.lamp_power_scale == 1.0;
}

void validate(const SceneRealism& realism) {
  if (static_cast<std::size_t>(realism.floor_texture) >= kFloorTextures.size()) {
    throw std::invalid_argument("scene realism floor_texture: not a known texture");
  }
  requireIn(realism.floor_contrast, 0.0, 0.5, "floor_contrast");
  requireIn(realism.tile_size_mm, 50.0, 2000.0, "tile_size_mm");
  requireIn(realism.grout_width_mm, 0.0, 50.0, "grout_width_mm");
  requireIn(realism.grout_darkness, 0.0, 1.0, "grout_darkness");
  requireIn(realism.floor_gloss, 0.0, 2.0, "floor_gloss");
  requireIn(realism.floor_shininess, 1.0, 1000.0, "floor_shininess");
  validate(realism.green_color, "green");
  validate(realism.yellow_color, "yellow");
  requireIn(realism.scuff_count, 0, 64, "scuff_count");
  requireIn(realism.scuff_size_mm, 1.0, 500.0, "scuff_size_mm");
  requireIn(realism.scuff_strength, 0.0, 1.0, "scuff_strength");
  requireIn(realism.torn_corner_mm, 0.0, 1000.0, "torn_corner_mm");
  requireIn(realism.torn_corner_index, 0, 3, "torn_corner_index");
  requireIn(realism.strip_gap_mm, 0.0, 1000.0, "strip_gap_mm");
  requireIn(realism.strip_gap_position, 0.0, 1.0, "strip_gap_position");
  requireIn(realism.tape_width_scale, 0.5, 1.5, "tape_width_scale");
  requireIn(realism.green_rotation_deg, -45.0, 45.0, "green_rotation_deg");
  requireIn(realism.furniture_shadow_darkness, 0.0, 0.95, "furniture_shadow_darkness");
  requireIn(realism.robot_shadow_darkness, 0.0, 0.95, "robot_shadow_darkness");
  requireIn(realism.lamp_aim_along_mm, -kMaxLampAimOffsetMm, kMaxLampAimOffsetMm,
            "lamp_aim_along_mm");
  requireIn(realism.lamp_aim_across_mm, -kMaxLampAimOffsetMm, kMaxLampAimOffsetMm,
            "lamp_aim_across_mm");
  requireIn(realism.lamp_height_offset_mm, -kMaxLampHeightOffsetMm, kMaxLampHeightOffsetMm,
            "lamp_height_offset_mm");
  requireIn(realism.lamp_power_scale, 0.0, kMaxLampPowerScale, "lamp_power_scale");
}

nlohmann::json toJson(const SceneRealism& realism) {
  return {
      {"floor_texture", std::string(floorTextureName(realism.floor_texture))},
      {"floor_contrast", realism.floor_contrast},
      {"tile_size_mm", realism.tile_size_mm},
      {"grout_width_mm", realism.grout_width_mm},
      {"grout_darkness", realism.grout_darkness},
      {"floor_seed", realism.floor_seed},
      {"floor_gloss", realism.floor_gloss},
      {"floor_shininess", realism.floor_shininess},
      {"green_color", toJson(realism.green_color)},
      {"yellow_color", toJson(realism.yellow_color)},
      {"scuff_count", realism.scuff_count},
      {"scuff_size_mm", realism.scuff_size_mm},
      {"scuff_strength", realism.scuff_strength},
      {"wear_seed", realism.wear_seed},
      {"torn_corner_mm", realism.torn_corner_mm},
      {"torn_corner_index", realism.torn_corner_index},
      {"strip_gap_mm", realism.strip_gap_mm},
      {"strip_gap_position", realism.strip_gap_position},
      {"tape_width_scale", realism.tape_width_scale},
      {"green_rotation_deg", realism.green_rotation_deg},
      {"furniture_shadow_darkness", realism.furniture_shadow_darkness},
      {"robot_shadow_darkness", realism.robot_shadow_darkness},
      {"lamp_aim_along_mm", realism.lamp_aim_along_mm},
      {"lamp_aim_across_mm", realism.lamp_aim_across_mm},
      {"lamp_height_offset_mm", realism.lamp_height_offset_mm},
      {"lamp_power_scale", realism.lamp_power_scale},
  };
}

SceneRealism sceneRealismFromJson(const nlohmann::json& json) {
  if (!json.is_object()) {
    throw std::invalid_argument("scene realism: expected a JSON object");
  }
  SceneRealism realism;
  for (const auto& [key, value] : json.items()) {
    if (key == "floor_texture") {
      bool known = false;
      for (const FloorTexture texture : kFloorTextures) {
        if (value.is_string() && value.get<std::string>() == floorTextureName(texture)) {
          realism.floor_texture = texture;
          known = true;
        }
      }
      if (!known) {
        throw std::invalid_argument(fmt::format(
            "scene realism floor_texture: expected flat, linoleum, tiles or concrete, got {}",
            value.dump()));
      }
    } else if (key == "floor_contrast") {
      realism.floor_contrast = numberAt(value, key);
    } else if (key == "tile_size_mm") {
      realism.tile_size_mm = numberAt(value, key);
    } else if (key == "grout_width_mm") {
      realism.grout_width_mm = numberAt(value, key);
    } else if (key == "grout_darkness") {
      realism.grout_darkness = numberAt(value, key);
    } else if (key == "floor_seed") {
      realism.floor_seed = seedAt(value, key);
    } else if (key == "floor_gloss") {
      realism.floor_gloss = numberAt(value, key);
    } else if (key == "floor_shininess") {
      realism.floor_shininess = numberAt(value, key);
    } else if (key == "green_color") {
      realism.green_color = shiftFromJson(value, key);
    } else if (key == "yellow_color") {
      realism.yellow_color = shiftFromJson(value, key);
    } else if (key == "scuff_count") {
      realism.scuff_count = integerAt(value, key);
    } else if (key == "scuff_size_mm") {
      realism.scuff_size_mm = numberAt(value, key);
    } else if (key == "scuff_strength") {
      realism.scuff_strength = numberAt(value, key);
    } else if (key == "wear_seed") {
      realism.wear_seed = seedAt(value, key);
    } else if (key == "torn_corner_mm") {
      realism.torn_corner_mm = numberAt(value, key);
    } else if (key == "torn_corner_index") {
      realism.torn_corner_index = integerAt(value, key);
    } else if (key == "strip_gap_mm") {
      realism.strip_gap_mm = numberAt(value, key);
    } else if (key == "strip_gap_position") {
      realism.strip_gap_position = numberAt(value, key);
    } else if (key == "tape_width_scale") {
      realism.tape_width_scale = numberAt(value, key);
    } else if (key == "green_rotation_deg") {
      realism.green_rotation_deg = numberAt(value, key);
    } else if (key == "furniture_shadow_darkness") {
      realism.furniture_shadow_darkness = numberAt(value, key);
    } else if (key == "robot_shadow_darkness") {
      realism.robot_shadow_darkness = numberAt(value, key);
    } else if (key == "lamp_aim_along_mm") {
      realism.lamp_aim_along_mm = numberAt(value, key);
    } else if (key == "lamp_aim_across_mm") {
      realism.lamp_aim_across_mm = numberAt(value, key);
    } else if (key == "lamp_height_offset_mm") {
      realism.lamp_height_offset_mm = numberAt(value, key);
    } else if (key == "lamp_power_scale") {
      realism.lamp_power_scale = numberAt(value, key);
    } else {
      throw std::invalid_argument(fmt::format("scene realism: unknown key {}", key));
    }
  }
  validate(realism);
  return realism;
}

void validate(const SceneRealismRanges& ranges) {
  requireRange(ranges.floor_contrast_min, ranges.floor_contrast_max, 0.0, 0.5, "floor_contrast");
  requireRange(ranges.tile_size_min_mm, ranges.tile_size_max_mm, 50.0, 2000.0, "tile_size");
  requireRange(ranges.grout_width_min_mm, ranges.grout_width_max_mm, 0.0, 50.0, "grout_width");
  requireRange(ranges.grout_darkness_min, ranges.grout_darkness_max, 0.0, 1.0, "grout_darkness");
  requireRange(ranges.floor_gloss_min, ranges.floor_gloss_max, 0.0, 2.0, "floor_gloss");
  requireRange(ranges.floor_shininess_min, ranges.floor_shininess_max, 1.0, 1000.0,
               "floor_shininess");
  requireRange(0.0, ranges.tape_hue_shift_max_deg, 0.0, 180.0, "tape_hue_shift (max)");
  requireRange(ranges.tape_saturation_scale_min, ranges.tape_saturation_scale_max, 0.0, 2.0,
               "tape_saturation_scale");
  requireRange(ranges.tape_value_scale_min, ranges.tape_value_scale_max, 0.0, 2.0,
               "tape_value_scale");
  requireRange(ranges.scuff_count_min, ranges.scuff_count_max, 0.0, 64.0, "scuff_count");
  requireRange(ranges.scuff_size_min_mm, ranges.scuff_size_max_mm, 1.0, 500.0, "scuff_size");
  requireRange(ranges.scuff_strength_min, ranges.scuff_strength_max, 0.0, 1.0, "scuff_strength");
  requireRange(ranges.torn_corner_min_mm, ranges.torn_corner_max_mm, 0.0, 1000.0, "torn_corner");
  requireRange(ranges.strip_gap_min_mm, ranges.strip_gap_max_mm, 0.0, 1000.0, "strip_gap");
  requireRange(ranges.strip_gap_position_min, ranges.strip_gap_position_max, 0.0, 1.0,
               "strip_gap_position");
  requireRange(0.0, ranges.tape_width_error_max, 0.0, 0.5, "tape_width_error (max)");
  requireRange(0.0, ranges.green_rotation_max_deg, 0.0, 45.0, "green_rotation (max)");
  requireRange(ranges.furniture_shadow_darkness_min, ranges.furniture_shadow_darkness_max, 0.0,
               0.95, "furniture_shadow_darkness");
  requireRange(ranges.robot_shadow_darkness_min, ranges.robot_shadow_darkness_max, 0.0, 0.95,
               "robot_shadow_darkness");
  requireRange(0.0, ranges.lamp_aim_offset_max_mm, 0.0, kMaxLampAimOffsetMm,
               "lamp_aim_offset (max)");
  requireRange(0.0, ranges.lamp_height_offset_max_mm, 0.0, kMaxLampHeightOffsetMm,
               "lamp_height_offset (max)");
  requireRange(ranges.lamp_power_scale_min, ranges.lamp_power_scale_max, 0.0, kMaxLampPowerScale,
               "lamp_power_scale");
}

SceneRealism sampleSceneRealism(const SceneRealismRanges& ranges, std::uint64_t seed,
                                SceneRealismFactors factors) {
  validate(ranges);
  const auto on = [factors](SceneRealismFactor factor) {
    return (factors & factorBit(factor)) != 0;
  };
  SceneRealism realism;
  if (on(SceneRealismFactor::kFloorTexture)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kFloorTexture);
    realism.floor_texture = kFloorTextures[static_cast<std::size_t>(uniformInt(random, 1, 3))];
    realism.floor_contrast = uniform(random, ranges.floor_contrast_min, ranges.floor_contrast_max);
    realism.tile_size_mm = uniform(random, ranges.tile_size_min_mm, ranges.tile_size_max_mm);
    realism.grout_width_mm = uniform(random, ranges.grout_width_min_mm, ranges.grout_width_max_mm);
    realism.grout_darkness = uniform(random, ranges.grout_darkness_min, ranges.grout_darkness_max);
    realism.floor_seed = random();
  }
  if (on(SceneRealismFactor::kFloorGloss)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kFloorGloss);
    realism.floor_gloss = uniform(random, ranges.floor_gloss_min, ranges.floor_gloss_max);
    realism.floor_shininess =
        uniform(random, ranges.floor_shininess_min, ranges.floor_shininess_max);
  }
  if (on(SceneRealismFactor::kTapeColor)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kTapeColor);
    realism.green_color = sampleShift(random, ranges);
    realism.yellow_color = sampleShift(random, ranges);
  }
  if (on(SceneRealismFactor::kTapeScuffs)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kTapeScuffs);
    realism.scuff_count = uniformInt(random, ranges.scuff_count_min, ranges.scuff_count_max);
    realism.scuff_size_mm = uniform(random, ranges.scuff_size_min_mm, ranges.scuff_size_max_mm);
    realism.scuff_strength = uniform(random, ranges.scuff_strength_min, ranges.scuff_strength_max);
    realism.wear_seed = random();
  }
  if (on(SceneRealismFactor::kTornCorner)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kTornCorner);
    realism.torn_corner_mm = uniform(random, ranges.torn_corner_min_mm, ranges.torn_corner_max_mm);
    realism.torn_corner_index = uniformInt(random, 0, 3);
  }
  if (on(SceneRealismFactor::kStripGap)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kStripGap);
    realism.strip_gap_mm = uniform(random, ranges.strip_gap_min_mm, ranges.strip_gap_max_mm);
    realism.strip_gap_position =
        uniform(random, ranges.strip_gap_position_min, ranges.strip_gap_position_max);
  }
  if (on(SceneRealismFactor::kTapeWidth)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kTapeWidth);
    realism.tape_width_scale =
        1.0 + uniform(random, -ranges.tape_width_error_max, ranges.tape_width_error_max);
  }
  if (on(SceneRealismFactor::kGreenRotation)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kGreenRotation);
    realism.green_rotation_deg =
        uniform(random, -ranges.green_rotation_max_deg, ranges.green_rotation_max_deg);
  }
  if (on(SceneRealismFactor::kFurnitureShadows)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kFurnitureShadows);
    realism.furniture_shadow_darkness =
        uniform(random, ranges.furniture_shadow_darkness_min, ranges.furniture_shadow_darkness_max);
  }
  if (on(SceneRealismFactor::kRobotShadow)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kRobotShadow);
    realism.robot_shadow_darkness =
        uniform(random, ranges.robot_shadow_darkness_min, ranges.robot_shadow_darkness_max);
  }
  if (on(SceneRealismFactor::kLampPosition)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kLampPosition);
    realism.lamp_aim_along_mm =
        uniform(random, -ranges.lamp_aim_offset_max_mm, ranges.lamp_aim_offset_max_mm);
    realism.lamp_aim_across_mm =
        uniform(random, -ranges.lamp_aim_offset_max_mm, ranges.lamp_aim_offset_max_mm);
    realism.lamp_height_offset_mm =
        uniform(random, -ranges.lamp_height_offset_max_mm, ranges.lamp_height_offset_max_mm);
  }
  if (on(SceneRealismFactor::kLampPower)) {
    std::mt19937_64 random = streamFor(seed, SceneRealismFactor::kLampPower);
    realism.lamp_power_scale =
        uniform(random, ranges.lamp_power_scale_min, ranges.lamp_power_scale_max);
  }
  return realism;
}

}  // namespace speedy::render
