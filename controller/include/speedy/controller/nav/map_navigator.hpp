#pragma once
// The navigate profile's phase logic (profiles.hpp, 15): the robot localizes on the lab map and
// drives there, instead of searching, whenever it knows where it is.
//
//   localize  The improved search (WanderForGreenLandmark) runs while the localizer (Monte Carlo,
//             sonar and odometry; global from an unknown start, tracking from a known one) has not
//             converged. Once the estimate has held still and tight for kSettleS, a path to the
//             staging pose is planned and followed.
//   follow    FollowPath drives the path, the search off; AvoidFront and StallRecover stay above it.
//             The sonar hearing the way blocked adds the echo to the planner as an obstacle and
//             replans (at most max_replans times). AvoidFront reacts only to what the map does
//             not hold: while every echo within its reach (the robot's radius plus its obstacle
//             distance, 620 mm with ARIA's defaults) lies on a mapped surface, it is off, since the
//             path already keeps the body's turning circle and the localization's margin from
//             those (PlannerParams::clearance_mm). Left on, it turns the robot away from the
//             sides of every gap narrower than twice its reach (1.24 m) that the path threads,
//             and the path turns it back: no progress (cluttered.map's 800 mm gap between the
//             shelf and the waste bin). Green seen where the map has the rectangle hands
//             over to GoToGreenLandmark, as the search would. Bounded: path length at
//             bound_speed_mm_s plus slack; a failure (no path, too many replans, too slow, no
//             progress) explores for explore_after_failure_s before planning again.
//   staged    At the staging pose (in front of the green rectangle, facing it, from the map) with no
//             green in view: the search's pan looks round. After max_staging_looks such looks the
//             estimate is not trusted: localization starts afresh.
//   handed over  The approach, alignment and strip following of the improved profile run; when
//             they fail back into the search, navigation resumes from the current estimate.
// A tight estimate that the sonar keeps contradicting (its fit, the share of readings the map
// explains from it, below contradicted_fit for contradicted_updates updates running; see
// LocalizerParams) is dropped: the localizer starts a global localization and the search explores
// again. An estimate whose spread grows again for
// lost_convergence_s while following is given up the same way, without the restart.
// Nothing here depends on a particular room: the staging pose is derived from the map's green
// rectangle, yellow strip and station, the free floor from its walls and obstacles; paths keep the
// robot's clearance from ARIA's ForbiddenLine and ForbiddenArea cairns too (planningMap()).

#include <cstdint>
#include <optional>
#include <vector>

#include "speedy/controller/action.hpp"
#include "speedy/controller/docking_actions.hpp"
#include "speedy/controller/nav/follow_path.hpp"
#include "speedy/controller/nav/likelihood_field.hpp"
#include "speedy/controller/nav/monte_carlo_localizer.hpp"
#include "speedy/controller/nav/path_planner.hpp"
#include "speedy/robot/camera_model.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::controller::nav {

