#include "speedy/controller/docking_controller.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "speedy/controller/docking_constants.hpp"
#include "speedy/robot/random_stream.hpp"

namespace speedy::controller {

namespace {

ControllerConfig validated(ControllerConfig config) {
  if (!std::isfinite(config.cycle_time_s) || config.cycle_time_s <= 0.0) {
    throw std::invalid_argument("controller cycle time must be a positive number of seconds, got " +
                                std::to_string(config.cycle_time_s));
  }
  if (config.effectiveSettings().map_navigation && !config.map) {
    throw std::invalid_argument("the navigate profile needs the lab map (ControllerConfig::map)");
  }
  return config;
}

// How old an observation is at `now_s`; infinite when there never was one.
double ageS(const Observation& observation, double now_s) {
  if (!std::isfinite(observation.taken_at_s)) return kUnbounded;
  return now_s - observation.taken_at_s;
}

}  // namespace

std::string toString(ControllerOutcome outcome) {
  switch (outcome) {
    case ControllerOutcome::kRunning: return "running";
    case ControllerOutcome::kDocked: return "docked";
    case ControllerOutcome::kGaveUp: return "gave_up";
  }
  return "unknown";
}

DockingController::DockingController(ControllerConfig config)
    : config_(validated(std::move(config))),
      board_(config_.effectiveSettings(), config_.camera),
      stall_recover_(config_.stall_recover),
      avoid_front_(config_.avoid_front),
      stale_vision_guard_(board_),
      wander_(board_),
      go_to_green_(board_),
      search_yellow_(board_),
      keep_yellow_(board_),
      reflector_(config_.robot.max_vel_mm_s, board_.settings.max_rot_vel_deg_s) {
  board_.stall_recover = &stall_recover_;
  board_.avoid_front = &avoid_front_;
  board_.wander = &wander_;
  board_.go_to_green = &go_to_green_;
  board_.search_yellow = &search_yellow_;
  board_.keep_yellow = &keep_yellow_;
  board_.random = robot::makeRandomStream(config_.random_seed, "controller");

  if (std::isfinite(board_.settings.vision_freshness_limit_s)) {
    resolver_.addAction(stale_vision_guard_, kStaleVisionGuardPriority);
  }
  resolver_.addAction(stall_recover_, kStallRecoverPriority);
  resolver_.addAction(avoid_front_, kAvoidFrontPriority);
  if (board_.settings.map_navigation) {
    follow_path_ = std::make_unique<nav::FollowPath>(config_.navigate.follow);
    resolver_.addAction(*follow_path_, kFollowPathPriority);
    follow_path_->deactivate();
    navigator_ = std::make_unique<nav::MapNavigator>(*config_.map, board_, *follow_path_,
                                                     config_.robot, config_.random_seed,
                                                     config_.known_start, config_.navigate);
    board_.green_implausible = [this](const Observation& green) {
      return navigator_->greenImplausible(green);
    };
  }
  resolver_.addAction(wander_, kWanderForGreenLandmarkPriority);
  resolver_.addAction(go_to_green_, kGoToGreenLandmarkPriority);
  resolver_.addAction(search_yellow_, kSearchYellowLandmarkPriority);
  resolver_.addAction(keep_yellow_, kKeepYellowLandmarkPriority);
  // As the listing's setRobot(): only the search starts active.
  go_to_green_.deactivate();
  search_yellow_.deactivate();
  keep_yellow_.deactivate();
}

bool DockingController::finished() const { return board_.docked || board_.gave_up; }

ControllerOutcome DockingController::outcome() const {
  if (board_.docked) return ControllerOutcome::kDocked;
  if (board_.gave_up) return ControllerOutcome::kGaveUp;
  return ControllerOutcome::kRunning;
}

DockingState DockingController::state() const {
  if (board_.docked) return DockingState::kDocked;
  if (board_.gave_up) return DockingState::kGaveUp;
  if (navigator_ && navigator_->phase() == nav::NavigatorPhase::kFollow) {
    return DockingState::kNavigate;
  }
  for (const DockingAction* action : {static_cast<const DockingAction*>(&wander_),
                                      static_cast<const DockingAction*>(&go_to_green_),
                                      static_cast<const DockingAction*>(&search_yellow_),
                                      static_cast<const DockingAction*>(&keep_yellow_)}) {
    if (action->isActive()) return action->state();
  }
  return DockingState::kWander;
}

CycleRecord DockingController::step(const robot::RobotStatus& status, VisionSource& vision) {
  CycleRecord record;
  record.cycle = steps_++;
  record.status_cycle = status.cycle;
  record.time_s = status.time_s;
  record.state_before = state();
  const auto finish_record = [&]() {
    record.state = state();
    record.outcome = outcome();
    record.detail = board_.detail;
    record.recoveries = stall_recover_.stepsStarted();
    record.retries = board_.counters.retries;
    record.green_reacquisitions = board_.counters.green_reacquisitions;
    record.yellow_reacquisitions = board_.counters.yellow_reacquisitions;
    record.reacquisitions = record.green_reacquisitions + record.yellow_reacquisitions;
    record.commanded_vel_mm_s = reflector_.commandedVelMmS();
    record.commanded_heading_deg = reflector_.commandedHeadingDeg();
    if (navigator_) {
      record.estimate = navigator_->mapPose();
      record.estimate_std_mm = navigator_->estimate().position_std_mm;
      record.estimate_converged = navigator_->estimate().converged;
      record.particles = navigator_->particleSample(CycleRecord::kMaxParticles);
      record.path = navigator_->path();
    }
  };
  if (finished()) {
    finish_record();
    record.commanded_vel_mm_s = 0.0;
    record.commanded_heading_deg = status.odometry.heading_deg;
    return record;
  }
  // A cycle longer than the status period lets packets pass (half a period of slack for jitter).
  if (last_fired_s_ &&
      status.time_s - *last_fired_s_ < config_.cycle_time_s - 0.5 * config_.robot.status_cycle_s) {
    finish_record();
    return record;
  }
  last_fired_s_ = status.time_s;
  record.fired = true;
  board_.cycle = record.cycle;
  board_.now_s = status.time_s;
  board_.events.clear();

  // The vision request of this cycle: the landmark the current state asked for.
  const ProfileSettings& settings = board_.settings;
  const Landmark request = board_.request;
  const Observation reply = vision.latest(request);
  board_.request_age_s = ageS(reply, status.time_s);
  record.landmark = request;
  record.observation = reply;
  record.observation_age_s = board_.request_age_s;
  record.observation_fresh = !(board_.request_age_s > settings.vision_freshness_limit_s);

  std::optional<Observation> other_reply;  // the other landmark, asked for only when needed
  const CycleContext context{
      status, config_.robot, [&](Landmark wanted) {
        ObservationUse use;
        use.asked_for = wanted;
        if (settings.shared_vision_buffer || wanted == request) {
          use.reading_of = request;
          use.observation = reply;
        } else {
          if (!other_reply) other_reply = vision.latest(wanted);
          use.reading_of = wanted;
          use.observation = *other_reply;
        }
        use.fresh = !(ageS(use.observation, status.time_s) > settings.vision_freshness_limit_s);
        record.observations.push_back(use);
        return use.fresh ? use.observation : Observation::notSeen(use.observation.taken_at_s);
      }};

  if (settings.seek_unseen_floor) board_.coverage.observe(status, config_.robot);
  if (navigator_) navigator_->beforeResolve(context);
  Resolution resolution = resolver_.resolve(context);
  for (const ActionFiring& firing : resolution.firings)
    record.active_actions.push_back(firing.name);
  record.firings = std::move(resolution.firings);
  record.resolved = resolution.desired;

  if (board_.docked || board_.gave_up) {
    // ARIA's robot.stop(): VEL 0 and RVEL 0; the caller then ends the vision session ("2").
    record.commands = {robot::MotionCommand::velocity(0.0), robot::MotionCommand::rotVelocity(0.0)};
    record.docked_declared = board_.docked;
    record.gave_up = board_.gave_up;
    record.vision_finish = true;
    record.events = board_.events;
    finish_record();
    record.commanded_vel_mm_s = 0.0;
    record.commanded_heading_deg = status.odometry.heading_deg;
    return record;
  }
  record.commands = reflector_.reflect(record.resolved, status);
  record.events = board_.events;
  finish_record();
  return record;
}

}  // namespace speedy::controller
