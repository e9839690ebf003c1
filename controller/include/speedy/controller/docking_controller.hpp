#pragma once
// The docking controller: the report's navigation program as one object that the trial loop
// (engine/trial.hpp) cycles on the robot's status packets. It sees the robot only through
// robot::RobotStatus and robot::MotionCommand and the vision only through VisionSource, so the same
// code runs in simulation and on Speedy.
//
// Actions and priorities (figure 9): StallRecover 100, AvoidFront 80 (400 mm, 60 mm/s, 15 deg),
// WanderForGreenLandmark 60, GoToGreenLandmark 59, SearchYellowLandmark 58, KeepYellowLandmark 57;
// the improved profile adds StaleVisionGuard 110, the navigate profile FollowPath 70 (below
// AvoidFront and StallRecover, above the search; nav/map_navigator.hpp switches it on). docking_actions.hpp describes the four states,
// profiles.hpp the two profiles.
//
// One cycle (step): ask the vision for the landmark the current state needs, fire and resolve the
// actions (action_resolver.hpp), turn the result into commands (command_reflector.hpp). The cycle is
// chained to the status packets as ARIA chains it: one step per packet (100 ms on a Pioneer).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "speedy/controller/action_resolver.hpp"
#include "speedy/controller/avoid_front.hpp"
#include "speedy/controller/command_reflector.hpp"
#include "speedy/controller/desired_motion.hpp"
#include "speedy/controller/docking_actions.hpp"
#include "speedy/controller/nav/follow_path.hpp"
#include "speedy/controller/nav/map_navigator.hpp"
#include "speedy/controller/profiles.hpp"
#include "speedy/controller/stall_recover.hpp"
#include "speedy/controller/vision_types.hpp"
#include "speedy/robot/camera_model.hpp"
#include "speedy/robot/motion_command.hpp"
#include "speedy/robot/pioneer1.hpp"
#include "speedy/robot/robot_base.hpp"
#include "speedy/robot/robot_status.hpp"

namespace speedy::controller {

enum class ControllerOutcome {
  kRunning,
  kDocked,
  kGaveUp,
};
std::string toString(ControllerOutcome outcome);  // "running", "docked", "gave_up"

struct ControllerConfig {
  Profile profile = Profile::kImproved;
  // Empty: settingsFor(profile). Set to change single knobs (tests, experiments).
  std::optional<ProfileSettings> settings;
  robot::Pioneer1Params robot = robot::pioneer1();
  // The camera the vision's observations come from: the coverage map and the false-green memory
  // place what it sees on the floor through it.
  robot::CameraModel camera;
  // The controller cycle (s). 0.1 fires on every status packet, as ARIA ran the report's program;
  // a longer cycle (0.3: what the report's setCycleTime(300) meant to do) lets packets pass
  // unfired until that much status time has gone by. Every count in the report's constants is in
  // cycles.
  double cycle_time_s = 0.1;
  StallRecoverParams stall_recover;
  AvoidFrontParams avoid_front;
  // Seeds the controller's random stream (the improved wander's turn-aways): the same seed and
  // inputs give the same commands.
  std::uint64_t random_seed = 1;
  // The lab map, for a profile with map_navigation (the navigate profile); not owned, must outlive
  // the controller. Ignored by the other profiles.
  const world::LabMap* map = nullptr;
  // Navigate: where the robot was put down (map frame), when it is known: the localizer tracks
  // from there; empty: global localization.
  std::optional<robot::Pose2D> known_start;
  // Navigate: the localizer's, planner's and path following's parameters.
  nav::NavigatorParams navigate;

  // settings, else settingsFor(profile); with map_navigation, the approach and following speeds
  // are the navigator's (NavigatorParams::approach_vel_mm_s, follow_vel_mm_s).
  ProfileSettings effectiveSettings() const {
    ProfileSettings effective = settings.value_or(settingsFor(profile));
    if (effective.map_navigation) {
      effective.approach_vel_mm_s = navigate.approach_vel_mm_s;
      effective.follow_vel_mm_s = navigate.follow_vel_mm_s;
    }
    return effective;
  }
};

// One reading an action was given.
struct ObservationUse {
  Landmark asked_for = Landmark::kGreen;  // what the action wanted
  Landmark reading_of =
      Landmark::kGreen;     // whose reply it got (differs only with the shared buffer)
  Observation observation;  // as the vision reported it
  bool fresh = true;        // false: older than the freshness limit, handed over as not seen
};

// Everything the controller did in one step, for trial logs and tests.
struct CycleRecord {
  std::uint64_t cycle = 0;         // steps since construction, from 0
  std::uint64_t status_cycle = 0;  // RobotStatus::cycle of the packet that started it
  double time_s = 0.0;             // RobotStatus::time_s of that packet
  bool fired = false;              // false: finished before, or the cycle time let this packet pass