struct NavigatorParams {
  LocalizerParams localizer;
  PlannerParams planner;
  FollowPathParams follow;  // for the FollowPath its owner builds
  // The staging pose: on the line from the station through the green rectangle's centre, this far
  // before the centre, facing it; when that is not free, the nearest free one from the range of
  // distances (steps of staging_step_mm) and lateral shifts up to staging_max_shift_mm.
  double staging_distance_mm = 1200.0;
  double staging_min_distance_mm = 800.0;
  double staging_max_distance_mm = 2500.0;
  double staging_max_shift_mm = 600.0;
  double staging_step_mm = 100.0;
  // Tracking from a known start: the particles' spread around it.
  double known_start_spread_mm = 100.0;
  double known_start_spread_deg = 5.0;
  // Following is bounded by the path's length at this speed plus follow_slack_s.
  double bound_speed_mm_s = 120.0;
  double follow_slack_s = 30.0;
  int max_replans = 8;
  double blocking_obstacle_radius_mm = 150.0;
  double explore_after_failure_s = 20.0;
  // Contradiction: a tight estimate whose fit (PoseEstimate::fit) stays below this.
  double contradicted_fit = 0.6;
  int contradicted_updates = 10;
  double lost_convergence_s = 5.0;
  // No progress: following (not yet turning at the goal), the odometry has stayed within
  // no_progress_mm for no_progress_s, whatever the stall flags say (a body wedged where the
  // estimate says the way is free, AvoidFront and the path turning it back and forth, raises
  // none). The robot escapes by exploring (the search with AvoidFront drives it out) for
  // explore_after_failure_s; max_no_progress such escapes without reaching the staging pose or
  // handing over in between drop the estimate, which put the way there.
  double no_progress_s = 10.0;
  double no_progress_mm = 100.0;
  int max_no_progress = 2;
  int max_staging_looks = 2;
  // Green is plausible when its floor point (through the estimate) is within this distance of the
  // map's green rectangle, plus the share of its range (far pixels project poorly).
  double green_plausible_mm = 700.0;
  double green_plausible_per_range = 0.25;
  // An echo whose end point lies within this distance of a mapped surface is the map's own: it
  // does not block the path (the path keeps clear of it already; AvoidFront guards the rest).
  double expected_echo_mm = 250.0;
  // The navigate profile's approach and strip following (every one, from the staging pose or from
  // a sighting while not localized) at these speeds (ProfileSettings 17; ControllerConfig::
  // effectiveSettings applies them). The improved profile keeps the listing's 100 and 80 mm/s. Its
  // approaches start from chance sightings anywhere in the room; here they mostly start at the
  // staging pose, square to the strip (a failed approach returns there first). The camera's 10
  // frames/s with up to 150 ms of latency see the tape every 20 mm at 200 mm/s, less than a tape's
  // width, at half the Pioneer 1's 400 mm/s; the following keeps the listing's ratio to the
  // approach (80 to 100). The strip ends at the station's end stops: at 160 mm/s the robot is
  // stopped there, as at 80, by the stall of both wheels.
  int approach_vel_mm_s = 200;
  int follow_vel_mm_s = 160;
};

// The estimate held still and tight this long before the robot acts on it.
inline constexpr double kSettleS = 2.0;

enum class NavigatorPhase { kLocalize, kFollow, kHandedOver };
std::string toString(NavigatorPhase phase);  // "localize", "follow", "handed_over"

// The staging pose of `map` for a robot whose centre must keep `planner`'s clearance: throws
// std::invalid_argument naming the map when it has no green rectangle or no free pose near it.
robot::Pose2D stagingPose(const world::LabMap& map, const PathPlanner& planner,
                          const NavigatorParams& params);

// What the MapNavigators of the calling thread have spent, in the thread's CPU time, while timing
// is on there (timeNavigatorsOnThisThread; off, nothing is clocked: each reading of the clock is a
// system call). For benchmarks (`speedy bench trial --profile navigate`).
struct NavigatorTimes {
  double setup_s = 0.0;      // construction: the two distance fields, the planner's grid, the floor
  double localizer_s = 0.0;  // starting and updating the localizer (the camera's sighting included)
  double planner_s = 0.0;    // planning paths, adding and clearing the obstacles they go round
  double navigator_s = 0.0;  // all of beforeResolve(), the localizer's and planner's parts included
  std::uint64_t cycles = 0;  // beforeResolve() calls
  // Cycles by the localizer's and planner's CPU time in them, in whole microseconds: element k
  // counts those of k us, the last one those of at least kCycleCostBins - 1 us.
  static constexpr std::size_t kCycleCostBins = 10000;
  std::vector<std::uint64_t> cycle_cost_us_histogram;
};
void timeNavigatorsOnThisThread(bool on);
NavigatorTimes navigatorTimesOnThisThread();

// What the localizer has shown so far (for the trial's result).
struct LocalizationStats {
  std::optional<double> first_converged_s;  // status time of the first convergence
  int restarts = 0;                         // estimates dropped
  int plans = 0;                            // paths planned (replans included)
  int replans = 0;
  int staging_reached = 0;
  int no_progress = 0;  // escapes after following made no progress
};

class MapNavigator {
 public:
  // `board` is the controller's; `follow` is registered in the resolver by the controller. The map
  // must outlive the navigator. `known_start` (map frame): tracking from there, else global.
  MapNavigator(const world::LabMap& map, DockingBoard& board, FollowPath& follow,
               const robot::Pioneer1Params& robot, std::uint64_t seed,
               std::optional<robot::Pose2D> known_start, NavigatorParams params = {});

