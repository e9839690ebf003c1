#pragma once
// The three controller profiles and every setting in which they differ.
//
// `seed` reproduces the original navigation program (the report's appendix A) as it ran under ARIA:
// the cycle chained to the 100 ms status packets (the report's setCycleTime(300) did not slow it,
// SPEC section 4), 20 deg/s maximum rotational velocity, and every quirk of the listing.
// `improved` (the default) is what the report's text describes, with the quirks fixed and every
// phase bounded. Both use the same actions, constants and priorities; only the settings below
// differ.
//
// | # | Setting                     | seed (the listing)                      | improved                                  | Why |
// |---|-----------------------------|-----------------------------------------|-------------------------------------------|-----|
// | 1 | integer_lost_speed          | (counter/20)*100 in int: 0 at once      | counter*100/20: 95, 90, ... 5             | SPEC 4 quirk 1; the text says the robot slows gradually (same in KeepYellow, *80). |
// | 2 | lost_falls_through_to_near  | LOST_TEMP has no break: a reacquisition | a re-acquisition only resumes GO          | SPEC 4 quirk 2: with the fall-through, 30 re-acquisitions start the alignment far from the rectangle. |
// |   |                             | counts a near cycle, commands 80/0      |                                           | |
// | 3 | pan_after_green_lost        | not set (the code forgets it)           | green lost for good requests the pan      | SPEC 4 quirk 3: the text says it does; the green was just in view, a pan finds it again. |
// | 4 | dock_needs_yellow_evidence  | both motors stalled = docked            | both stalled while following the strip    | SPEC 4 quirk 4: a stall against anything while following was a false "docked". Without the |
// |   | dock_evidence_cycles        |                                         | and seen centred (abs(x) < 20) within the| evidence the attempt fails (retry with a pan; StallRecover is back on in the search). The |
// |   |                             |                                         | last 20 cycles; checked also while lost   | window covers LOST_TEMP: the strip may leave the bottom band just before the end stops. |
// | 5 | vision_freshness_limit_s    | no age: a frozen vision looks like a    | older than 0.5 s = not seen; from 0.25 s  | SPEC 4 quirk 5: data with no age cannot be trusted; a blind robot must not keep driving. |
// |   | vision_slowdown_start_s     | landmark that stays put                 | a limiter (StaleVisionGuard) ramps the    | |
// |   |                             |                                         | speed limit down, at 0.5 s it stops       | |
// | 6 | reset_on_activation         | state kept from the previous visit:     | each action starts fresh when activated   | Found in the listing (not in SPEC's list): GoToGreen stays LOST_TEMP after losing the green |
// |   |                             | GoToGreen re-enters in LOST_TEMP, its   |                                           | for good, so its next visit starts with a fall-through near cycle; SearchYellow stays in |
// |   |                             | near count never resets; SearchYellow   |                                           | STOP_BEFORE_KEEP, so its second visit follows the strip without aligning first. |
// |   |                             | re-enters in STOP_BEFORE_KEEP           |                                           | |
// | 7 | shared_vision_buffer        | one reply buffer for both landmarks     | each action reads its own landmark        | An action activated in the same cycle (ARIA fires it at once) reads the other landmark's |
// |   |                             |                                         |                                           | reply: SearchYellow's first cycle takes the green centroid's x for the strip's. |
// | 8 | literal_arithmetic          | int division in the heading corrections | exact corrections; y == 220 is "go"       | The listing's C arithmetic truncates (160-x)/10 and -x/5 (dead bands of +-9 px and +-4) and |
// |   |                             | and y == 220 commands nothing           |                                           | handles neither y > 220 nor y < 220 when y == 220 (ARIA then keeps the last command). |
// | 9 | search_timeout_s            | unbounded                               | 1200 s of searching: give up              | Every phase bounded in time (as Nav2's docking server bounds its phases). |
// |   | approach_timeout_s          | unbounded                               | 60 s reaching the green: back to search   | The camera sees 1.6 m ahead: at 100 mm/s the approach takes ~15 s. |
// |   | follow_timeout_s            | unbounded                               | 60 s following the strip: retry           | The strip is 138 cm long: at 80 mm/s ~17 s (a one-side stall on a guide can hold it forever). |
// |   | max_retries                 | unbounded                               | 10 failed attempts, then give up          | A bounded number of retries, then the `gave_up` outcome. Searching |
// |   |                             |                                         | (search: 1200 s; approaches lost: no retry)| is bounded at twice a batch trial's 10 minutes. |
// |10 | search_limit_cycles         | 100 cycles of alignment rotation        | a full turn + 40 cycles, turning towards  | 100 cycles at 20 deg/s turn 200 deg at most: a robot reaching the rectangle |
// |   | search_turns_towards_strip  | always -10 deg a cycle                  | the side the strip was last seen on; seen | from the far side never saw the strip. A gap in the tape where the band looks |
// |   | align_across_unseen_centre  |                                         | on both sides but never centred: turn to  | from the rectangle shows the strip only at the band's sides (farther floor): |
// |   |                             |                                         | the heading between the two sightings     | the turn swung across it until the limit. |
// |11 | pan_cycles                  | 80 (160 deg)                            | a full turn + 20 cycles                   | The recovery pan should look all around. |
// |12 | wander_velocity_mm_s        | 120 mm/s                                | 350 mm/s (Pioneer 1 max 400)              | Batch trials: at 120 mm/s the search took most of the 10 minutes; the camera's 1.5 m range |
// |   | turn_away_min/max_deg       | none: leaves walls at AvoidFront's 15   | after an avoidance, 0..90 deg more        | and 10 Hz vision leave time to stop. Turn-aways stop wall-following loops. |
// |13 | false_green_strikes/...     | a green box is approached forever       | 2 approaches lost at one place (800 mm):  | The green storage box, cut by the image's top border, has the tape's floor footprint; up |
// |   |                             |                                         | green there is ignored for 180 s          | close it is too large and is lost. Measured: 93 % -> 98.5 % docked (200 trials). |
// |14 | seek_unseen_floor           | no memory: a random walk                | a coverage map in odometry: turn-aways    | Random walks kept the robot in one part of the room for minutes. Measured on the first |
// |   |                             |                                         | and a review every metre head for floor   | 400 trials of seed 2026: 98.0 % -> 99.8 % docked, median time to dock 96 s -> 68 s. |
// |   |                             |                                         | not yet seen, clear by sonar              | |
//
// `navigate` is `improved` with map_navigation on (15): the robot localizes on the lab map, drives a
// planned path to a staging pose in front of the green rectangle and the improved approach,
// alignment and strip-following take over there (nav/map_navigator.hpp); while it is not localized
// it searches as the improved profile does. An approach or attempt that fails with the place known
// returns to the staging pose instead of the pan, and the alignment first turns the way the map
// shows the strip. It also drives the approach and the strip following faster (17), which it
// mostly starts at the staging pose, square to the strip (the navigator's [controller.navigate]
// keys).
//
// Unchanged in both: priorities, the report's constants, which helpers each state switches on and
// off, the 20 deg/s rotational limit, the ARIA resolver and the StallRecover / AvoidFront
// algorithms. The alignment failing still returns to the search without a pan, as in the listing.

