#include "speedy/controller/nav/map_navigator.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "speedy/controller/avoid_front.hpp"
#include "speedy/robot/random_stream.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::controller::nav {
namespace {

thread_local bool timing_on = false;
thread_local NavigatorTimes times;

double threadCpuS() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + static_cast<double>(now.tv_nsec) * 1e-9;
}

// Adds the thread's CPU time over its scope to `total_s` while timing is on.
class ScopedCpuTime {
 public:
  explicit ScopedCpuTime(double& total_s)
      : total_s_(timing_on ? &total_s : nullptr), start_s_(total_s_ ? threadCpuS() : 0.0) {}
  ~ScopedCpuTime() {
    if (total_s_) *total_s_ += threadCpuS() - start_s_;
  }
  ScopedCpuTime(const ScopedCpuTime&) = delete;
  ScopedCpuTime& operator=(const ScopedCpuTime&) = delete;

 private:
  double* total_s_;
  double start_s_;
};

// A converged estimate moving this much more than the odometry in one update has jumped.
constexpr double kEstimateJumpMm = 300.0;

// `estimate` (map frame, taken at odometry `at`) carried on by the odometry's motion to `now`.
robot::Pose2D carried(const robot::Pose2D& estimate, const robot::Pose2D& at,
                      const robot::Pose2D& now) {
  const double at_rad = at.heading_deg * robot::kDegToRad;
  const double dx = now.x_mm - at.x_mm, dy = now.y_mm - at.y_mm;
  const double forward_mm = std::cos(at_rad) * dx + std::sin(at_rad) * dy;
  const double left_mm = -std::sin(at_rad) * dx + std::cos(at_rad) * dy;
  const double estimate_rad = estimate.heading_deg * robot::kDegToRad;
  return {estimate.x_mm + std::cos(estimate_rad) * forward_mm - std::sin(estimate_rad) * left_mm,
          estimate.y_mm + std::sin(estimate_rad) * forward_mm + std::cos(estimate_rad) * left_mm,
          robot::wrapDeg(estimate.heading_deg + now.heading_deg - at.heading_deg)};
}

double pathLengthMm(const std::vector<world::Point2>& path) {
  double length_mm = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    length_mm += std::hypot(path[k].x_mm - path[k - 1].x_mm, path[k].y_mm - path[k - 1].y_mm);
  }
  return length_mm;
}

// The way into the station: the green rectangle's centre and the unit direction from it along the
// strip (to the strip's end, else to the station's contacts); throws naming the map without them.
struct ApproachAxis {
  world::Point2 green;
  double ux = 0.0, uy = 0.0;
};

ApproachAxis approachAxis(const world::LabMap& map) {
  if (!map.green) {
    throw std::invalid_argument(map.source + ": the navigate profile needs the green rectangle");
  }
  const world::Point2 green = map.green->area.center;
  std::optional<world::Point2> inwards;
  if (map.yellow) {
    inwards = map.yellow->end;
  } else if (map.dock) {
    inwards = world::Point2{map.dock->contact_pose.x_mm, map.dock->contact_pose.y_mm};
  }
  if (!inwards) {
    throw std::invalid_argument(map.source +
                                ": the navigate profile needs the yellow strip or the station");
  }
  const double ux = inwards->x_mm - green.x_mm, uy = inwards->y_mm - green.y_mm;
  const double length = std::hypot(ux, uy);
  if (length < 1.0) {
    throw std::invalid_argument(map.source + ": the strip's end is at the green rectangle");
  }
  return {green, ux / length, uy / length};
}

}  // namespace

void timeNavigatorsOnThisThread(bool on) {
  timing_on = on;
  if (on && times.cycle_cost_us_histogram.empty()) {
    times.cycle_cost_us_histogram.assign(NavigatorTimes::kCycleCostBins, 0);
  }
}

NavigatorTimes navigatorTimesOnThisThread() { return times; }

std::string toString(NavigatorPhase phase) {
  switch (phase) {
    case NavigatorPhase::kLocalize: return "localize";
    case NavigatorPhase::kFollow: return "follow";
    case NavigatorPhase::kHandedOver: return "handed_over";
  }
  return "unknown";
}

