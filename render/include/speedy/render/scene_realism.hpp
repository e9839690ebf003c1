#pragma once
// Realism factors of the rendered scene (issue 13, section 1, "Scene"): how a real lab's floor
// and tape depart from the flat grey floor and the exact map colours and sizes of the nominal
// render. SceneRealism holds one trial's values and is given to the LabRenderer when it is made
// (the scene is built once per trial); its defaults switch every factor off, and the renderer then
// draws every frame bit for bit as without it. SceneRealismRanges holds what a randomized trial
// draws from (the [realism.scene] section of the configuration file); sampleSceneRealism() draws
// one trial's values, for any subset of the factors.
//
// The models:
// - Floor texture: a seeded procedural pattern on the floor's colour (scene_style::kFloorColor):
//   linoleum (blotches and flecks), tiles (darker grout lines, and tiles of their own shade) or
//   concrete (blotches and grit); floor_contrast is the marks' typical relative change of the
//   floor's brightness. Generated in code once per renderer as flat marks on the floor (geometry,
//   so a frame pays only for the pixels they cover; render/src/scene_realism_floor.hpp).
// - Floor gloss: a Blinn-Phong highlight of the lamp behind the station (Lighting::spot_intensity,
//   spot_cone_deg), per pixel, seen from the camera, added to what lies flat on the floor (the
//   tape too): floor_gloss times the lamp's intensity at its peak, in units of full white. No
//   lamp, no highlight; the room's diffuse light gives none.
// - Tape colour: each tape's map colour moved in HSV: hue by a shift in degrees, saturation and
//   value scaled (value clamped at 255).
// - Tape wear: scuffs (small dark, greyish marks on the tape; the tape is still there, so the
//   ground truth counts them as tape), a torn corner of the green rectangle (a right triangle cut
//   off one corner: floor in the image and in the truth), a gap across the yellow strip (floor in
//   the image and in the truth).
// - Tape width: the yellow strip's width scaled.
// - Rectangle off square: the green rectangle turned about its centre.
// - Furniture shadows: each obstacle (and each standing distractor) darkens the floor beside it:
//   its footprint swept away from the room's overhead light by its height, with a soft edge.
// - The robot's own shadow: a soft capsule on the floor from under the robot (a disc of 210 mm up
//   to the camera's height) to where its top's shadow falls: from the lamp when it is on, else
//   from the room's light (then it falls short of the camera's view). It takes the same share of
//   all the light there (a simplification: the lamp's shadow should take only the lamp's).
// - The lamp's position and power: the lamp behind the station (Lighting::spot_intensity,
//   lighting.hpp) aimed at a floor point moved along and across the station's axis, standing
//   higher or lower, and brighter or dimmer. Its power is what moves with it: spot_intensity is the
//   light at the nominal aim point of the nominal lamp, so a lamp moved up or away lights its pool
//   more weakly (inverse square, cosine of incidence) and a scaled power scales all of its light
//   and its highlight. No lamp (spot_intensity 0), no change.

#include <array>
#include <cstdint>
#include <string_view>

#include <nlohmann/json.hpp>

namespace speedy::render {

enum class FloorTexture : std::uint8_t { kFlat = 0, kLinoleum = 1, kTiles = 2, kConcrete = 3 };

// "flat", "linoleum", "tiles", "concrete".
std::string_view floorTextureName(FloorTexture texture);

// One tape's colour change in HSV.
struct TapeColorShift {
  double hue_shift_deg = 0.0;
  double saturation_scale = 1.0;
  double value_scale = 1.0;

