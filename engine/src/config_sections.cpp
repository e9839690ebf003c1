// The one table of the configuration file: every section and key, the member it sets, its range,
// unit and comment (config_schema.hpp explains the form). The defaults are not here: they are the
// parameter structs' own.

#include <string>

#include "speedy/engine/config_schema.hpp"

namespace speedy::engine {

namespace {

constexpr double kInf = kConfigInfinity;
constexpr double kBandRows = robot::kBottomBandRows;
constexpr double kImagePixels = double{robot::kImageWidthPx} * robot::kImageHeightPx;
constexpr double kBandPixels = kBandRows * robot::kImageWidthPx;

// The tables: one entry per key, its comment on the next line when the line would be long.
// clang-format off

using Robot = robot::Pioneer1Params;
const ConfigKey<Robot> kRobotKeys[] = {
    {"radius_mm", &Robot::radius_mm, {1, 2000}, "mm", "Radius of the circle around the body."},
    {"width_mm", &Robot::width_mm, {21, 2000}, "mm", "Body width (footprint box)."},
    {"length_mm", &Robot::length_mm, {21, 2000}, "mm", "Body length (footprint box)."},
    {"wheel_track_mm", &Robot::wheel_track_mm, {1, 2000}, "mm",
     "Distance between the drive wheels' contact points (assumed: not in ARIA's tables)."},
    {"max_vel_mm_s", &Robot::max_vel_mm_s, {1, 3000}, "mm/s", "Top translational speed."},
    {"max_rot_vel_deg_s", &Robot::max_rot_vel_deg_s, {1, 720}, "deg/s", "Top rotational speed."},
    {"trans_accel_mm_s2", &Robot::trans_accel_mm_s2, {1, 10000}, "mm/s^2",
     "Firmware acceleration ramp (assumed: the P2OS default)."},
    {"trans_decel_mm_s2", &Robot::trans_decel_mm_s2, {1, 10000}, "mm/s^2", "Deceleration ramp."},
    {"rot_accel_deg_s2", &Robot::rot_accel_deg_s2, {1, 3600}, "deg/s^2", "Rotational ramp up."},
    {"rot_decel_deg_s2", &Robot::rot_decel_deg_s2, {1, 3600}, "deg/s^2", "Rotational ramp down."},
    {"angle_conv_rad", &Robot::angle_conv_rad, {1e-6, 1}, "rad",
     "Per protocol angle unit (ARIA pion1m: 2 pi / 1024)."},
    {"dist_conv_mm", &Robot::dist_conv_mm, {1e-6, 100}, "mm", "Per odometry unit (ARIA pion1m)."},
    {"vel_conv_mm_s", &Robot::vel_conv_mm_s, {1e-6, 100}, "mm/s",
     "Per wheel-velocity unit (ARIA pion1m)."},
    {"range_conv_mm", &Robot::range_conv_mm, {1e-6, 100}, "mm",
     "Per sonar range unit (ARIA pion1m)."},
    {"diff_conv", &Robot::diff_conv, {1e-9, 1}, "", "ARIA's DiffConvFactor (pion1m: 1/300)."},
    {"sonar_max_range_mm", &Robot::sonar_max_range_mm, {100, 20000}, "mm",
     "ARIA ignores sonar readings at or beyond this range."},
    {"status_cycle_s", &Robot::status_cycle_s, {0.01, 1}, "s",
     "One status packet (SIP) every this long."},
    {"watchdog_s", &Robot::watchdog_s, {0.1, 60}, "s",
     "The motors stop after this long without a client command."},
};

using Detector = controller::vision::DetectorParams;
const ConfigKey<Detector> kDetectorKeys[] = {
    {"floor_colour", &Detector::floor_color, {1, 255}, "8-bit levels",
     "The floor's colour in the light the tape colours (the map's, or *_tape_colour) are given "
     "for."},
    {"min_saturation_share", &Detector::min_saturation_share, {0, 1}, "",
     "A tape pixel keeps at least this share of its tape's expected saturation (glare, blur)."},
    {"green_min_level_fraction", &Detector::green_min_level_fraction, {0, 1}, "",
     "Green: the green level at least this fraction of the frame's mean level."},
    {"green_hue_warm_tolerance", &Detector::green_hue_warm_tolerance, {0, 10}, "",
     "A green blob's hue (b - r) / (g - r) at least the map's green tape's minus this."},
    {"green_hue_cold_tolerance", &Detector::green_hue_cold_tolerance, {0, 10}, "",
     "... and at most the map's green tape's plus this."},
    {"tape_hue_uncertainty_deg", &Detector::tape_hue_uncertainty_deg, {0, controller::vision::kMaxTapeHueUncertaintyDeg}, "deg",
     "How far the real tape's hue may lie from the map's colour (widens the hue test both ways)."},
    {"tape_saturation_uncertainty", &Detector::tape_saturation_uncertainty, {0, controller::vision::kMaxTapeSaturationUncertainty}, "",
     "How far the real tape's saturation may lie from the map colour's, as a share of it, either "
     "way (fading, makers' batches): the hue test takes the whole family through the white "
     "balance."},
    {"mount_tilt_uncertainty_deg", &Detector::mount_tilt_uncertainty_deg, {0, 30}, "deg",
     "How well [camera]'s tilt is known: footprints are judged through tilts this far either way."},
    {"mount_height_uncertainty_mm", &Detector::mount_height_uncertainty_mm, {0, 200}, "mm",
     "How well [camera]'s height is known: footprints are judged through heights this far either "
     "way."},
    {"yellow_orange_tolerance", &Detector::yellow_orange_tolerance, {0, 1}, "",
     "Yellow: green / red at least the map's yellow tape's times (1 - this)."},
    {"yellow_green_tolerance", &Detector::yellow_green_tolerance, {0, 1}, "",
     "Yellow: red / green at least the map's yellow tape's times (1 - this)."},
    {"colour_margin_levels", &Detector::colour_margin_levels, {0, 255}, "8-bit levels",
     "Every colour test must be passed by this margin (keeps floor noise out)."},
    {"max_white_balance_gain", &Detector::max_white_balance_gain, {1, 4}, "",
     "White-balance gains are clamped to [1/max, max]."},
    {"footprint_margin_mm", &Detector::footprint_margin_mm, {0, 1000}, "mm",
     "A green blob's floor footprint may exceed the rectangle by this much."},
    {"footprint_margin_px", &Detector::footprint_margin_px, {0, 20}, "px",
     "... plus this many full-resolution pixels' worth of floor at the blob's far edge."},
    {"yellow_width_margin_mm", &Detector::yellow_width_margin_mm, {0, 1000}, "mm",
     "The yellow strip's floor footprint above the band at most the map's tape width plus this."},
    {"yellow_min_width_share", &Detector::yellow_min_width_share, {0, 1}, "",
     "... and at least this share of the tape width unless it runs into green."},
    {"green_min_area_px", &Detector::green_min_area_px, {1, 76800}, "px",
     "Smallest blob (full resolution) taken for a piece of the green rectangle."},
    {"green_min_floor_share", &Detector::green_min_floor_share, {0, 1}, "",
     "Smallest floor area of a green piece, as a share of the rectangle's."},
    {"green_min_isolated_floor_share", &Detector::green_min_isolated_floor_share, {0, 1}, "",
     "Smallest floor-area share of a green blob touching no image border."},
    {"green_min_solidity", &Detector::green_min_solidity, {0, 1}, "",
     "Smallest area / convex-hull area of a green blob."},
    {"green_edge_uncertainty_px", &Detector::green_edge_uncertainty_px, {0, 20}, "px",
     "How far the green mask's outline may lie from the object's true edge (blur, the "
     "half-resolution mask): a blob's edge directions are judged within it."},
    {"green_min_judged_side_px", &Detector::green_min_judged_side_px, {0, 240}, "px",
     "A blob side shorter than this in the image is not judged for direction (the standing-face "
     "test): corner rounding, a torn tape corner and lens distortion bend it more than a face's "
     "spread."},
    {"green_face_min_step_share", &Detector::green_face_min_step_share, {0, 1}, "",
     "A green blob cut by the top border whose V-shaped foot steps in level by this share along "
     "the vertical through its corner is two faces of a box, not the tape (1: never)."},
    {"green_hue_saturation_level", &Detector::green_hue_saturation_level, {0, 256}, "8-bit level",
     "The hue test is skipped when the blob's green reaches this level (256: never)."},
    {"yellow_min_width_px", &Detector::yellow_min_width_px, {1, 320}, "px",
     "Narrowest yellow strip in the bottom band."},
    {"yellow_min_band_rows_fraction", &Detector::yellow_min_band_rows_fraction, {0, 1}, "",
     "The strip must cross at least this fraction of the bottom band's rows."},
    {"yellow_min_area_px", &Detector::yellow_min_area_px, {1, 76800}, "px",
     "Smallest yellow blob in the bottom band."},
    {"yellow_context_rows", &Detector::yellow_context_rows, {kBandRows, 240}, "rows",
     "The strip's shape is judged on this many bottom rows of the image."},
};

// [detector]'s tape colours (a member of Config of its own: DetectorParams holds the colours as
// the map gives them).
using Tapes = DetectorTapeColours;
const ConfigKey<Tapes> kDetectorTapeKeys[] = {
    {"green_tape_colour", &Tapes::green, {0, 255}, "8-bit levels",
     "The green tape's colour in the light of floor_colour (`speedy calibrate tape`); \"map\": the "
     "map's SpeedyGreenTape Color=."},
    {"yellow_tape_colour", &Tapes::yellow, {0, 255}, "8-bit levels",
     "The yellow tape's colour likewise; \"map\": the map's SpeedyYellowTape Color=."},
};

// The seed detector's RGB boxes: inclusive, in 8-bit levels of the raw image.
using SeedDetector = controller::vision::SeedDetectorParams;
const ConfigKey<SeedDetector> kSeedDetectorKeys[] = {
    {"green_red_min_level", &SeedDetector::green_red_min_level, {0, 255}, "8-bit levels",
     "Green tape: the lowest red level taken."},
    {"green_red_max_level", &SeedDetector::green_red_max_level, {0, 255}, "8-bit levels",
     "Green tape: the highest red level taken."},
    {"green_green_min_level", &SeedDetector::green_green_min_level, {0, 255}, "8-bit levels",
     "Green tape: the lowest green level taken."},
    {"green_green_max_level", &SeedDetector::green_green_max_level, {0, 255}, "8-bit levels",
     "Green tape: the highest green level taken."},
    {"green_blue_min_level", &SeedDetector::green_blue_min_level, {0, 255}, "8-bit levels",
     "Green tape: the lowest blue level taken."},
    {"green_blue_max_level", &SeedDetector::green_blue_max_level, {0, 255}, "8-bit levels",
     "Green tape: the highest blue level taken."},
    {"yellow_red_min_level", &SeedDetector::yellow_red_min_level, {0, 255}, "8-bit levels",
     "Yellow tape: the lowest red level taken."},
    {"yellow_red_max_level", &SeedDetector::yellow_red_max_level, {0, 255}, "8-bit levels",
     "Yellow tape: the highest red level taken."},
    {"yellow_green_min_level", &SeedDetector::yellow_green_min_level, {0, 255}, "8-bit levels",
     "Yellow tape: the lowest green level taken."},
    {"yellow_green_max_level", &SeedDetector::yellow_green_max_level, {0, 255}, "8-bit levels",
     "Yellow tape: the highest green level taken."},
    {"yellow_blue_min_level", &SeedDetector::yellow_blue_min_level, {0, 255}, "8-bit levels",
     "Yellow tape: the lowest blue level taken."},
    {"yellow_blue_max_level", &SeedDetector::yellow_blue_max_level, {0, 255}, "8-bit levels",
     "Yellow tape: the highest blue level taken."},
    {"green_min_area_px", &SeedDetector::green_min_area_px, {1, kImagePixels}, "px",
     "Smallest green blob taken for the rectangle."},
    {"yellow_min_area_px", &SeedDetector::yellow_min_area_px, {1, kBandPixels}, "px",
     "Smallest yellow blob in the bottom band taken for the strip."},
};

using Settings = controller::ProfileSettings;
const ConfigKey<Settings> kControllerKeys[] = {
    {"integer_lost_speed", &Settings::integer_lost_speed, {}, "",
     "Lost-landmark speed as (counter / 20) * vel in integers (the listing's quirk 1)."},
    {"lost_falls_through_to_near", &Settings::lost_falls_through_to_near, {}, "",
     "GoToGreen's LOST_TEMP falls through into NEAR on a re-acquisition (quirk 2)."},
    {"pan_after_green_lost", &Settings::pan_after_green_lost, {}, "",
     "Losing the green for good requests the recovery pan."},
    {"dock_needs_yellow_evidence", &Settings::dock_needs_yellow_evidence, {}, "",
     "Docking needs the strip seen centred within the last dock_evidence_cycles cycles."},
    {"dock_evidence_cycles", &Settings::dock_evidence_cycles, {1, 1000}, "cycles",
     "The window of dock_needs_yellow_evidence."},
    {"vision_freshness_limit_s", &Settings::vision_freshness_limit_s, {0, kInf}, "s",
     "Observations older than this count as not seen (inf: no limit)."},
    {"vision_slowdown_start_s", &Settings::vision_slowdown_start_s, {0, kInf}, "s",
     "From this observation age the speed limit ramps down to 0 at the freshness limit."},
    {"stale_reference_vel_mm_s", &Settings::stale_reference_vel_mm_s, {0, 3000}, "mm/s",
     "The speed limit the stale-vision ramp starts from."},
    {"reset_on_activation", &Settings::reset_on_activation, {}, "",
     "Each docking action starts fresh when activated."},
    {"shared_vision_buffer", &Settings::shared_vision_buffer, {}, "",
     "One reply buffer for both landmarks (the listing's values_BUFFER)."},
    {"literal_arithmetic", &Settings::literal_arithmetic, {}, "",
     "The listing's C arithmetic: truncating corrections, nothing commanded at y == 220."},
    {"search_timeout_s", &Settings::search_timeout_s, {0.1, kInf}, "s",
     "Searching this long gives up (inf: unbounded)."},
    {"approach_timeout_s", &Settings::approach_timeout_s, {0.1, kInf}, "s",
     "Reaching the green this long: back to the search (inf: unbounded)."},
    {"follow_timeout_s", &Settings::follow_timeout_s, {0.1, kInf}, "s",
     "Following the strip this long: a failed attempt (inf: unbounded)."},
    {"strip_gap_bridge_mm", &Settings::strip_gap_bridge_mm, {0, 5000}, "mm",
     "The strip out of view while following: keep speed and heading this far (odometry) before "
     "slowing to a stop, to cross a gap in the tape (0: slow at once, as the listing)."},
    {"max_retries", &Settings::max_retries, {-1, 1e6}, "",
     "Failed attempts before giving up (-1: unbounded)."},
    {"approach_failure_is_retry", &Settings::approach_failure_is_retry, {}, "",
     "Losing the green during an approach counts as a retry."},
    {"search_limit_cycles", &Settings::search_limit_cycles, {1, 100000}, "cycles",
     "Alignment rotation cycles before the alignment fails (the listing's SEARCH_LIMIT)."},
    {"search_turns_towards_strip", &Settings::search_turns_towards_strip, {}, "",
     "The alignment turns towards the side the strip was last seen on."},
    {"pan_cycles", &Settings::pan_cycles, {0, 100000}, "cycles",
     "Cycles of the recovery pan (the listing's STOP_ROTATION)."},
    {"wander_velocity_mm_s", &Settings::wander_velocity_mm_s, {0, 3000}, "mm/s",
     "Wandering speed."},
    {"turn_away_min_deg", &Settings::turn_away_min_deg, {0, 180}, "deg",
     "After an avoidance, a further turn-away of at least this much."},
    {"turn_away_max_deg", &Settings::turn_away_max_deg, {0, 180}, "deg",
     "... and at most this much (0: none)."},
    {"false_green_strikes", &Settings::false_green_strikes, {0, 1000}, "",
     "Approaches lost at one place before green there is ignored (0: never)."},
    {"false_green_radius_mm", &Settings::false_green_radius_mm, {0, 100000}, "mm",
     "The radius of such a place (odometry frame)."},
    {"false_green_memory_s", &Settings::false_green_memory_s, {0, kInf}, "s",
     "How long green at such a place is ignored after the last loss."},
    {"seek_unseen_floor", &Settings::seek_unseen_floor, {}, "",
     "The wander heads for floor the camera has not seen (a coverage map in odometry)."},
    {"max_rot_vel_deg_s", &Settings::max_rot_vel_deg_s, {1, 720}, "deg/s",
     "The absolute maximum rotational velocity (the report's setAbsoluteMaxRotVel(20))."},
};

using StallRecover = controller::StallRecoverParams;
const ConfigKey<StallRecover> kStallRecoverKeys[] = {
    {"obstacle_distance_mm", &StallRecover::obstacle_distance_mm, {0, 5000}, "mm",
     "A move stops early when the sonar sees something this close beyond the radius."},
    {"cycles_to_move", &StallRecover::cycles_to_move, {1, 10000}, "cycles",
     "Length of one recovery step."},
    {"speed_mm_s", &StallRecover::speed_mm_s, {0, 3000}, "mm/s", "Speed of a recovery move."},
    {"degrees_to_turn", &StallRecover::degrees_to_turn, {0, 360}, "deg",
     "Turn of a recovery step."},
    {"sequence_continue_s", &StallRecover::sequence_continue_s, {0, 3600}, "s",
     "A stall within this many whole seconds of the last step continues the sequence."},
};

using AvoidFront = controller::AvoidFrontParams;
const ConfigKey<AvoidFront> kAvoidFrontKeys[] = {
    {"obstacle_distance_mm", &AvoidFront::obstacle_distance_mm, {1, 5000}, "mm",
     "Avoid what the front sonar sees this close beyond the radius."},
    {"avoid_speed_mm_s", &AvoidFront::avoid_speed_mm_s, {0, 3000}, "mm/s",
     "Speed while avoiding, scaled down with the distance."},
    {"turn_amount_deg", &AvoidFront::turn_amount_deg, {0, 180}, "deg",
     "Delta heading asked for each cycle."},
};

using Localizer = controller::nav::LocalizerParams;
const ConfigKey<Localizer> kLocalizerKeys[] = {
    {"rotation_per_rotation", &Localizer::rotation_per_rotation, {0, 10}, "rad/rad",
     "Odometry noise: sd of each rotation per radian turned (skid steering slips in turns)."},
    {"rotation_per_metre_rad", &Localizer::rotation_per_metre_rad, {0, 10}, "rad/m",
     "... and of each rotation per metre driven."},
    {"translation_per_metre", &Localizer::translation_per_metre, {0, 10}, "m/m",
     "... of the translation per metre driven (a Pioneer drifts by a few per cent of the way)."},
    {"translation_per_rotation_mm", &Localizer::translation_per_rotation_mm, {0, 1000}, "mm/rad",
     "... and of the translation per radian turned."},
    {"cone_deg", &Localizer::cone_deg, {0, 179}, "deg",
     "Width of a transducer's cone: a reading is the nearest surface anywhere in it."},
    {"cone_rays", &Localizer::cone_rays, {1, 100}, "",
     "Rays cast over the cone for the range a particle expects (1: along the axis only)."},
    {"hit_sigma_mm", &Localizer::hit_sigma_mm, {1, 5000}, "mm",
     "Sd of an echo about the mapped surface it comes from (sonar noise, the map's error)."},
    {"hit_weight", &Localizer::hit_weight, {0, 1}, "",
     "Share of echoes the map explains (the Gaussian hit)."},
    {"short_weight", &Localizer::short_weight, {0, 1}, "",
     "Share of echoes ending on unmapped things nearer than the map's surface (people, boxes, "
     "moved furniture, a closed door)."},
    {"random_weight", &Localizer::random_weight, {0, 1}, "",
     "Share of ghost echoes (crosstalk, multipath), uniform over the usable range."},
    {"short_mean_free_mm", &Localizer::short_mean_free_mm, {1, 1e6}, "mm",
     "Mean range at which a beam crossing open floor meets something the map does not hold."},
    {"miss_probability", &Localizer::miss_probability, {1e-6, 1}, "",
     "Chance of no echo where the map has a surface within range (drop-outs, mirror-like "
     "incidence)."},
    {"max_usable_range_mm", &Localizer::max_usable_range_mm, {1, 20000}, "mm",
     "Readings at or beyond this count as no echo (far, a smooth wall returns only near normal "
     "incidence)."},
    {"likelihood_exponent", &Localizer::likelihood_exponent, {1e-3, 1}, "",
     "Each update's sonar log-likelihood is scaled by this: successive echoes are far from "
     "independent (1: as if they were)."},
    {"update_after_mm", &Localizer::update_after_mm, {0, 10000}, "mm",
     "The filter updates once the odometry has moved this far ..."},
    {"update_after_deg", &Localizer::update_after_deg, {0, 360}, "deg",
     "... or turned this much (standing still, the same echoes are no new evidence)."},
    {"min_particles", &Localizer::min_particles, {1, 1e6}, "",
     "KLD sampling: fewest particles (a converged belief)."},
    {"max_particles", &Localizer::max_particles, {1, 1e6}, "",
     "... most particles (a global localization draws this many over the floor)."},
    {"kld_epsilon", &Localizer::kld_epsilon, {1e-6, 1}, "",
     "KLD sampling: the belief's sampling error kept below this ..."},
    {"kld_z", &Localizer::kld_z, {0, 10}, "",
     "... with the probability of this normal quantile (2.33: 99 %)."},
    {"kld_bin_mm", &Localizer::kld_bin_mm, {1, 10000}, "mm", "KLD bins' side in position ..."},
    {"kld_bin_deg", &Localizer::kld_bin_deg, {0.1, 360}, "deg", "... and in heading."},
    {"recovery_slow_rate", &Localizer::recovery_slow_rate, {0, 1}, "",
     "Augmented MCL: per-update rate of the long-term average of how well the particles explain "
     "the echoes ..."},
    {"recovery_fast_rate", &Localizer::recovery_fast_rate, {0, 1}, "",
     "... and of the short-term one; particles are drawn afresh when it falls below the long one "
     "(carried off, or converged on the wrong place)."},
    {"converged_position_std_mm", &Localizer::converged_position_std_mm, {0, 100000}, "mm",
     "The estimate is tight when its position spread is below this ..."},
    {"converged_heading_std_deg", &Localizer::converged_heading_std_deg, {0, 180}, "deg",
     "... and its heading spread below this."},
    {"agree_mm", &Localizer::agree_mm, {0, 10000}, "mm",
     "A reading agrees with the map seen from the estimate within this of the expected range."},
    {"fit_rate", &Localizer::fit_rate, {0, 1}, "",
     "Per-update rate of the fit's average (the share of readings that agree)."},
    {"converged_min_fit", &Localizer::converged_min_fit, {0, 1}, "",
     "A tight estimate counts as converged only with a fit of at least this ..."},
    {"min_updates", &Localizer::min_updates, {0, 1e6}, "",
     "... and after this many updates from a global start (a few readings fit many places)."},
    {"camera_sigma_mm", &Localizer::camera_sigma_mm, {1, 100000}, "mm",
     "A green sighting's floor point scores by a Gaussian of this sd in its distance from the "
     "map's green rectangle ..."},
    {"camera_sigma_per_range", &Localizer::camera_sigma_per_range, {0, 10}, "",
     "... plus this share of the point's range (far pixels project poorly)."},
    {"camera_false_weight", &Localizer::camera_false_weight, {0.001, 0.999}, "",
     "Share of green sightings that are not the rectangle (a binder, a sticker)."},
    {"camera_miss_probability", &Localizer::camera_miss_probability, {0.001, 1}, "",
     "Chance of not seeing the rectangle from where it is in clear view."},
    {"camera_margin_px", &Localizer::camera_margin_px, {0, 1000}, "px",
     "In view: the rectangle's centre at least this far in from the image border ..."},
    {"camera_range_mm", &Localizer::camera_range_mm, {0, 100000}, "mm",
     "... and within this of the robot's centre (the detector's reach)."},
    {"camera_exponent", &Localizer::camera_exponent, {0, 1}, "",
     "Each update's camera log-likelihood is scaled by this (successive frames are far from "
     "independent)."},
    {"camera_agree_mm", &Localizer::camera_agree_mm, {0, 100000}, "mm",
     "In the fit, a sighting agrees when it lands within this (plus its range share) of the "
     "rectangle."},
    {"camera_fit_weight", &Localizer::camera_fit_weight, {0, 100}, "readings",
     "The camera counts as this many sonar readings in the fit when it is informative."},
    {"camera_reset_particles", &Localizer::camera_reset_particles, {0, 1e6}, "",
     "Sensor resetting: particles added where the rectangle would be seen as a sighting the "
     "estimate cannot explain has it ..."},
    {"camera_reset_spread_mm", &Localizer::camera_reset_spread_mm, {0, 10000}, "mm",
     "... spread this much about those poses."},
};

using Planner = controller::nav::PlannerParams;
const ConfigKey<Planner> kPlannerKeys[] = {
    {"cell_mm", &Planner::cell_mm, {5, 1000}, "mm", "Side of the planning grid's cells."},
    {"clearance_mm", &Planner::clearance_mm, {0, 5000}, "mm",
     "The robot's centre keeps this from every surface: the Pioneer 1's half-diagonal (the circle "
     "its 500 x 400 mm body sweeps turning on the spot, 320 mm) plus a margin for the "
     "localization's error."},
    {"comfort_mm", &Planner::comfort_mm, {0, 5000}, "mm",
     "Within this beyond the clearance a cell costs more, rising linearly ..."},
    {"near_cost", &Planner::near_cost, {0, 1000}, "",
     "... to this much extra per mm travelled at the clearance (paths keep to open floor)."},
};

using Navigator = controller::nav::NavigatorParams;
const ConfigKey<Navigator> kNavigatorKeys[] = {
    {"staging_distance_mm", &Navigator::staging_distance_mm, {0, 20000}, "mm",
     "The staging pose: on the line from the station through the green rectangle's centre, this "
     "far before the centre, facing it: within the camera's view of the floor, so that the "
     "rectangle is seen whole from there ..."},
    {"staging_min_distance_mm", &Navigator::staging_min_distance_mm, {0, 20000}, "mm",
     "... and when that pose is not free, the nearest free one between this distance ..."},
    {"staging_max_distance_mm", &Navigator::staging_max_distance_mm, {0, 20000}, "mm",
     "... and this ..."},
    {"staging_max_shift_mm", &Navigator::staging_max_shift_mm, {0, 5000}, "mm",
     "... shifted sideways by up to this ..."},
    {"staging_step_mm", &Navigator::staging_step_mm, {1, 5000}, "mm",
     "... in steps of this."},
    {"known_start_spread_mm", &Navigator::known_start_spread_mm, {0, 5000}, "mm",
     "Tracking from a known start (--start-known): the particles' spread around it ..."},
    {"known_start_spread_deg", &Navigator::known_start_spread_deg, {0, 180}, "deg",
     "... and in heading."},
    {"bound_speed_mm_s", &Navigator::bound_speed_mm_s, {1, 3000}, "mm/s",
     "Following a path is bounded by its length at this speed ..."},
    {"follow_slack_s", &Navigator::follow_slack_s, {0, 3600}, "s", "... plus this."},
    {"max_replans", &Navigator::max_replans, {0, 1000}, "",
     "Replans (the way blocked) before following fails and the robot explores."},
    {"blocking_obstacle_radius_mm", &Navigator::blocking_obstacle_radius_mm, {0, 5000}, "mm",
     "An echo that blocks the way enters the planner's grid as a disc of this radius."},
    {"explore_after_failure_s", &Navigator::explore_after_failure_s, {0, 3600}, "s",
     "After a failed follow the robot explores (the search, AvoidFront driving it out) this long."},
    {"contradicted_fit", &Navigator::contradicted_fit, {0, 1}, "",
     "A tight estimate whose fit (the share of readings the map explains from it) stays below "
     "this ..."},
    {"contradicted_updates", &Navigator::contradicted_updates, {1, 100000}, "updates",
     "... for this many updates is dropped and localization restarts."},
    {"lost_convergence_s", &Navigator::lost_convergence_s, {0, 3600}, "s",
     "An estimate no longer converged this long while following: following stops and the "
     "search explores until the estimate is trusted again."},
    {"no_progress_s", &Navigator::no_progress_s, {0.1, 3600}, "s",
     "No progress: following, the odometry has stayed within no_progress_mm this long ..."},
    {"no_progress_mm", &Navigator::no_progress_mm, {0, 5000}, "mm", "... (this far)."},
    {"max_no_progress", &Navigator::max_no_progress, {1, 1000}, "",
     "Escapes from no progress, without reaching the staging pose between, before the estimate "
     "is dropped."},
    {"max_staging_looks", &Navigator::max_staging_looks, {0, 1000}, "",
     "Pans at the staging pose with no green in view before the estimate is dropped."},
    {"green_plausible_mm", &Navigator::green_plausible_mm, {0, 20000}, "mm",
     "Green is plausible when its floor point (through the estimate) lies within this of the "
     "map's green rectangle ..."},
    {"green_plausible_per_range", &Navigator::green_plausible_per_range, {0, 10}, "",
     "... plus this share of its range (far pixels project poorly)."},
    {"expected_echo_mm", &Navigator::expected_echo_mm, {0, 5000}, "mm",
     "An echo ending within this of a mapped surface is the map's own: it does not block the "
     "path."},
    {"approach_vel_mm_s", &Navigator::approach_vel_mm_s, {1, 400}, "mm/s",
     "Every approach to the green at this speed (mostly from the staging pose; the improved "
     "profile: the listing's 100) ..."},
    {"follow_vel_mm_s", &Navigator::follow_vel_mm_s, {1, 400}, "mm/s",
     "... and the strip followed into the station at this (the improved profile: the listing's "
     "80). At most the Pioneer 1's 400 mm/s."},
};

using Follow = controller::nav::FollowPathParams;
const ConfigKey<Follow> kFollowPathKeys[] = {
    {"max_vel_mm_s", &Follow::max_vel_mm_s, {1, 3000}, "mm/s",
     "Top speed along the path (the improved wander's)."},
    {"min_vel_mm_s", &Follow::min_vel_mm_s, {0, 3000}, "mm/s", "Speed near the goal."},
    {"drive_within_deg", &Follow::drive_within_deg, {1, 180}, "deg",
     "Driving stops when the waypoint is more than this off the heading (below it the speed "
     "scales with the error's cosine)."},
    {"max_turn_deg", &Follow::max_turn_deg, {0, 180}, "deg",
     "The largest delta heading asked for in one cycle."},
    {"stop_gain_per_s", &Follow::stop_gain_per_s, {0, 100}, "1/s",
     "The speed is at most this times the distance left to the goal (a gentle stop)."},
    {"waypoint_reached_mm", &Follow::waypoint_reached_mm, {1, 10000}, "mm",
     "Within this of a waypoint the next one is taken."},
    {"goal_reached_mm", &Follow::goal_reached_mm, {1, 10000}, "mm",
     "Within this of the last one the robot turns on the spot to the goal's heading ..."},
    {"goal_heading_tolerance_deg", &Follow::goal_heading_tolerance_deg, {0, 180}, "deg",
     "... to within this."},
    {"blocked_half_angle_deg", &Follow::blocked_half_angle_deg, {0, 180}, "deg",
     "Blocked: an echo the map does not explain within this either side of the way to the "
     "waypoint ..."},
    {"blocked_range_mm", &Follow::blocked_range_mm, {0, 20000}, "mm",
     "... nearer than the waypoint and than this from the robot's centre ..."},
    {"blocked_cycles", &Follow::blocked_cycles, {1, 1000}, "cycles",
     "... for this many cycles running."},
};

using Sim = world::SimConfig;
const ConfigKey<Sim> kSimKeys[] = {
    {"physics_dt_s", &Sim::physics_dt_s, {1e-4, 0.01}, "s",
     "Physics step; must divide robot.status_cycle_s evenly."},
    {"velocity_iterations", &Sim::velocity_iterations, {1, 100}, "",
     "Box2D velocity solver iterations."},
    {"position_iterations", &Sim::position_iterations, {1, 100}, "",
     "Box2D position solver iterations."},
    {"free_flight", &Sim::free_flight, {}, "",
     "Away from every solid, integrate the free motion without a Box2D step."},
    {"sensor_noise", &Sim::sensor_noise, {}, "",
     "false: no sonar noise, no drop-outs, exact odometry."},
    {"sonar_noise_sd_mm", &Sim::sonar_noise_sd_mm, {0, 1000}, "mm",
     "Gaussian noise on each sonar reading."},
    {"sonar_dropout_probability", &Sim::sonar_dropout_probability, {0, 1}, "",
     "Chance that a sonar reading has no echo."},
    {"sonar_cone_deg", &Sim::sonar_cone_deg, {0, 179}, "deg", "Width of a transducer's cone."},
    {"sonar_rays_per_cone", &Sim::sonar_rays_per_cone, {1, 100}, "",
     "Raycasts spread over a cone (1: along the axis only)."},
    {"sonar_min_range_mm", &Sim::sonar_min_range_mm, {0, 20000}, "mm", "Nearer echoes read this."},
    {"sonar_max_range_mm", &Sim::sonar_max_range_mm, {1, 20000}, "mm",
     "Echoes at or beyond this read no echo."},
    {"odometry_scale_error_sd", &Sim::odometry_scale_error_sd, {0, 0.5}, "",
     "Per-wheel scale error of the odometry, drawn once per run (a fraction)."},
    {"odometry_noise_per_sqrt_mm", &Sim::odometry_noise_per_sqrt_mm, {0, 10}, "mm/sqrt(mm)",
     "Odometry random walk: sd after d mm rolled is this * sqrt(d)."},
    {"odometry_from_start_pose", &Sim::odometry_from_start_pose, {}, "",
     "Odometry starts at the start pose (map frame); false: at (0, 0, 0)."},
    {"robot_mass_kg", &Sim::robot_mass_kg, {0.1, 1000}, "kg", "Mass of the robot (assumed)."},
    {"motor_force_limit_n", &Sim::motor_force_limit_n, {0.01, 10000}, "N",
     "Force limit of each wheel's velocity servo."},
    {"lateral_grip_n", &Sim::lateral_grip_n, {0, 10000}, "N", "Sideways grip of each tyre."},
    {"robot_friction", &Sim::robot_friction, {0, 10}, "",
     "Coulomb friction of the body against walls and the dock."},
    {"stall_min_setpoint_mm_s", &Sim::stall_min_setpoint_mm_s, {0, 3000}, "mm/s",
     "A wheel commanded at least this fast can stall."},
    {"stall_speed_fraction", &Sim::stall_speed_fraction, {0, 1}, "",
     "Stalled when it turns below this fraction of its setpoint for stall_time_s."},
    {"stall_clear_fraction", &Sim::stall_clear_fraction, {0, 1}, "",
     "The stall bit clears at this fraction of the setpoint."},
    {"stall_time_s", &Sim::stall_time_s, {0, 10}, "s", "How long a slow wheel takes to stall."},
    {"battery_v", &Sim::battery_v, {0, 30}, "V", "Reported battery voltage (it does not drain)."},
};

using PioneerLink = hw::PioneerClientConfig;
const ConfigKey<PioneerLink> kPioneerLinkKeys[] = {
    {"sync_reply_timeout_s", &PioneerLink::sync_reply_timeout_s, {0.01, 60}, "s",
     "Wait for each SYNC echo before starting over."},
    {"handshake_timeout_s", &PioneerLink::handshake_timeout_s, {0.01, 600}, "s",
     "The whole SYNC0/1/2 exchange."},
    {"first_status_timeout_s", &PioneerLink::first_status_timeout_s, {0.01, 600}, "s",
     "OPEN to the first status packet."},
    {"link_loss_s", &PioneerLink::link_loss_s, {0.01, 600}, "s",
     "No valid status packet this long: the link is lost."},
    {"keepalive_period_s", &PioneerLink::keepalive_period_s, {0.01, 600}, "s",
     "PULSE when nothing else was sent this long."},
    {"gap_stop_s", &PioneerLink::gap_stop_s, {0.01, 600}, "s",
     "Nothing sent this long: STOP before the next command."},
    {"lost_wait_s", &PioneerLink::lost_wait_s, {0.001, 10}, "s",
     "How long each status request waits while the link is lost."},
    {"reconnect_after_s", &PioneerLink::reconnect_after_s, {0, 3600}, "s",
     "Lost this long: reopen the stream and redo the handshake."},
    {"reconnect_timeout_s", &PioneerLink::reconnect_timeout_s, {0.01, 600}, "s",
     "The handshake of a reconnect attempt."},
    {"write_timeout_s", &PioneerLink::write_timeout_s, {0.001, 60}, "s", "Per packet written."},
    {"max_vel_mm_s", &PioneerLink::max_vel_mm_s, {0, 3000}, "mm/s",
     "SETV sent after OPEN (0: the firmware's limit)."},
    {"max_rot_vel_deg_s", &PioneerLink::max_rot_vel_deg_s, {0, 720}, "deg/s",
     "SETRV sent after OPEN (0: the firmware's limit)."},
};

using Intrinsics = robot::CameraIntrinsics;
const ConfigKey<Intrinsics> kCameraIntrinsicsKeys[] = {
    {"width_px", &Intrinsics::width_px, {1, 4096}, "px",
     "Image width (the vision conventions assume 320)."},
    {"height_px", &Intrinsics::height_px, {1, 4096}, "px",
     "Image height (the vision conventions assume 240)."},
    {"fx_px", &Intrinsics::fx_px, {1, 100000}, "px", "Focal length along the rows."},
    {"fy_px", &Intrinsics::fy_px, {1, 100000}, "px", "Focal length along the columns."},
    {"cx_px", &Intrinsics::cx_px, {-kInf, kInf}, "px",
     "Principal point, column (a pixel's centre at an integer; the centre of 320 is 159.5)."},
    {"cy_px", &Intrinsics::cy_px, {-kInf, kInf}, "px", "Principal point, row."},
};

using Distortion = robot::LensDistortion;
const ConfigKey<Distortion> kCameraDistortionKeys[] = {
    {"k1", &Distortion::k1, {-kInf, kInf}, "", "Radial, r^2 (OpenCV's model; < 0 is barrel)."},
    {"k2", &Distortion::k2, {-kInf, kInf}, "", "Radial, r^4."},
    {"p1", &Distortion::p1, {-kInf, kInf}, "", "Tangential."},
    {"p2", &Distortion::p2, {-kInf, kInf}, "", "Tangential."},
    {"k3", &Distortion::k3, {-kInf, kInf}, "", "Radial, r^6."},
};

using Mount = robot::CameraMount;
const ConfigKey<Mount> kCameraMountKeys[] = {
    {"ahead_of_centre_mm", &Mount::ahead_of_centre_mm, {-2000, 2000}, "mm",
     "The lens, ahead of the robot's centre."},
    {"lateral_mm", &Mount::lateral_mm, {-2000, 2000}, "mm",
     "The lens, to the left of the robot's centre line."},
    {"height_mm", &Mount::height_mm, {1, 5000}, "mm", "The lens, above the floor."},
    {"tilt_down_deg", &Mount::tilt_down_deg, {-89.9, 89.9}, "deg",
     "The optical axis below the horizontal."},
    {"yaw_deg", &Mount::yaw_deg, {-180, 180}, "deg",
     "The optical axis from straight ahead, positive left."},
    {"roll_deg", &Mount::roll_deg, {-180, 180}, "deg",
     "About the optical axis, clockwise as seen from behind the camera."},
};

using VisionLink = hw::VisionClientConfig;
const ConfigKey<VisionLink> kVisionLinkKeys[] = {
    {"connect_timeout_s", &VisionLink::connect_timeout_s, {0.001, 60}, "s",
     "Connecting to the vision server."},
    {"request_deadline_s", &VisionLink::request_deadline_s, {0.001, 10}, "s",
     "A reply later than this is a timeout."},
    {"reconnect_initial_backoff_s", &VisionLink::reconnect_initial_backoff_s, {0.001, 60}, "s",
     "Wait after a failed connect, doubling ..."},
    {"reconnect_max_backoff_s", &VisionLink::reconnect_max_backoff_s, {0.001, 600}, "s",
     "... up to this."},
    {"background_polling", &VisionLink::background_polling, {}, "",
     "Poll the server from a thread instead of on each request."},
    {"poll_period_s", &VisionLink::poll_period_s, {0.001, 10}, "s",
     "Period of the background polling."},
};

// The ranges of each drawn value are those render::validate() accepts for the Lighting field.
using Ranges = render::RandomLightingRanges;
const ConfigKey<Ranges> kLightingKeys[] = {
    {"brightness_min", &Ranges::brightness_min, {0.3, 2}, "", "Global exposure, drawn uniformly."},
    {"brightness_max", &Ranges::brightness_max, {0.3, 2}, "", ""},
    {"temperature_shift_min", &Ranges::temperature_shift_min, {-1, 1}, "",
     "White-balance shift (-1 cold .. +1 warm), drawn uniformly."},
    {"temperature_shift_max", &Ranges::temperature_shift_max, {-1, 1}, "", ""},
    {"spot_probability", &Ranges::spot_probability, {0, 1}, "",
     "Chance that the lamp behind the station is on."},
    {"spot_intensity_min", &Ranges::spot_intensity_min, {0, 1}, "",
     "The lamp's extra light, a multiple of the nominal light."},
    {"spot_intensity_max", &Ranges::spot_intensity_max, {0, 1}, "", ""},
    {"spot_cone_min_deg", &Ranges::spot_cone_min_deg, {5, 80}, "deg", "The lamp's half-angle."},
    {"spot_cone_max_deg", &Ranges::spot_cone_max_deg, {5, 80}, "deg", ""},
    {"shadow_probability", &Ranges::shadow_probability, {0, 1}, "",
     "Chance of shadows on the floor."},
    {"shadow_count_min", &Ranges::shadow_count_min, {0, 16}, "", "Number of shadow patches."},
    {"shadow_count_max", &Ranges::shadow_count_max, {0, 16}, "", ""},
    {"shadow_darkness_min", &Ranges::shadow_darkness_min, {0, 0.9}, "",
     "Share of the light a shadow's core removes."},
    {"shadow_darkness_max", &Ranges::shadow_darkness_max, {0, 0.9}, "", ""},
    {"shadow_size_min_mm", &Ranges::shadow_size_min_mm, {100, 3000}, "mm",
     "Typical shadow diameter."},
    {"shadow_size_max_mm", &Ranges::shadow_size_max_mm, {100, 3000}, "mm", ""},
    {"noise_probability", &Ranges::noise_probability, {0, 1}, "", "Chance of sensor noise."},
    {"noise_sigma_min", &Ranges::noise_sigma_min, {0, 40}, "8-bit levels",
     "Standard deviation of the per-pixel noise."},
    {"noise_sigma_max", &Ranges::noise_sigma_max, {0, 40}, "8-bit levels", ""},
    {"blur_probability", &Ranges::blur_probability, {0, 1}, "", "Chance of lens blur."},
    {"blur_sigma_min_px", &Ranges::blur_sigma_min_px, {0, 3}, "px", "Gaussian blur sigma."},
    {"blur_sigma_max_px", &Ranges::blur_sigma_max_px, {0, 3}, "px", ""},
};

// The bounds are those world::validate(SimRealismRanges) accepts.
using SimRanges = world::SimRealismRanges;
const ConfigKey<SimRanges> kSimRealismKeys[] = {
    {"wheel_diameter_error_max", &SimRanges::wheel_diameter_error_max, {0, 0.2}, "",
     "Each wheel's rolling diameter is off by up to this fraction (drawn per wheel)."},
    {"wheel_track_error_max", &SimRanges::wheel_track_error_max, {0, 0.2}, "",
     "The wheel track is off by up to this fraction."},
    {"turn_slip_full_slide_min", &SimRanges::turn_slip_full_slide_min, {0, 0.9}, "",
     "The tyres' slip at full sliding (brush model), drawn uniformly."},
    {"turn_slip_full_slide_max", &SimRanges::turn_slip_full_slide_max, {0, 0.9}, "", ""},
    {"motor_lag_min_s", &SimRanges::motor_lag_min_s, {0, 1}, "s",
     "Time constant of each wheel's velocity servo."},
    {"motor_lag_max_s", &SimRanges::motor_lag_max_s, {0, 1}, "s", ""},
    {"specular_max_incidence_min_deg", &SimRanges::specular_max_incidence_min_deg, {0, 90}, "deg",
     "A smooth surface echoes only rays within this angle of its normal."},
    {"specular_max_incidence_max_deg", &SimRanges::specular_max_incidence_max_deg, {0, 90}, "deg",
     ""},
    {"crosstalk_probability_min", &SimRanges::crosstalk_probability_min, {0, 1}, "",
     "Chance per reading that a transducer hears a neighbour's echo."},
    {"crosstalk_probability_max", &SimRanges::crosstalk_probability_max, {0, 1}, "", ""},
    {"soft_echo_strength_min", &SimRanges::soft_echo_strength_min, {0, 1}, "",
     "Echo amplitude of soft obstacles, a fraction of a hard surface's."},
    {"soft_echo_strength_max", &SimRanges::soft_echo_strength_max, {0, 1}, "", ""},
};

// The bounds are those render::validate(CameraRealismRanges) accepts.
using CameraRanges = render::CameraRealismRanges;
const ConfigKey<CameraRanges> kCameraRealismKeys[] = {
    {"tilt_error_max_deg", &CameraRanges::tilt_error_max_deg, {0, 20}, "deg",
     "The mount's tilt is off by up to this (drawn uniformly in +-)."},
    {"height_error_max_mm", &CameraRanges::height_error_max_mm, {0, 200}, "mm", "... its height."},
    {"yaw_error_max_deg", &CameraRanges::yaw_error_max_deg, {0, 20}, "deg", "... its yaw."},
    {"roll_error_max_deg", &CameraRanges::roll_error_max_deg, {0, 20}, "deg", "... its roll."},
    {"lateral_error_max_mm", &CameraRanges::lateral_error_max_mm, {0, 200}, "mm",
     "... its sideways offset."},
    {"distortion_k1_min", &CameraRanges::distortion_k1_min, {-1, 1}, "",
     "Radial distortion added to the believed lens."},
    {"distortion_k1_max", &CameraRanges::distortion_k1_max, {-1, 1}, "", ""},
    {"distortion_k2_min", &CameraRanges::distortion_k2_min, {-1, 1}, "", ""},
    {"distortion_k2_max", &CameraRanges::distortion_k2_max, {-1, 1}, "", ""},
    {"focal_length_error_max", &CameraRanges::focal_length_error_max, {0, 0.5}, "",
     "The true focal length is off by up to this fraction."},
    {"exposure_target_level_min", &CameraRanges::exposure_target_level_min, {1, 254},
     "8-bit levels", "The mean level auto-exposure aims at."},
    {"exposure_target_level_max", &CameraRanges::exposure_target_level_max, {1, 254},
     "8-bit levels", ""},
    {"exposure_time_constant_min_frames", &CameraRanges::exposure_time_constant_min_frames,
     {0, 1000}, "frames", "How fast auto-exposure follows a change of light."},
    {"exposure_time_constant_max_frames", &CameraRanges::exposure_time_constant_max_frames,
     {0, 1000}, "frames", ""},
    {"white_balance_time_constant_min_frames",
     &CameraRanges::white_balance_time_constant_min_frames, {0, 1000}, "frames",
     "How fast auto-white-balance follows."},
    {"white_balance_time_constant_max_frames",
     &CameraRanges::white_balance_time_constant_max_frames, {0, 1000}, "frames", ""},
    {"mjpeg_quality_min", &CameraRanges::mjpeg_quality_min, {1, 100}, "",
     "The webcam's MJPEG compression quality."},
    {"mjpeg_quality_max", &CameraRanges::mjpeg_quality_max, {1, 100}, "", ""},
    {"exposure_time_min_s", &CameraRanges::exposure_time_min_s, {0, 0.1}, "s",
     "Exposure of each row (motion blur while turning)."},
    {"exposure_time_max_s", &CameraRanges::exposure_time_max_s, {0, 0.1}, "s", ""},
    {"readout_time_min_s", &CameraRanges::readout_time_min_s, {0, 0.1}, "s",
     "Rolling shutter: the rows are read out over this long."},
    {"readout_time_max_s", &CameraRanges::readout_time_max_s, {0, 0.1}, "s", ""},
    {"latency_min_s", &CameraRanges::latency_min_s, {0, 0.3}, "s",
     "The frame shows the scene this long before the detector gets it."},
    {"latency_max_s", &CameraRanges::latency_max_s, {0, 0.3}, "s", ""},
    {"dropped_frame_probability_min", &CameraRanges::dropped_frame_probability_min, {0, 1}, "",
     "Chance per grab that no frame comes."},
    {"dropped_frame_probability_max", &CameraRanges::dropped_frame_probability_max, {0, 1}, "",
     ""},
    {"repeated_frame_probability_min", &CameraRanges::repeated_frame_probability_min, {0, 1}, "",
     "Chance per grab that the previous frame comes again."},
    {"repeated_frame_probability_max", &CameraRanges::repeated_frame_probability_max, {0, 1}, "",
     ""},
};

// The bounds are those render::validate(SceneRealismRanges) accepts.
using SceneRanges = render::SceneRealismRanges;
const ConfigKey<SceneRanges> kSceneRealismKeys[] = {
    {"floor_contrast_min", &SceneRanges::floor_contrast_min, {0, 0.5}, "",
     "Floor texture: how far its marks depart from the floor's colour."},
    {"floor_contrast_max", &SceneRanges::floor_contrast_max, {0, 0.5}, "", ""},
    {"tile_size_min_mm", &SceneRanges::tile_size_min_mm, {50, 2000}, "mm", "Tile side."},
    {"tile_size_max_mm", &SceneRanges::tile_size_max_mm, {50, 2000}, "mm", ""},
    {"grout_width_min_mm", &SceneRanges::grout_width_min_mm, {0, 50}, "mm", "Grout line width."},
    {"grout_width_max_mm", &SceneRanges::grout_width_max_mm, {0, 50}, "mm", ""},
    {"grout_darkness_min", &SceneRanges::grout_darkness_min, {0, 1}, "",
     "Share of the light the grout takes away."},
    {"grout_darkness_max", &SceneRanges::grout_darkness_max, {0, 1}, "", ""},
    {"floor_gloss_min", &SceneRanges::floor_gloss_min, {0, 2}, "",
     "Strength of the lamp's highlight on the floor."},
    {"floor_gloss_max", &SceneRanges::floor_gloss_max, {0, 2}, "", ""},
    {"floor_shininess_min", &SceneRanges::floor_shininess_min, {1, 1000}, "",
     "Phong exponent of the highlight (larger: tighter)."},
    {"floor_shininess_max", &SceneRanges::floor_shininess_max, {1, 1000}, "", ""},
    {"tape_hue_shift_max_deg", &SceneRanges::tape_hue_shift_max_deg, {0, 180}, "deg",
     "The tapes' hue is off the map's by up to this."},
    {"tape_saturation_scale_min", &SceneRanges::tape_saturation_scale_min, {0, 2}, "",
     "... their saturation scaled by this."},
    {"tape_saturation_scale_max", &SceneRanges::tape_saturation_scale_max, {0, 2}, "", ""},
    {"tape_value_scale_min", &SceneRanges::tape_value_scale_min, {0, 2}, "",
     "... their value (brightness) scaled by this."},
    {"tape_value_scale_max", &SceneRanges::tape_value_scale_max, {0, 2}, "", ""},
    {"scuff_count_min", &SceneRanges::scuff_count_min, {0, 64}, "", "Scuffs on the tape."},
    {"scuff_count_max", &SceneRanges::scuff_count_max, {0, 64}, "", ""},
    {"scuff_size_min_mm", &SceneRanges::scuff_size_min_mm, {1, 500}, "mm", "Scuff size."},
    {"scuff_size_max_mm", &SceneRanges::scuff_size_max_mm, {1, 500}, "mm", ""},
    {"scuff_strength_min", &SceneRanges::scuff_strength_min, {0, 1}, "",
     "How far a scuff greys the tape."},
    {"scuff_strength_max", &SceneRanges::scuff_strength_max, {0, 1}, "", ""},
    {"torn_corner_min_mm", &SceneRanges::torn_corner_min_mm, {0, 1000}, "mm",
     "Leg of the green rectangle's torn-off corner."},
    {"torn_corner_max_mm", &SceneRanges::torn_corner_max_mm, {0, 1000}, "mm", ""},
    {"strip_gap_min_mm", &SceneRanges::strip_gap_min_mm, {0, 1000}, "mm",
     "Length of a gap in the yellow strip."},
    {"strip_gap_max_mm", &SceneRanges::strip_gap_max_mm, {0, 1000}, "mm", ""},
    {"strip_gap_position_min", &SceneRanges::strip_gap_position_min, {0, 1}, "",
     "Where along the strip the gap lies (0: at the rectangle, 1: at the station)."},
    {"strip_gap_position_max", &SceneRanges::strip_gap_position_max, {0, 1}, "", ""},
    {"tape_width_error_max", &SceneRanges::tape_width_error_max, {0, 0.5}, "",
     "The strip's width is off the map's by up to this fraction."},
    {"green_rotation_max_deg", &SceneRanges::green_rotation_max_deg, {0, 45}, "deg",
     "The green rectangle is laid this far off square to the strip."},
    {"furniture_shadow_darkness_min", &SceneRanges::furniture_shadow_darkness_min, {0, 0.95}, "",
     "Share of the room light furniture shadows take away."},
    {"furniture_shadow_darkness_max", &SceneRanges::furniture_shadow_darkness_max, {0, 0.95}, "",
     ""},
    {"robot_shadow_darkness_min", &SceneRanges::robot_shadow_darkness_min, {0, 0.95}, "",
     "... and the robot's own shadow."},
    {"robot_shadow_darkness_max", &SceneRanges::robot_shadow_darkness_max, {0, 0.95}, "", ""},
    {"lamp_aim_offset_max_mm", &SceneRanges::lamp_aim_offset_max_mm, {0, 2000}, "mm",
     "The lamp's floor aim point is off the nominal one by up to this, along and across the "
     "station's axis."},
    {"lamp_height_offset_max_mm", &SceneRanges::lamp_height_offset_max_mm, {0, 1000}, "mm",
     "The lamp stands up to this higher or lower than its nominal 1.2 m."},
    {"lamp_power_scale_min", &SceneRanges::lamp_power_scale_min, {0, 3}, "",
     "The lamp's power (its light) scaled by this."},
    {"lamp_power_scale_max", &SceneRanges::lamp_power_scale_max, {0, 3}, "", ""},
};

// clang-format on

std::vector<ConfigSection> buildSections() {
  std::vector<ConfigSection> sections;
  sections.push_back(makeSection(
      "robot", "The Pioneer 1 as ARIA models it (robot file pion1m).", kRobotKeys,
      [](auto& config) -> auto& { return config.robot; }));
  sections.push_back(makeSection(
      "camera.intrinsics",
      "Speedy's webcam (robot/camera_model.hpp): `speedy calibrate camera` writes this and "
      "[camera.distortion].",
      kCameraIntrinsicsKeys, [](auto& config) -> auto& { return config.camera.intrinsics; }));
  sections.push_back(makeSection(
      "camera.distortion", "The lens (OpenCV's k1, k2, p1, p2, k3; zero: a pinhole).",
      kCameraDistortionKeys, [](auto& config) -> auto& { return config.camera.distortion; }));
  sections.push_back(makeSection(
      "camera.mount", "Where the lens sits on the robot and how it is turned.", kCameraMountKeys,
      [](auto& config) -> auto& { return config.camera.mount; }));
  sections.push_back(makeSection(
      "detector", "The landmark detector (controller/vision/landmark_detector.hpp).", kDetectorKeys,
      [](auto& config) -> auto& { return config.detector; }));
  ConfigSection tapes = makeSection(
      "detector", "", kDetectorTapeKeys,
      [](auto& config) -> auto& { return config.detector_tapes; });
  sections.back().fields.insert(sections.back().fields.end(), tapes.fields.begin(),
                                tapes.fields.end());
  sections.push_back(makeSection(
      "detector.seed",
      "The seed detector (controller/vision/seed_detector.hpp, --detector seed): a pixel is of a "
      "tape's colour when each of its raw red, green and blue levels lies in that tape's box, with "
      "no white balance, as in the original vislib program. A box stands for the tape's colour as "
      "the webcam sees it in the light the boxes were set in, widened for sensor noise and small "
      "changes of light. Defaults: the tape colours of maps/lab.map +- " +
          std::to_string(controller::vision::kSeedBoxHalfWidthLevels) +
          " levels (assumed: the report gives no thresholds).",
      kSeedDetectorKeys, [](auto& config) -> auto& { return config.seed_detector; },
      {{"green_red_min_level", "green_red_max_level"},
       {"green_green_min_level", "green_green_max_level"},
       {"green_blue_min_level", "green_blue_max_level"},
       {"yellow_red_min_level", "yellow_red_max_level"},
       {"yellow_green_min_level", "yellow_green_max_level"},
       {"yellow_blue_min_level", "yellow_blue_max_level"}}));
  sections.push_back(makeSection(
      "controller",
      "The improved profile's settings (controller/profiles.hpp); the seed profile is the "
      "original listing and takes none of them.",
      kControllerKeys, [](auto& config) -> auto& { return config.controller.improved; },
      {{"vision_slowdown_start_s", "vision_freshness_limit_s"},
       {"turn_away_min_deg", "turn_away_max_deg"}}));
  sections.push_back(makeSection(
      "controller.stall_recover", "ARIA's ArActionStallRecover, both profiles.", kStallRecoverKeys,
      [](auto& config) -> auto& { return config.controller.stall_recover; }));
  sections.push_back(makeSection(
      "controller.avoid_front", "ARIA's ArActionAvoidFront, both profiles.", kAvoidFrontKeys,
      [](auto& config) -> auto& { return config.controller.avoid_front; }));
  sections.push_back(makeSection(
      "controller.navigate",
      "The navigate profile's navigator (controller/nav/map_navigator.hpp): the staging pose, the "
      "bounds of following and its fall-backs, and the speeds from the staging pose on.",
      kNavigatorKeys, [](auto& config) -> auto& { return config.controller.navigate; },
      {{"staging_min_distance_mm", "staging_distance_mm"},
       {"staging_distance_mm", "staging_max_distance_mm"}}));
  sections.push_back(makeSection(
      "controller.navigate.localizer",
      "The navigate profile's Monte Carlo localization (controller/nav/monte_carlo_localizer.hpp): "
      "odometry's motion model, the sonar's beam model, KLD sampling, recovery, convergence and "
      "the camera as a landmark sensor.",
      kLocalizerKeys, [](auto& config) -> auto& { return config.controller.navigate.localizer; },
      {{"min_particles", "max_particles"}, {"recovery_slow_rate", "recovery_fast_rate"}}));
  sections.push_back(makeSection(
      "controller.navigate.planner",
      "The navigate profile's path planner (controller/nav/path_planner.hpp): A* on a grid of the "
      "map's floor.",
      kPlannerKeys, [](auto& config) -> auto& { return config.controller.navigate.planner; }));
  sections.push_back(makeSection(
      "controller.navigate.follow_path",
      "The navigate profile's path following (controller/nav/follow_path.hpp), as ARIA's "
      "ArActionGoto.",
      kFollowPathKeys, [](auto& config) -> auto& { return config.controller.navigate.follow; },
      {{"min_vel_mm_s", "max_vel_mm_s"}}));
  sections.push_back(makeSection(
      "sim", "The simulated robot: physics, traction, stall bits, sonar and odometry noise.",
      kSimKeys, [](auto& config) -> auto& { return config.sim; },
      {{"sonar_min_range_mm", "sonar_max_range_mm"},
       {"stall_speed_fraction", "stall_clear_fraction"}}));
  sections.push_back(makeSection(
      "link.robot", "The Pioneer client's timings (serial or TCP).", kPioneerLinkKeys,
      [](auto& config) -> auto& { return config.link.robot; }));
  sections.push_back(makeSection("link.vision", "The vision client's timings (--vision tcp:...).",
                                 kVisionLinkKeys,
                                 [](auto& config) -> auto& { return config.link.vision; },
                                 {{"reconnect_initial_backoff_s", "reconnect_max_backoff_s"}}));
  sections.push_back(makeSection(
      "lighting",
      "What --lighting random draws, per trial: a uniform range (_min .. _max) for each value "
      "and a probability for each optional effect.",
      kLightingKeys, [](auto& config) -> auto& { return config.lighting; },
      {{"brightness_min", "brightness_max"},
       {"temperature_shift_min", "temperature_shift_max"},
       {"spot_intensity_min", "spot_intensity_max"},
       {"spot_cone_min_deg", "spot_cone_max_deg"},
       {"shadow_count_min", "shadow_count_max"},
       {"shadow_darkness_min", "shadow_darkness_max"},
       {"shadow_size_min_mm", "shadow_size_max_mm"},
       {"noise_sigma_min", "noise_sigma_max"},
       {"blur_sigma_min_px", "blur_sigma_max_px"}}));
  sections.push_back(
      makeSection("realism.sim",
                  "What --realism randomized draws for the simulated robot and sonar, per trial "
                  "(world/sim_realism.hpp; docs/realism.md gives each range's source).",
                  kSimRealismKeys, [](auto& config) -> auto& { return config.realism.sim; },
                  {{"turn_slip_full_slide_min", "turn_slip_full_slide_max"},
                   {"motor_lag_min_s", "motor_lag_max_s"},
                   {"specular_max_incidence_min_deg", "specular_max_incidence_max_deg"},
                   {"crosstalk_probability_min", "crosstalk_probability_max"},
                   {"soft_echo_strength_min", "soft_echo_strength_max"}}));
  sections.push_back(makeSection(
      "realism.camera",
      "What --realism randomized draws for the webcam, per trial: its mount and lens as they "
      "really are (the detector believes [camera]) and its sensor's behaviour "
      "(render/camera_realism.hpp; docs/realism.md gives each range's source).",
      kCameraRealismKeys, [](auto& config) -> auto& { return config.realism.camera; },
      {{"distortion_k1_min", "distortion_k1_max"},
       {"distortion_k2_min", "distortion_k2_max"},
       {"exposure_target_level_min", "exposure_target_level_max"},
       {"exposure_time_constant_min_frames", "exposure_time_constant_max_frames"},
       {"white_balance_time_constant_min_frames", "white_balance_time_constant_max_frames"},
       {"mjpeg_quality_min", "mjpeg_quality_max"},
       {"exposure_time_min_s", "exposure_time_max_s"},
       {"readout_time_min_s", "readout_time_max_s"},
       {"latency_min_s", "latency_max_s"},
       {"dropped_frame_probability_min", "dropped_frame_probability_max"},
       {"repeated_frame_probability_min", "repeated_frame_probability_max"}}));
  sections.push_back(makeSection(
      "realism.scene",
      "What --realism randomized draws for the floor and the tape, per trial (the detector knows "
      "only the map; render/scene_realism.hpp, docs/realism.md gives each range's source).",
      kSceneRealismKeys, [](auto& config) -> auto& { return config.realism.scene; },
      {{"floor_contrast_min", "floor_contrast_max"},
       {"tile_size_min_mm", "tile_size_max_mm"},
       {"grout_width_min_mm", "grout_width_max_mm"},
       {"grout_darkness_min", "grout_darkness_max"},
       {"floor_gloss_min", "floor_gloss_max"},
       {"floor_shininess_min", "floor_shininess_max"},
       {"tape_saturation_scale_min", "tape_saturation_scale_max"},
       {"tape_value_scale_min", "tape_value_scale_max"},
       {"scuff_count_min", "scuff_count_max"},
       {"scuff_size_min_mm", "scuff_size_max_mm"},
       {"scuff_strength_min", "scuff_strength_max"},
       {"torn_corner_min_mm", "torn_corner_max_mm"},
       {"strip_gap_min_mm", "strip_gap_max_mm"},
       {"strip_gap_position_min", "strip_gap_position_max"},
       {"furniture_shadow_darkness_min", "furniture_shadow_darkness_max"},
       {"robot_shadow_darkness_min", "robot_shadow_darkness_max"},
       {"lamp_power_scale_min", "lamp_power_scale_max"}}));
  return sections;
}

}  // namespace

const std::vector<ConfigSection>& configSections() {
  static const std::vector<ConfigSection> sections = buildSections();
  return sections;
}

const ConfigField* ConfigSection::find(std::string_view key) const {
  for (const ConfigField& field : fields) {
    if (field.key == key) return &field;
  }
  return nullptr;
}

}  // namespace speedy::engine