robot::Pose2D stagingPose(const world::LabMap& map, const PathPlanner& planner,
                          const NavigatorParams& params) {
  const auto [green, ux, uy] = approachAxis(map);
  std::optional<robot::Pose2D> best;
  double best_cost = 0.0;
  for (double distance_mm = params.staging_min_distance_mm;
       distance_mm <= params.staging_max_distance_mm + 1e-9;
       distance_mm += params.staging_step_mm) {
    for (double shift_mm = -params.staging_max_shift_mm;
         shift_mm <= params.staging_max_shift_mm + 1e-9; shift_mm += params.staging_step_mm) {
      const world::Point2 at{green.x_mm - ux * distance_mm - uy * shift_mm,
                             green.y_mm - uy * distance_mm + ux * shift_mm};
      if (!planner.isFree(at)) continue;
      const double cost =
          std::abs(distance_mm - params.staging_distance_mm) + 2.0 * std::abs(shift_mm);
      if (!best || cost < best_cost) {
        // Facing the green rectangle from there.
        best = robot::Pose2D{
            at.x_mm, at.y_mm,
            std::atan2(green.y_mm - at.y_mm, green.x_mm - at.x_mm) * robot::kRadToDeg};
        best_cost = cost;
      }
    }
  }
  if (!best) {
    throw std::invalid_argument(map.source +
                                ": no free staging pose in front of the green rectangle");
  }
  return *best;
}

MapNavigator::MapNavigator(const world::LabMap& map, DockingBoard& board, FollowPath& follow,
                           const robot::Pioneer1Params& robot, std::uint64_t seed,
                           std::optional<robot::Pose2D> known_start, NavigatorParams params)
    : construction_started_s_(timing_on ? threadCpuS() : 0.0),
      map_(map),
      board_(board),
      follow_(follow),
      robot_(robot),
      known_start_(known_start),
      params_(params),
      field_(map),
      planning_field_(planningMap(map)),
      planner_(planning_field_, params_.planner, map.forbidden_areas),
      localizer_(map, params_.localizer, robot::deriveSeed(seed, "localizer"), robot, board.camera),
      staging_(stagingPose(map, planner_, params_)) {
  follow_.setExpectedEcho([this](world::Point2 echo) { return mapExplains(echo); });
  if (timing_on) times.setup_s += threadCpuS() - construction_started_s_;
}

std::vector<robot::Pose2D> MapNavigator::particleSample(std::size_t at_most) const {
  const std::vector<Particle>& particles = localizer_.particles();
  const std::size_t count = std::min(at_most, particles.size());
  std::vector<robot::Pose2D> sample;
  sample.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector3d& pose = particles[k * particles.size() / count].pose;
    sample.push_back({pose.x(), pose.y(), robot::wrapDeg(pose.z() * robot::kRadToDeg)});
  }
  return sample;
}

bool MapNavigator::mapExplains(world::Point2 echo) const {
  return field_.distanceMm(echo) < params_.expected_echo_mm;
}

bool MapNavigator::trusted() const {
  return estimate_.converged && settled_since_s_ && board_.now_s - *settled_since_s_ >= kSettleS;
}

bool MapNavigator::actingOnEstimate() const {
  return trusted() || phase_ == NavigatorPhase::kFollow;
}

bool MapNavigator::greenImplausible(const Observation& green) const {
  if (!actingOnEstimate() || !map_.green) return false;
  const std::optional<cv::Point2d> floor = greenFloorPointMm(green, map_pose_, board_.camera);
  if (!floor) return false;
  const double range_mm = std::hypot(floor->x - map_pose_.x_mm, floor->y - map_pose_.y_mm);
  return distanceToBoxMm(map_.green->area, {floor->x, floor->y}) >
         params_.green_plausible_mm + params_.green_plausible_per_range * range_mm;
}

GreenSighting MapNavigator::greenSighting(const CycleContext& context) const {
  GreenSighting sighting;
  // Only the landmark this cycle asks for is read: asking for the other would take another frame.
  if (board_.request != Landmark::kGreen) return sighting;
  const Observation green = context.observation(Landmark::kGreen);
  if (!(context.nowS() - green.taken_at_s <= board_.settings.vision_freshness_limit_s)) {
    return sighting;
  }
  sighting.usable = true;
  if (green.seen()) {
    sighting.floor_mm = board_.camera.floorPointWithin(
        {static_cast<double>(green.x), static_cast<double>(green.y)}, 1e6);
  }
  return sighting;
}