  bool operator==(const TapeColorShift&) const = default;
};

struct SceneRealism {
  // Floor texture. Contrast: the pattern's typical relative variation of the floor's brightness
  // (0: none). Tiles: edge length, grout line width and how much darker the grout is (0..1).
  FloorTexture floor_texture = FloorTexture::kFlat;
  double floor_contrast = 0.0;
  double tile_size_mm = 300.0;
  double grout_width_mm = 4.0;
  double grout_darkness = 0.35;
  std::uint64_t floor_seed = 0;  // the texture's pattern
  // Floor gloss: highlight strength (0: matt floor) and Blinn-Phong exponent.
  double floor_gloss = 0.0;
  double floor_shininess = 40.0;
  // Tape colour.
  TapeColorShift green_color;
  TapeColorShift yellow_color;
  // Tape wear. Scuffs: how many on each tape, their typical diameter, and how much of the tape's
  // colour is lost towards a dark grey in them (0..1); placed from wear_seed.
  int scuff_count = 0;
  double scuff_size_mm = 25.0;
  double scuff_strength = 0.5;
  std::uint64_t wear_seed = 0;
  // Torn corner of the green rectangle: the legs of the triangle cut off (0: none) and which
  // corner (0..3, as OrientedBox::corners()).
  double torn_corner_mm = 0.0;
  int torn_corner_index = 0;
  // A gap across the yellow strip: its length along the strip (0: none) and where its centre lies,
  // as a fraction of the strip's length from its start (at the green rectangle).
  double strip_gap_mm = 0.0;
  double strip_gap_position = 0.5;
  // Tape width: the strip's real width / the map's.
  double tape_width_scale = 1.0;
  // The green rectangle turned about its centre, degrees counter-clockwise.
  double green_rotation_deg = 0.0;
  // Shadows: darkness in the core (0: none, 0.9: 90 % of the light removed).
  double furniture_shadow_darkness = 0.0;
  double robot_shadow_darkness = 0.0;
  // The lamp: its floor aim point moved along the station's axis (positive: farther out from the
  // station, away from the contacts) and across it (positive: to the left of a robot driving into
  // the station); on a map without a station, along the map's x and y (the lamp hangs above its
  // aim point). Its height changed, and its power scaled.
  double lamp_aim_along_mm = 0.0;
  double lamp_aim_across_mm = 0.0;
  double lamp_height_offset_mm = 0.0;
  double lamp_power_scale = 1.0;