#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "speedy/controller/docking_constants.hpp"

namespace speedy::controller {

// A bound that never binds.
inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

enum class Profile { kSeed, kImproved, kNavigate };

// "seed", "improved" or "navigate"; throws std::invalid_argument naming the bad value and the valid
// ones.
Profile parseProfile(std::string_view name);
std::string toString(Profile profile);

struct ProfileSettings {
  // 1. Lost-landmark speed computed as (counter / 20) * vel in integers.
  bool integer_lost_speed = true;
  // 2. GoToGreen's LOST_TEMP case falls through into NEAR on a re-acquisition.
  bool lost_falls_through_to_near = true;
  // 3. Losing the green landmark for good requests the recovery pan.
  bool pan_after_green_lost = false;
  // 4. Docking needs the strip seen centred within the last dock_evidence_cycles cycles.
  bool dock_needs_yellow_evidence = false;
  int dock_evidence_cycles = 20;
  // 5. Observations older than this (s, on the status clock) count as not seen; infinity: no limit.
  //    From vision_slowdown_start_s the speed limit ramps from stale_reference_vel_mm_s to 0.
  double vision_freshness_limit_s = kUnbounded;
  double vision_slowdown_start_s = kUnbounded;
  double stale_reference_vel_mm_s = 150.0;
  // 6. Each docking action resets its state when activated.
  bool reset_on_activation = false;
  // 7. One shared reply buffer for both landmarks (the listing's values_BUFFER).
  bool shared_vision_buffer = true;
  // 8. The listing's C arithmetic: truncating heading corrections, nothing commanded at y == 220.
  bool literal_arithmetic = true;
  // 9. Phase bounds (s on the status clock) and retries; infinity / empty: unbounded. The search
  //    runs from the start (or a failed attempt) until the rectangle is reached, its approaches
  //    that lost the green included. Losing the green during an approach counts as a retry only
  //    with approach_failure_is_retry.
  double search_timeout_s = kUnbounded;
  double approach_timeout_s = kUnbounded;
  double follow_timeout_s = kUnbounded;
  std::optional<int> max_retries;
  bool approach_failure_is_retry = true;
  // 10. Alignment: rotation cycles before it fails (the listing's SEARCH_LIMIT), and whether the
  //     rotation turns towards the side the strip was last seen on (else always kSearchAngle).
  int search_limit_cycles = kSearchLimit;
  bool search_turns_towards_strip = false;
  //     And whether a strip seen on one side of the band, then on the other within the band's
  //     view of turn, without a sighting in the tolerance between, is aligned to by turning back
  //     to the heading between the two (a gap in the tape under the band, or frames lost there).
  bool align_across_unseen_centre = false;
  // 11. Cycles of the recovery pan (the listing's STOP_ROTATION).
  int pan_cycles = kStopRotation;
  // 12. Wandering: its speed; when a turn of a higher priority (AvoidFront, StallRecover) ends, a
  //     turn-away on by a random turn_away_min..max_deg the same way (max 0: none), so that the
  //     robot leaves a wall at a new angle instead of sliding along it.
  double wander_velocity_mm_s = kWanderVelocity;
  double turn_away_min_deg = 0.0;
  double turn_away_max_deg = 0.0;
  // 13. A place (odometry frame) where false_green_strikes approaches lost the green (0: never
  //     judged) holds a distractor, not the rectangle: for false_green_memory_s after the last loss
  //     the search ignores green seen within false_green_radius_mm of it. Reaching the rectangle
  //     there clears the place.
  int false_green_strikes = 0;
  double false_green_radius_mm = 0.0;
  double false_green_memory_s = 0.0;
  // 14. The wander remembers (coverage_map.hpp, odometry frame) the floor the camera has seen and
  //     the sonar's obstacles; a turn-away heads for unseen floor, and every kCourseReviewEveryMm of
  //     wander the course changes when another brings kCourseReviewMarginCells more unseen cells.
  bool seek_unseen_floor = false;
  // 15. Navigate on the lab map (ControllerConfig::map): Monte Carlo localization, a planned path
  //     to a staging pose in front of the green rectangle, the search only while not localized.
  bool map_navigation = false;
  // 16. Following: the strip out of view, the robot keeps the follower's speed and its heading
  //     for this far (odometry) before the listing's slowing down (0: at once, as the listing), so
  //     that a gap in the tape (a worn or torn-off piece) is crossed.
  double strip_gap_bridge_mm = 0.0;
  // 17. Speeds of the approach to the green (GoToGreen's GO, the listing's GO_VELOCITY) and of the
  //     strip following (KeepYellow, KEEP_VELOCITY); the lost-landmark slowing down starts from
  //     them. The final approach onto the rectangle keeps NEAR_VELOCITY: its 30 cycles place the
  //     robot over the rectangle for the alignment.
  int approach_vel_mm_s = kGoVelocity;
  int follow_vel_mm_s = kKeepVelocity;
  // The absolute maximum rotational velocity (the report's setAbsoluteMaxRotVel(20)).
  double max_rot_vel_deg_s = 20.0;
};

// The settings of `profile`, as in the table above.
ProfileSettings settingsFor(Profile profile);

}  // namespace speedy::controller