void MapNavigator::beforeResolve(const CycleContext& context) {
  if (!timing_on) {
    step(context);
    return;
  }
  const double parts_before_s = times.localizer_s + times.planner_s;
  {
    const ScopedCpuTime timed(times.navigator_s);
    step(context);
  }
  const double parts_us = (times.localizer_s + times.planner_s - parts_before_s) * 1e6;
  ++times.cycles;
  ++times.cycle_cost_us_histogram[std::min(static_cast<std::size_t>(std::max(0.0, parts_us)),
                                           NavigatorTimes::kCycleCostBins - 1)];
}

void MapNavigator::step(const CycleContext& context) {
  const robot::RobotStatus& status = context.status;
  const double now_s = context.nowS();
  bool updated = false;
  if (!started_) {
    const ScopedCpuTime timed(times.localizer_s);
    if (known_start_) {
      localizer_.startAt(*known_start_, status.odometry, params_.known_start_spread_mm,
                         params_.known_start_spread_deg);
    } else {
      localizer_.startGlobal(status.odometry);
    }
    started_ = true;
    updated = true;
    // Put down where it is known to be: nothing to wait for.
    if (known_start_) settled_since_s_ = now_s - kSettleS;
  } else {
    const ScopedCpuTime timed(times.localizer_s);
    updated = localizer_.update(status, greenSighting(context));
  }
  // Particles just drawn from a sighting the estimate cannot explain spread the belief until the
  // next frames and echoes decide between them and the rest: the estimate acted on stays the one
  // before (carried by the odometry), so that a green thing where the map has none does not make
  // the robot lose its place, nor approach the thing. When the drawn ones win, the estimate
  // jumps to them at a later update.
  if (updated && !localizer_.lastResetFromCamera()) {
    PoseEstimate next;
    {
      const ScopedCpuTime timed(times.localizer_s);
      next = localizer_.estimate();
    }
    // A tight belief that jumps was not the place: it must settle again before it is acted on.
    const bool jumped = estimate_.converged && next.converged &&
                        std::hypot(next.pose.x_mm - map_pose_.x_mm,
                                   next.pose.y_mm - map_pose_.y_mm) > kEstimateJumpMm;
    estimate_ = next;
    odometry_at_estimate_ = status.odometry;
    if (jumped) {
      settled_since_s_ = now_s;
      if (phase_ == NavigatorPhase::kFollow) {
        board_.note(DockingEvent::kNavigationFailed);
        stopFollowing();
        board_.wander->activate();
        phase_ = NavigatorPhase::kLocalize;
      }
    }
  }
  map_pose_ = carried(estimate_.pose, odometry_at_estimate_, status.odometry);
  if (estimate_.converged) {
    if (!settled_since_s_) settled_since_s_ = now_s;
    if (!stats_.first_converged_s) stats_.first_converged_s = now_s;
    unconverged_since_s_.reset();
  } else {
    settled_since_s_.reset();
    if (!unconverged_since_s_) unconverged_since_s_ = now_s;
  }
  if (updated) {
    contradicted_run_ =
        estimate_.tight && estimate_.fit < params_.contradicted_fit ? contradicted_run_ + 1 : 0;
    if (contradicted_run_ >= params_.contradicted_updates) dropLocalization(status);
  }
  follow_.setPose(map_pose_);
  if (trusted()) {
    const auto [green_centre, ux, uy] = approachAxis(map_);
    board_.strip_heading_hint_deg = robot::wrapDeg(
        status.odometry.heading_deg +
        robot::wrapDeg(std::atan2(uy, ux) * robot::kRadToDeg - map_pose_.heading_deg));
  } else {
    board_.strip_heading_hint_deg.reset();
  }

  if (board_.docked || board_.gave_up) return;
  const bool approaching = board_.go_to_green->isActive() || board_.search_yellow->isActive() ||
                           board_.keep_yellow->isActive();
  if (approaching) {
    if (phase_ == NavigatorPhase::kFollow) stopFollowing();
    phase_ = NavigatorPhase::kHandedOver;
    staging_look_ = false;  // a look round that found green is over
    return;
  }
  if (phase_ == NavigatorPhase::kHandedOver) {
    // The approach, the alignment or the following failed: the next approach starts at the
    // staging pose.
    phase_ = NavigatorPhase::kLocalize;
    staging_first_ = true;
  }

  if (phase_ == NavigatorPhase::kLocalize) {
    const bool panning =
        board_.pan_requested || board_.wander->state() == DockingState::kPanRotation;
    if (staging_look_ && !panning) staging_look_ = false;
    const bool may_follow = trusted() && now_s >= explore_until_s_ && board_.wander->isActive();
    // The search's pan looks round for green (after an approach lost it): with the place known,
    // the way to the staging pose replaces it. The look round at the staging pose is the
    // navigator's own and runs its course.
    if (may_follow && panning && !staging_look_) {
      board_.pan_requested = false;
      board_.wander->activate();  // from the pan back to WANDER
      staging_first_ = true;
    }
    if (may_follow && board_.wander->state() == DockingState::kWander && !board_.pan_requested) {
      startFollowing(context);
    }
    return;
  }

  // Following.
  if (board_.search_since_s && now_s - *board_.search_since_s > board_.settings.search_timeout_s) {
    stopFollowing();
    board_.wander->activate();
    board_.note(DockingEvent::kPhaseTimeout);
    board_.giveUp(*board_.wander, "no green landmark found within the search time limit");
    return;
  }
  if (unconverged_since_s_ && now_s - *unconverged_since_s_ > params_.lost_convergence_s) {
    board_.note(DockingEvent::kNavigationFailed);
    stopFollowing();
    board_.wander->activate();
    phase_ = NavigatorPhase::kLocalize;
    return;
  }
  if (std::hypot(status.odometry.x_mm - progress_anchor_.x_mm,
                 status.odometry.y_mm - progress_anchor_.y_mm) > params_.no_progress_mm ||
      follow_.atGoal()) {
    progress_anchor_ = status.odometry;
    progress_since_s_ = now_s;
  } else if (now_s - progress_since_s_ > params_.no_progress_s) {
    noProgress(status);
    return;
  }
  const Observation green = context.observation(Landmark::kGreen);
  // The approach crosses the rectangle towards the station: seen from the station's side of it
  // (past its centre along the strip), it would cross outwards and leave the strip following too
  // little of the strip to reach the centre line; the path goes round to the staging pose.
  const auto [green_centre, ux, uy] = approachAxis(map_);
  const bool station_side =
      actingOnEstimate() &&
      (map_pose_.x_mm - green_centre.x_mm) * ux + (map_pose_.y_mm - green_centre.y_mm) * uy > 0.0;
  if ((green.x != kNotSeen || green.y != kNotSeen) && !greenImplausible(green) && !station_side &&
      (!staging_first_ || follow_.arrived())) {
    handOverToApproach();
    return;
  }
  guardAgainstUnmapped(status);
  if (follow_.blocked()) {
    if (++replans_ > params_.max_replans) {
      fail(now_s);
      return;
    }
    {
      const ScopedCpuTime timed(times.planner_s);
      planner_.addObstacle(*follow_.blockingEcho(), params_.blocking_obstacle_radius_mm);
    }
    board_.note(DockingEvent::kReplanned);
    ++stats_.replans;
    if (!planFrom(map_pose_)) {
      clearObstacles();
      if (!planFrom(map_pose_)) fail(now_s);
    }
    return;
  }
  if (follow_.arrived()) {
    no_progress_run_ = 0;
    ++stats_.staging_reached;
    staging_first_ = false;
    board_.note(DockingEvent::kStagingReached);
    stopFollowing();
    if (++staging_looks_ > params_.max_staging_looks) {
      staging_looks_ = 0;
      dropLocalization(status);
      board_.wander->activate();
      return;
    }
    // No green in view where the map has it: look round.
    board_.pan_requested = true;
    staging_look_ = true;
    board_.wander->activate();
    phase_ = NavigatorPhase::kLocalize;
    return;
  }
  if (now_s > follow_deadline_s_) {
    board_.note(DockingEvent::kPhaseTimeout);
    fail(now_s);
  }
}

