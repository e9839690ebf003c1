#pragma once
// Where the Lighting's floor effects fall in a given lab: the lamp behind the docking station and
// the shadow patches. Pure geometry and arithmetic, no GL, so it can be tested alone.

#include <array>
#include <vector>

#include "speedy/render/lighting.hpp"
#include "speedy/render/scene_realism.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::render {

// The room's light: one directional light from above and a little to one side (towards the light,
// not normalised; see lab_renderer.cpp for its shading).
inline constexpr std::array<double, 3> kRoomLightDirection = {-0.35, -0.25, 0.90};

struct SpotLamp {
  std::array<double, 3> position_mm;
  std::array<double, 3> direction;  // unit, the cone's axis
  // Extra light on the floor = scale * cone(angle off the axis) * cos(incidence) / distance^2, as a
  // multiple of the nominal light; the scale makes it Lighting::spot_intensity at the aim point of
  // the nominal lamp (times SceneRealism::lamp_power_scale).
  double scale;
  double cos_outer;  // cone edge: no light beyond
  double cos_inner;  // full strength inside this
  // The lamp is a tungsten bulb: its light is warmer than the room's (r, g, b weights).
  std::array<double, 3> tint;
};

// The lamp for `lighting` in `map` (see Lighting::spot_intensity for where it stands), moved and
// of the power `realism` says (SceneRealism::lamp_*; the default is the nominal lamp).
SpotLamp spotLamp(const world::LabMap& map, const Lighting& lighting,
                  const SceneRealism& realism = {});

// The lamp's extra light on the floor at `point`, per channel (0 where it does not reach).
std::array<double, 3> spotLight(const SpotLamp& lamp, world::Point2 point);

// One soft dark patch on the floor: an ellipse, fully dark inside half its radii, fading to
// nothing at its edge.
struct ShadowPatch {
  world::Point2 center;
  double radius_x_mm;
  double radius_y_mm;
  double heading_deg;
  double darkness;  // 0..1 of the light removed inside the core
};

// The patches of `lighting` (count, size, darkness; placed from lighting.seed): about half of them
// near the tape when the map has any, the rest anywhere within the map bounds.
std::vector<ShadowPatch> shadowPatches(const world::LabMap& map, const Lighting& lighting);

// The share of the light a patch lets through at `point`: 1 - darkness in its core, 1 outside.
double shadowTransmission(const ShadowPatch& patch, world::Point2 point);

// The shadow of one standing object (SceneRealism::furniture_shadow_darkness) under the room's
// light: its footprint swept along `offset` (away from the light, by its height), fully dark
// inside, fading to nothing over `penumbra_mm` outside.
struct FurnitureShadow {
  world::OrientedBox footprint;
  world::Point2 offset;  // mm
  double penumbra_mm;
  double darkness;
  world::Point2 min;  // the box beyond which it does not reach
  world::Point2 max;
};

// The shadows of `map`'s obstacles and standing distractors; none when `darkness` is 0.
std::vector<FurnitureShadow> furnitureShadows(const world::LabMap& map, double darkness);

// The share of the light a furniture shadow lets through at `point`.
double furnitureTransmission(const FurnitureShadow& shadow, world::Point2 point);

}  // namespace speedy::render
