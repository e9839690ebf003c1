#include "speedy/controller/profiles.hpp"

#include <stdexcept>

namespace speedy::controller {

Profile parseProfile(std::string_view name) {
  if (name == "seed") return Profile::kSeed;
  if (name == "improved") return Profile::kImproved;
  if (name == "navigate") return Profile::kNavigate;
  throw std::invalid_argument("unknown controller profile '" + std::string(name) +
                              "' (expected 'seed', 'improved' or 'navigate')");
}

std::string toString(Profile profile) {
  switch (profile) {
    case Profile::kSeed: return "seed";
    case Profile::kImproved: return "improved";
    case Profile::kNavigate: return "navigate";
  }
  return "unknown";
}

ProfileSettings settingsFor(Profile profile) {
  ProfileSettings settings;  // the defaults are the listing's
  if (profile == Profile::kSeed) return settings;
  settings.integer_lost_speed = false;
  settings.lost_falls_through_to_near = false;
  settings.pan_after_green_lost = true;
  settings.dock_needs_yellow_evidence = true;
  settings.dock_evidence_cycles = 20;
  settings.vision_freshness_limit_s = 0.5;
  settings.vision_slowdown_start_s = 0.25;
  settings.reset_on_activation = true;
  settings.shared_vision_buffer = false;
  settings.literal_arithmetic = false;
  // Square to the strip within about 2 deg while following, 300 mm driven blind drift about 10 mm
  // sideways: the strip beyond the gap corrects that, and the dock's guides take it at the end.
  settings.strip_gap_bridge_mm = 300.0;
  settings.search_timeout_s = kImprovedSearchTimeoutS;
  settings.approach_timeout_s = 60.0;
  settings.follow_timeout_s = 60.0;
  settings.max_retries = kImprovedMaxRetries;
  settings.approach_failure_is_retry = false;
  settings.search_limit_cycles = kImprovedSearchLimit;
  settings.search_turns_towards_strip = true;
  settings.align_across_unseen_centre = true;
  settings.pan_cycles = kImprovedPanCycles;
  settings.wander_velocity_mm_s = kImprovedWanderVelocity;
  settings.turn_away_min_deg = kImprovedTurnAwayMinDeg;
  settings.turn_away_max_deg = kImprovedTurnAwayMaxDeg;
  settings.false_green_strikes = kImprovedFalseGreenStrikes;
  settings.false_green_radius_mm = kImprovedFalseGreenRadiusMm;
  settings.false_green_memory_s = kImprovedFalseGreenMemoryS;
  settings.seek_unseen_floor = true;
  settings.map_navigation = profile == Profile::kNavigate;
  return settings;
}

}  // namespace speedy::controller