bool MapNavigator::planFrom(const robot::Pose2D& pose) {
  std::optional<std::vector<world::Point2>> path;
  {
    const ScopedCpuTime timed(times.planner_s);
    path = planner_.plan({pose.x_mm, pose.y_mm}, {staging_.x_mm, staging_.y_mm});
  }
  if (!path) return false;
  ++stats_.plans;
  follow_deadline_s_ =
      board_.now_s + pathLengthMm(*path) / params_.bound_speed_mm_s + params_.follow_slack_s;
  follow_.setPath(std::move(*path), staging_.heading_deg);
  return true;
}

void MapNavigator::clearObstacles() {
  const ScopedCpuTime timed(times.planner_s);
  planner_.clearObstacles();
}

void MapNavigator::startFollowing(const CycleContext& context) {
  clearObstacles();
  if (!planFrom(map_pose_)) {
    fail(context.nowS());
    return;
  }
  board_.note(DockingEvent::kLocalized);
  if (!board_.search_since_s) board_.search_since_s = context.nowS();
  board_.wander->deactivate();
  if (!board_.stall_recover->isActive()) board_.stall_recover->activate();
  guardAgainstUnmapped(context.status);
  board_.request = Landmark::kGreen;
  follow_.activate();
  progress_anchor_ = context.status.odometry;
  progress_since_s_ = context.nowS();
  replans_ = 0;
  phase_ = NavigatorPhase::kFollow;
}

