#include "light_sources.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "scene_mesh.hpp"
#include "speedy/robot/random_stream.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::render {

namespace {

using robot::kDegToRad;
// The lamp behind the station: its height, how far behind the contacts, and how far in front of
// them it is aimed.
constexpr double kLampHeightMm = 1200.0;
constexpr double kLampBehindBaseMm = 100.0;
constexpr double kLampAimAheadMm = 1000.0;
constexpr double kLampHeightNoDockMm = 2000.0;
// The inner, full-strength cone is this share of the cone's half-angle.
constexpr double kInnerConeShare = 0.75;
// A tungsten lamp seen by a camera white-balanced for the room: warmer (r, g, b).
constexpr std::array<double, 3> kLampTint = {1.0, 0.90, 0.72};

double smoothstep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// A furniture shadow's soft edge: a base plus a share of the object's height (the ceiling's
// light comes from a wide area, so the edge softens with the distance from the object).
constexpr double kFurniturePenumbraBaseMm = 40.0;
constexpr double kFurniturePenumbraPerHeight = 0.25;
// The sweep is sampled at this many steps to find a point's distance to it.
constexpr int kFurnitureSweepSteps = 8;

// Distance from `point` to the box (0 inside).
double distanceToBox(const world::OrientedBox& box, world::Point2 point) {
  const double c = std::cos(box.heading_deg * kDegToRad);
  const double s = std::sin(box.heading_deg * kDegToRad);
  const double dx = point.x_mm - box.center.x_mm;
  const double dy = point.y_mm - box.center.y_mm;
  const double u = std::max(0.0, std::abs(c * dx + s * dy) - box.length_mm / 2.0);
  const double v = std::max(0.0, std::abs(-s * dx + c * dy) - box.width_mm / 2.0);
  return std::hypot(u, v);
}

}  // namespace

SpotLamp spotLamp(const world::LabMap& map, const Lighting& lighting, const SceneRealism& realism) {
  // The nominal lamp and its aim point; then the lamp as it stands (the aim moved along and across
  // the station's axis, the lamp's height changed).
  std::array<double, 3> lamp;
  std::array<double, 3> aim;
  std::array<double, 2> along;   // unit, on the floor (SceneRealism::lamp_aim_along_mm)
  std::array<double, 2> across;  // unit, on the floor (SceneRealism::lamp_aim_across_mm)
  if (map.dock) {
    const robot::Pose2D& contact = map.dock->contact_pose;
    const double c = std::cos(contact.heading_deg * kDegToRad);
    const double s = std::sin(contact.heading_deg * kDegToRad);
    // The docked robot faces the station: "behind the station" is further along that heading.
    const double behind_mm = map.dock->base_depth_mm + kLampBehindBaseMm;
    lamp[0] = contact.x_mm + c * behind_mm;
    lamp[1] = contact.y_mm + s * behind_mm;
    lamp[2] = kLampHeightMm;
    aim[0] = contact.x_mm - c * kLampAimAheadMm;
    aim[1] = contact.y_mm - s * kLampAimAheadMm;
    aim[2] = 0.0;
    // Out from the station, and to the left of a robot driving in (heading c, s).
    along = {-c, -s};
    across = {-s, c};
  } else {
    const FloorBounds bounds = labBounds(map);
    lamp[0] = aim[0] = (bounds.min.x_mm + bounds.max.x_mm) / 2.0;
    lamp[1] = aim[1] = (bounds.min.y_mm + bounds.max.y_mm) / 2.0;
    lamp[2] = kLampHeightNoDockMm;
    aim[2] = 0.0;
    along = {1.0, 0.0};
    across = {0.0, 1.0};
  }
  const auto distanceTo = [](const std::array<double, 3>& from, const std::array<double, 3>& to) {
    const double d[3] = {to[0] - from[0], to[1] - from[1], to[2] - from[2]};
    return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  };
  // The power: the nominal lamp's light at its aim point is spot_intensity (times the power
  // scale), wherever the lamp really stands.
  const double nominal_distance_mm = distanceTo(lamp, aim);
  const double nominal_cos_incidence = lamp[2] / nominal_distance_mm;  // floor normal up
  const double scale = lighting.spot_intensity * realism.lamp_power_scale * nominal_distance_mm *
                       nominal_distance_mm / nominal_cos_incidence;
  for (int i = 0; i < 2; ++i) {
    aim[i] += along[i] * realism.lamp_aim_along_mm + across[i] * realism.lamp_aim_across_mm;
  }
  if (!map.dock) {
    lamp[0] = aim[0];
    lamp[1] = aim[1];
  }
  lamp[2] += realism.lamp_height_offset_mm;
  const double distance_mm = distanceTo(lamp, aim);
  SpotLamp spot{};
  spot.tint = kLampTint;
  for (int i = 0; i < 3; ++i) {
    spot.position_mm[i] = lamp[i];
    spot.direction[i] = (aim[i] - lamp[i]) / distance_mm;
  }
  spot.scale = scale;
  spot.cos_outer = std::cos(lighting.spot_cone_deg * kDegToRad);
  spot.cos_inner = std::cos(lighting.spot_cone_deg * kInnerConeShare * kDegToRad);
  return spot;
}