  // Before the resolver fires, every controller cycle: updates the localizer and the phase,
  // switches the search and FollowPath on and off, gives FollowPath its path and pose.
  void beforeResolve(const CycleContext& context);

  NavigatorPhase phase() const { return phase_; }
  const PoseEstimate& estimate() const { return estimate_; }
  // The estimate carried on by the odometry since the localizer's last update (map frame).
  const robot::Pose2D& mapPose() const { return map_pose_; }
  const robot::Pose2D& staging() const { return staging_; }
  const LocalizationStats& stats() const { return stats_; }
  const MonteCarloLocalizer& localizer() const { return localizer_; }
  // An even sample of at most `at_most` of the localizer's particles (map frame, heading in deg).
  std::vector<robot::Pose2D> particleSample(std::size_t at_most) const;
  // The waypoints of the path being followed (map frame); empty when none is.
  const std::vector<world::Point2>& path() const { return follow_.waypoints(); }
  // True when the estimate is acted on (actingOnEstimate) and `green` seen from it is not the
  // map's rectangle.
  bool greenImplausible(const Observation& green) const;

 private:
  // beforeResolve() without the timing.
  void step(const CycleContext& context);
  bool trusted() const;
  // Trusted, or being followed: a moment's loss of convergence while following stops neither the
  // path (lost_convergence_s bounds that) nor the judging of green by the estimate that drives it.
  bool actingOnEstimate() const;
  // An echo ending at `echo` (map frame) is a mapped surface's (expected_echo_mm).
  bool mapExplains(world::Point2 echo) const;
  // What the camera shows this cycle, for the localizer: the green observation when this cycle
  // asks for it and it is fresh (ProfileSettings::vision_freshness_limit_s).
  GreenSighting greenSighting(const CycleContext& context) const;
  void startFollowing(const CycleContext& context);
  bool planFrom(const robot::Pose2D& pose);
  void clearObstacles();  // the planner's, timed
  void stopFollowing();
  // True when a sonar reading ends within `reach_mm` of the robot's centre at a point the map does
  // not explain from the estimate (mapExplains).
  bool unmappedEchoWithin(const robot::RobotStatus& status, double reach_mm) const;
  // While following: AvoidFront on only while an echo within its reach is not the map's own.
  void guardAgainstUnmapped(const robot::RobotStatus& status);
  void fail(double now_s);
  void noProgress(const robot::RobotStatus& status);
  void dropLocalization(const robot::RobotStatus& status);
  void handOverToApproach();

  // The thread's CPU time when construction began, while timing is on (NavigatorTimes::setup_s);
  // first, so that it is taken before the other members are built.
  double construction_started_s_;
  const world::LabMap& map_;
  DockingBoard& board_;
  FollowPath& follow_;
  robot::Pioneer1Params robot_;
  std::optional<robot::Pose2D> known_start_;
  NavigatorParams params_;
  LikelihoodField field_;           // what the sonar hears: judging the echoes
  LikelihoodField planning_field_;  // planningMap(): what the path must keep clear of
  PathPlanner planner_;
  MonteCarloLocalizer localizer_;
  robot::Pose2D staging_;

  NavigatorPhase phase_ = NavigatorPhase::kLocalize;
  bool started_ = false;
  PoseEstimate estimate_;
  robot::Pose2D odometry_at_estimate_;
  robot::Pose2D map_pose_;
  std::optional<double> settled_since_s_;
  std::optional<double> unconverged_since_s_;
  int contradicted_run_ = 0;
  double explore_until_s_ = 0.0;
  double follow_deadline_s_ = 0.0;
  int replans_ = 0;
  int staging_looks_ = 0;
  // An approach or attempt failed: the next approach starts at the staging pose, not from a
  // sighting on the way there (which may be the green just lost, seen again). Cleared there, at a
  // hand-over and when the estimate is dropped.
  bool staging_first_ = false;
  // The pan under way is the look round at the staging pose (no green in view there).
  bool staging_look_ = false;
  robot::Pose2D progress_anchor_;  // odometry where following last made progress
  double progress_since_s_ = 0.0;
  int no_progress_run_ = 0;
  LocalizationStats stats_;
};

}  // namespace speedy::controller::nav