  DockingState state_before = DockingState::kWander;
  DockingState state = DockingState::kWander;  // after the cycle
  std::vector<std::string> active_actions;     // the actions that fired, in firing order
  std::vector<ActionFiring> firings;           // what each of them asked for

  // The vision request of this cycle ("0" green, "1" yellow) and its reply.
  Landmark landmark = Landmark::kGreen;
  Observation observation;
  double observation_age_s = 0.0;
  bool observation_fresh = true;
  std::vector<ObservationUse> observations;  // every reading handed to an action

  DesiredMotion resolved;
  std::vector<robot::MotionCommand> commands;  // to send, in order
  double commanded_vel_mm_s = 0.0;             // the VEL in force after these commands
  double commanded_heading_deg = 0.0;  // the HEAD in force (the heading when rotation stops)

  // Running totals.
  int recoveries = 0;  // StallRecover steps started
  int retries = 0;     // returns to the search after a failed attempt
  int reacquisitions = 0;
  int green_reacquisitions = 0;
  int yellow_reacquisitions = 0;

  std::vector<DockingEvent> events;  // this cycle's
  // Navigate: the localizer's estimate (map frame, carried on by the odometry since its last
  // update), its position spread and whether it counts as converged; empty for the other profiles.
  std::optional<robot::Pose2D> estimate;
  double estimate_std_mm = 0.0;
  bool estimate_converged = false;
  // Navigate, for the live viewer: an even sample of at most kMaxParticles of the localizer's
  // particles (map frame, as at its last update) and the waypoints (map frame) of the path being
  // followed, empty when none is; both empty for the other profiles.
  static constexpr std::size_t kMaxParticles = 200;
  std::vector<robot::Pose2D> particles;
  std::vector<world::Point2> path;
  bool docked_declared = false;  // this cycle declared the docking
  bool gave_up = false;          // this cycle gave up
  bool vision_finish = false;    // send the vision program "2" (finish) now
  ControllerOutcome outcome = ControllerOutcome::kRunning;
  std::string detail;  // why it gave up
};

class DockingController {
 public:
  // Throws std::invalid_argument when config.cycle_time_s is not positive and finite.
  explicit DockingController(ControllerConfig config = {});
  DockingController(const DockingController&) = delete;
  DockingController& operator=(const DockingController&) = delete;

  // One controller cycle: given the status just received, asks `vision` for the landmark this
  // state needs, fires and resolves the actions, and returns the commands to send (VEL and HEAD or
  // RVEL normally; SETV and SETRV too on the first cycle; VEL 0 and RVEL 0 when it docks or gives
  // up) and what it did. After finished(), returns a record with no commands. Status times must not
  // go backwards.
  CycleRecord step(const robot::RobotStatus& status, VisionSource& vision);

  // Docked or gave up: the caller stops cycling (and ends the vision session).
  bool finished() const;
  ControllerOutcome outcome() const;
  DockingState state() const;
  const ControllerConfig& config() const { return config_; }
  const ProfileSettings& settings() const { return board_.settings; }
  const StallRecover& stallRecover() const { return stall_recover_; }
  const AvoidFront& avoidFront() const { return avoid_front_; }
  // The navigate profile's navigator; null for the other profiles.
  const nav::MapNavigator* navigator() const { return navigator_.get(); }

 private:
  ControllerConfig config_;
  DockingBoard board_;
  StallRecover stall_recover_;
  AvoidFront avoid_front_;
  StaleVisionGuard stale_vision_guard_;
  WanderForGreenLandmark wander_;
  GoToGreenLandmark go_to_green_;
  SearchYellowLandmark search_yellow_;
  KeepYellowLandmark keep_yellow_;
  std::unique_ptr<nav::FollowPath> follow_path_;
  std::unique_ptr<nav::MapNavigator> navigator_;
  ActionResolver resolver_;
  CommandReflector reflector_;
  std::uint64_t steps_ = 0;
  std::optional<double> last_fired_s_;
};

}  // namespace speedy::controller