std::array<double, 3> spotLight(const SpotLamp& lamp, world::Point2 point) {
  const double to_point[3] = {point.x_mm - lamp.position_mm[0], point.y_mm - lamp.position_mm[1],
                              -lamp.position_mm[2]};
  const double distance2 =
      to_point[0] * to_point[0] + to_point[1] * to_point[1] + to_point[2] * to_point[2];
  const double distance = std::sqrt(distance2);
  const double cos_axis = (to_point[0] * lamp.direction[0] + to_point[1] * lamp.direction[1] +
                           to_point[2] * lamp.direction[2]) /
                          distance;
  const double cone = smoothstep(lamp.cos_outer, lamp.cos_inner, cos_axis);
  const double cos_incidence = std::max(0.0, -to_point[2] / distance);  // floor normal up
  const double light = lamp.scale * cone * cos_incidence / distance2;
  return {light * lamp.tint[0], light * lamp.tint[1], light * lamp.tint[2]};
}

std::vector<ShadowPatch> shadowPatches(const world::LabMap& map, const Lighting& lighting) {
  auto stream = robot::makeRandomStream(lighting.seed, "lighting-shadows");
  auto uniform = [&stream](double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(stream);
  };
  // Anchor points on the tape: along the yellow strip, and the green rectangle's centre.
  std::vector<world::Segment> tape;
  if (map.yellow) {
    tape.push_back({map.yellow->start, map.yellow->end});
  }
  if (map.green) {
    tape.push_back({map.green->area.center, map.green->area.center});
  }
  const FloorBounds bounds = labBounds(map);
  std::vector<ShadowPatch> patches;
  for (int i = 0; i < lighting.shadow_count; ++i) {
    // Every draw is made for every patch, so the layout of patch i does not depend on the map.
    const bool near_tape = uniform(0.0, 1.0) < 0.5;
    const double along = uniform(0.0, 1.0);
    const double tape_choice = uniform(0.0, 1.0);
    const double offset_x = uniform(-300.0, 300.0);
    const double offset_y = uniform(-300.0, 300.0);
    const double free_x = uniform(bounds.min.x_mm, bounds.max.x_mm);
    const double free_y = uniform(bounds.min.y_mm, bounds.max.y_mm);
    ShadowPatch patch;
    patch.radius_x_mm = lighting.shadow_size_mm / 2.0 * uniform(0.7, 1.3);
    patch.radius_y_mm = lighting.shadow_size_mm / 2.0 * uniform(0.4, 1.0);
    patch.heading_deg = uniform(0.0, 180.0);
    patch.darkness = lighting.shadow_darkness * uniform(0.8, 1.0);
    if (near_tape && !tape.empty()) {
      const auto index =
          std::min(tape.size() - 1, static_cast<std::size_t>(tape_choice * tape.size()));
      const world::Segment& anchor = tape[index];
      patch.center = {anchor.a.x_mm + along * (anchor.b.x_mm - anchor.a.x_mm) + offset_x,
                      anchor.a.y_mm + along * (anchor.b.y_mm - anchor.a.y_mm) + offset_y};
    } else {
      patch.center = {free_x, free_y};
    }
    patches.push_back(patch);
  }
  return patches;
}