void MapNavigator::stopFollowing() {
  follow_.clearPath();
  follow_.deactivate();
  if (!board_.avoid_front->isActive()) board_.avoid_front->activate();
}

bool MapNavigator::unmappedEchoWithin(const robot::RobotStatus& status, double reach_mm) const {
  const double heading_rad = map_pose_.heading_deg * robot::kDegToRad;
  for (std::size_t i = 0; i < robot::kSonarCount; ++i) {
    const double range_mm = status.sonar_range_mm[i];
    if (!std::isfinite(range_mm) || range_mm < 0.0 || range_mm >= robot_.sonar_max_range_mm) {
      continue;
    }
    const robot::SonarMount& mount = robot_.sonars[i];
    const double beam_rad = mount.heading_deg * robot::kDegToRad;
    const double x_mm = mount.x_mm + range_mm * std::cos(beam_rad);
    const double y_mm = mount.y_mm + range_mm * std::sin(beam_rad);
    if (std::hypot(x_mm, y_mm) > reach_mm) continue;
    const world::Point2 echo{
        map_pose_.x_mm + std::cos(heading_rad) * x_mm - std::sin(heading_rad) * y_mm,
        map_pose_.y_mm + std::sin(heading_rad) * x_mm + std::cos(heading_rad) * y_mm};
    if (!mapExplains(echo)) return true;
  }
  return false;
}

void MapNavigator::guardAgainstUnmapped(const robot::RobotStatus& status) {
  const auto* avoid = dynamic_cast<const AvoidFront*>(board_.avoid_front);
  // Another avoidance than ARIA's AvoidFront: nothing known about its reach, it stays on.
  if (avoid == nullptr) return;
  const bool needed =
      unmappedEchoWithin(status, robot_.radius_mm + avoid->params().obstacle_distance_mm);
  if (needed && !board_.avoid_front->isActive()) board_.avoid_front->activate();
  if (!needed && board_.avoid_front->isActive()) board_.avoid_front->deactivate();
}

void MapNavigator::fail(double now_s) {
  board_.note(DockingEvent::kNavigationFailed);
  stopFollowing();
  clearObstacles();
  explore_until_s_ = now_s + params_.explore_after_failure_s;
  board_.wander->activate();
  phase_ = NavigatorPhase::kLocalize;
}

void MapNavigator::noProgress(const robot::RobotStatus& status) {
  board_.note(DockingEvent::kNoProgress);
  ++stats_.no_progress;
  if (++no_progress_run_ >= params_.max_no_progress) {
    dropLocalization(status);
    explore_until_s_ = status.time_s + params_.explore_after_failure_s;
    return;
  }
  fail(status.time_s);
}

void MapNavigator::dropLocalization(const robot::RobotStatus& status) {
  board_.note(DockingEvent::kLocalizationDropped);
  ++stats_.restarts;
  {
    const ScopedCpuTime timed(times.localizer_s);
    localizer_.startGlobal(status.odometry);
    estimate_ = localizer_.estimate();
  }
  odometry_at_estimate_ = status.odometry;
  map_pose_ = estimate_.pose;
  settled_since_s_.reset();
  // What the dropped estimate put where starts afresh with the next one.
  staging_first_ = false;
  staging_look_ = false;
  unconverged_since_s_ = status.time_s;
  contradicted_run_ = 0;
  no_progress_run_ = 0;
  if (phase_ == NavigatorPhase::kFollow) {
    stopFollowing();
    board_.wander->activate();
    phase_ = NavigatorPhase::kLocalize;
  }
}

void MapNavigator::handOverToApproach() {
  stopFollowing();
  board_.request = Landmark::kGreen;
  board_.note(DockingEvent::kGreenFound);
  board_.go_to_green->activate();
  staging_first_ = false;
  staging_looks_ = 0;
  no_progress_run_ = 0;
  phase_ = NavigatorPhase::kHandedOver;
}

}  // namespace speedy::controller::nav
