#pragma once
// The light in the lab and the webcam's image effects: what the report says broke its vision
// (shadows hid the yellow strip, a lamp behind the station was kept on, other objects looked like
// the landmarks). Every effect is off by default; what is left is the plain lab light: an ambient
// term plus one directional light from above, scaled so that a horizontal surface shows exactly its
// own colour (a vertical face is a little darker or brighter depending on which way it faces).
//
// Randomness: shadow placement and the sensor noise come only from `seed` (and the frame index for
// the noise), through robot::deriveSeed, so the same Lighting renders the same image bit for bit.

#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace speedy::render {

// The global exposure validate(Lighting) accepts (pixels saturate at 255).
inline constexpr double kMinBrightness = 0.3;
inline constexpr double kMaxBrightness = 2.0;

struct Lighting {
  // Global exposure: 1 = nominal. Accepted range kMinBrightness..kMaxBrightness.
  double brightness = 1.0;
  // The lamp behind the docking station (SPEC section 1): extra light at the centre of its pool on
  // the floor, as a multiple of the nominal light (the pool's centre is up to twice as bright).
  // 0 = off. Range 0..1. The lamp stands behind the station, 1.2 m high, aimed at the floor 1 m in
  // front of the contacts; on a map without a station it hangs 2 m above the middle of the map,
  // pointing down. Its light is warmer than the room's. It lights what lies flat on the floor
  // (floor, tape, floor mats), not the sides of standing objects (a simplification).
  double spot_intensity = 0.0;
  // Half-angle of the lamp's cone; its edge is soft over the outer quarter. Range 5..80 degrees.
  double spot_cone_deg = 35.0;
  // Soft dark patches on the floor (shadows of people and furniture): how many, how dark in their
  // core (0 = no effect, 0.9 = 90 % of the light removed) and their typical diameter. About half of
  // them lie near the tape (the landmarks), the rest anywhere on the map. They darken what lies
  // flat on the floor. Ranges: count 0..16, darkness 0..0.9, size 100..3000 mm.
  int shadow_count = 0;
  double shadow_darkness = 0.5;
  double shadow_size_mm = 500.0;
  // White balance shift: -1 = cold (bluish, daylight on an indoor balance), +1 = warm (orange,
  // tungsten). Channel gains (r, g, b) = (1 + 0.25 t, 1 + 0.03 t, 1 - 0.30 t). Range -1..1.
  double temperature_shift = 0.0;
  // Sensor noise: standard deviation of the additive per-pixel, per-channel noise in 8-bit levels
  // (approximately Gaussian, new every frame). 0 = off. Range 0..40.
  double noise_sigma = 0.0;
  // Mild lens blur: Gaussian sigma in pixels, 0 = off. Range 0..3.
  double blur_sigma_px = 0.0;
  std::uint64_t seed = 0;

  bool operator==(const Lighting&) const = default;
};

// Throws std::invalid_argument naming the first field outside its range.
void validate(const Lighting& lighting);

// What randomLighting() draws from: uniform ranges (min..max, inclusive of min) and the
// probability that each optional effect is on. The configuration file's [lighting] section.
struct RandomLightingRanges {
  double brightness_min = 0.4;
  double brightness_max = 1.6;
  double temperature_shift_min = -0.6;
  double temperature_shift_max = 0.6;
  double spot_probability = 0.5;
  double spot_intensity_min = 0.2;
  double spot_intensity_max = 0.8;
  double spot_cone_min_deg = 25.0;
  double spot_cone_max_deg = 45.0;
  double shadow_probability = 0.5;
  int shadow_count_min = 1;
  int shadow_count_max = 5;
  double shadow_darkness_min = 0.3;
  double shadow_darkness_max = 0.75;
  double shadow_size_min_mm = 250.0;
  double shadow_size_max_mm = 900.0;
  double noise_probability = 0.8;
  double noise_sigma_min = 1.0;
  double noise_sigma_max = 8.0;
  double blur_probability = 0.3;
  double blur_sigma_min_px = 0.5;
  double blur_sigma_max_px = 1.2;
};

// A random lighting for trial `index` of run `seed` (stream "lighting"), drawn from `ranges`; with
// the defaults: brightness 0.4..1.6, temperature -0.6..0.6, and each with its own probability the
// lamp (1/2, intensity 0.2..0.8), shadows (1/2, 1..5 patches), noise (4/5, sigma 1..8) and blur
// (3/10, sigma 0.5..1.2). The same (seed, index, ranges) always gives the same Lighting. Each min
// must not exceed its max.
Lighting randomLighting(std::uint64_t seed, std::uint64_t index,
                        const RandomLightingRanges& ranges = {});

// {"brightness":1.0,"spot_intensity":0.0,...,"seed":0}: every field, by its name above.
nlohmann::json toJson(const Lighting& lighting);
// The inverse of toJson; missing keys keep their defaults. Throws std::invalid_argument on an
// unknown key, a value of the wrong type or out of range.
Lighting lightingFromJson(const nlohmann::json& json);

// Parses the `--light` option:
//   "nominal"                      the defaults (seed = default_seed),
//   "random" or "random:INDEX"     randomLighting(default_seed, INDEX, ranges) (INDEX 0 when
//                                  omitted),
//   "key=value,key=value,..."      the defaults with the named fields set; keys are toJson's.
// Throws std::invalid_argument with a message naming the bad key or value.
Lighting parseLighting(std::string_view spec, std::uint64_t default_seed = 0,
                       const RandomLightingRanges& ranges = {});

// A short human-readable summary ("brightness=1.2 spot=0.8 shadows=3 ..."), only non-default
// fields; "nominal" when every field is at its default (the seed aside).
std::string describe(const Lighting& lighting);

}  // namespace speedy::render