std::vector<FurnitureShadow> furnitureShadows(const world::LabMap& map, double darkness) {
  std::vector<FurnitureShadow> shadows;
  if (darkness <= 0.0) {
    return shadows;
  }
  const auto add = [&](const world::OrientedBox& footprint, double height_mm) {
    if (height_mm <= 0.0 || footprint.length_mm <= 0.0 || footprint.width_mm <= 0.0) {
      return;
    }
    FurnitureShadow shadow;
    shadow.footprint = footprint;
    shadow.offset = {-kRoomLightDirection[0] / kRoomLightDirection[2] * height_mm,
                     -kRoomLightDirection[1] / kRoomLightDirection[2] * height_mm};
    shadow.penumbra_mm = kFurniturePenumbraBaseMm + kFurniturePenumbraPerHeight * height_mm;
    shadow.darkness = darkness;
    const double reach_mm =
        std::hypot(footprint.length_mm, footprint.width_mm) / 2.0 + shadow.penumbra_mm;
    shadow.min = {footprint.center.x_mm + std::min(0.0, shadow.offset.x_mm) - reach_mm,
                  footprint.center.y_mm + std::min(0.0, shadow.offset.y_mm) - reach_mm};
    shadow.max = {footprint.center.x_mm + std::max(0.0, shadow.offset.x_mm) + reach_mm,
                  footprint.center.y_mm + std::max(0.0, shadow.offset.y_mm) + reach_mm};
    shadows.push_back(shadow);
  };
  for (const world::BoxObstacle& obstacle : map.obstacles) {
    add(obstacle.footprint, obstacle.height_mm);
  }
  for (const world::Distractor& distractor : map.distractors) {
    add(distractor.footprint, distractor.height_mm);
  }
  return shadows;
}

double furnitureTransmission(const FurnitureShadow& shadow, world::Point2 point) {
  if (point.x_mm < shadow.min.x_mm || point.x_mm > shadow.max.x_mm ||
      point.y_mm < shadow.min.y_mm || point.y_mm > shadow.max.y_mm) {
    return 1.0;
  }
  double distance_mm = std::numeric_limits<double>::infinity();
  for (int step = 0; step <= kFurnitureSweepSteps; ++step) {
    const double t = static_cast<double>(step) / kFurnitureSweepSteps;
    const world::Point2 moved{point.x_mm - t * shadow.offset.x_mm,
                              point.y_mm - t * shadow.offset.y_mm};
    distance_mm = std::min(distance_mm, distanceToBox(shadow.footprint, moved));
  }
  return 1.0 - shadow.darkness * (1.0 - smoothstep(0.0, shadow.penumbra_mm, distance_mm));
}

double shadowTransmission(const ShadowPatch& patch, world::Point2 point) {
  const double c = std::cos(patch.heading_deg * kDegToRad);
  const double s = std::sin(patch.heading_deg * kDegToRad);
  const double dx = point.x_mm - patch.center.x_mm;
  const double dy = point.y_mm - patch.center.y_mm;
  const double u = (c * dx + s * dy) / patch.radius_x_mm;
  const double v = (-s * dx + c * dy) / patch.radius_y_mm;
  // Full darkness inside half the radius, a soft penumbra out to the edge.
  return 1.0 - patch.darkness * (1.0 - smoothstep(0.5, 1.0, std::sqrt(u * u + v * v)));
}

}  // namespace speedy::render