  bool operator==(const SceneRealism&) const = default;
};

// Every factor off: what SceneRealism{} renders.
bool isNominal(const SceneRealism& realism);

// Throws std::invalid_argument naming the first field outside what the renderer accepts.
void validate(const SceneRealism& realism);

// {"floor_texture":"flat","floor_contrast":0.0,...,"green_color":{"hue_shift_deg":0.0,...},...}:
// every field by its name above; the seeds as integers.
nlohmann::json toJson(const SceneRealism& realism);
// The inverse of toJson; missing keys keep their defaults. Throws std::invalid_argument on an
// unknown key, a value of the wrong type, or a value validate() refuses.
SceneRealism sceneRealismFromJson(const nlohmann::json& json);

// What a randomized trial draws from: each value uniformly within its range (a texture kind
// equally likely among the three).
struct SceneRealismRanges {
  // Assumed: visible but mild patterns (a few per cent of the brightness).
  double floor_contrast_min = 0.03;
  double floor_contrast_max = 0.10;
  // Assumed: typical floor tiles (300 mm, 12 in, the most common) and grout joints; the grout's
  // darkness too. No measurement of the lab's floor.
  double tile_size_min_mm = 200.0;
  double tile_size_max_mm = 600.0;
  double grout_width_min_mm = 2.0;
  double grout_width_max_mm = 6.0;
  double grout_darkness_min = 0.15;
  double grout_darkness_max = 0.45;
  // Assumed: from a waxed vinyl floor (strong) to a dull one; exponents of semi-gloss surfaces.
  double floor_gloss_min = 0.05;
  double floor_gloss_max = 0.5;
  double floor_shininess_min = 15.0;
  double floor_shininess_max = 80.0;
  // Assumed: the spread of "green" and "yellow" among vinyl floor-marking tapes of different
  // makers and batches, and fading.
  double tape_hue_shift_max_deg = 8.0;
  double tape_saturation_scale_min = 0.8;
  double tape_saturation_scale_max = 1.1;
  double tape_value_scale_min = 0.8;
  double tape_value_scale_max = 1.1;
  // Assumed: a few scuffs on each tape, a shoe sole's or wheel's mark.
  int scuff_count_min = 1;
  int scuff_count_max = 6;
  double scuff_size_min_mm = 10.0;
  double scuff_size_max_mm = 40.0;
  double scuff_strength_min = 0.2;
  double scuff_strength_max = 0.6;
  // Assumed: a corner torn off by a cleaning machine or a heel.
  double torn_corner_min_mm = 20.0;
  double torn_corner_max_mm = 80.0;
  // Assumed: a missing piece of strip up to two tape widths long, anywhere between 20 % and 80 %
  // of the way from the green rectangle to the station.
  double strip_gap_min_mm = 20.0;
  double strip_gap_max_mm = 100.0;
  double strip_gap_position_min = 0.2;
  double strip_gap_position_max = 0.8;
  // Issue 13: tape width +-10 %.
  double tape_width_error_max = 0.10;
  // Issue 13 ("a few degrees"): taped by hand.
  double green_rotation_max_deg = 3.0;
  // Assumed: diffuse ceiling light leaves soft shadows that take 15..50 % of the light.
  double furniture_shadow_darkness_min = 0.15;
  double furniture_shadow_darkness_max = 0.5;
  double robot_shadow_darkness_min = 0.15;
  double robot_shadow_darkness_max = 0.5;
  // Assumed: a floor lamp put back by hand after cleaning, turned a little, or a desk lamp on a
  // shelf of another height: its aim up to 300 mm off along and across, its head 200 mm higher or
  // lower (the nominal lamp stands 1.2 m high).
  double lamp_aim_offset_max_mm = 300.0;
  double lamp_height_offset_max_mm = 200.0;
  // Assumed: another bulb, or an aged one (a 40 W incandescent bulb gives about half the light of
  // a 60 W one: some 400 against 800 lumens in makers' tables).
  double lamp_power_scale_min = 0.6;
  double lamp_power_scale_max = 1.4;
};

// Throws std::invalid_argument naming the field when a range is reversed or out of what the
// renderer accepts.
void validate(const SceneRealismRanges& ranges);

// The factors, each switchable on its own (bits of a SceneRealismFactors mask).
enum class SceneRealismFactor : std::uint32_t {
  kFloorTexture = 1u << 0,
  kFloorGloss = 1u << 1,
  kTapeColor = 1u << 2,
  kTapeScuffs = 1u << 3,
  kTornCorner = 1u << 4,
  kStripGap = 1u << 5,
  kTapeWidth = 1u << 6,
  kGreenRotation = 1u << 7,
  kFurnitureShadows = 1u << 8,
  kRobotShadow = 1u << 9,
  kLampPosition = 1u << 10,
  kLampPower = 1u << 11,
};
using SceneRealismFactors = std::uint32_t;
inline constexpr SceneRealismFactors kNoSceneRealismFactors = 0;
inline constexpr SceneRealismFactors kAllSceneRealismFactors = 0xfffu;

constexpr SceneRealismFactors factorBit(SceneRealismFactor factor) {
  return static_cast<SceneRealismFactors>(factor);
}

// Every factor with its name ("floor_texture", ...), in bit order: for --realism options and the
// per-factor ablation table.
struct SceneRealismFactorName {
  SceneRealismFactor factor;
  std::string_view name;
};
extern const std::array<SceneRealismFactorName, 12> kSceneRealismFactorNames;

// One trial's values of the factors in `factors`, drawn from `ranges`; the others off. Each
// factor draws from its own stream (robot::makeRandomStream(seed, "scene-realism", bit index)), so
// a factor's value does not depend on which others are on, and the same seed gives the same draw.
SceneRealism sampleSceneRealism(const SceneRealismRanges& ranges, std::uint64_t seed,
                                SceneRealismFactors factors = kAllSceneRealismFactors);

}  // namespace speedy::render
