#pragma once
// One docking trial: a robot base, a vision source and the docking controller, cycled on the
// robot's status clock until the controller finishes, the robot is stuck, or the time cap passes;
// then the outcome is judged from ground truth, never from the controller's word.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "speedy/controller/docking_controller.hpp"
#include "speedy/controller/vision_types.hpp"
#include "speedy/robot/robot_base.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::engine {

// kInterrupted: a run stopped from outside (Ctrl-C, SIGTERM, the viewer's STOP), not by the robot or
// its link.
// kClientFailed: an external client program (batch --client) ended with a failure status or a
// signal before declaring docked.
enum class Outcome {
  kDocked,
  kFalseDock,
  kTimeout,
  kStuck,
  kGaveUp,
  kLinkLost,
  kInterrupted,
  kClientFailed,
  kError
};
std::string toString(Outcome outcome);
// The inverse of toString; throws std::invalid_argument naming the text.
Outcome parseOutcome(const std::string& text);

// How close to the docked pose counts as docked (documented in the README): the robot centre within
// kDockLateralToleranceMm of the dock's centre line, its heading within kDockHeadingToleranceDeg of
// the dock's, and its front pressed against the end stops (centre within kDockDepthToleranceMm of
// the docked pose along the dock axis).
inline constexpr double kDockLateralToleranceMm = 40.0;
inline constexpr double kDockHeadingToleranceDeg = 8.0;
inline constexpr double kDockDepthToleranceMm = 25.0;

// The truth about the robot, where the backend can tell it (simulator, emulator's SIM_STAT).
struct TruthSample {
  robot::Pose2D pose;
  std::optional<bool> contacts_touched;  // unknown where the backend does not say
  std::optional<bool> both_end_stops_touched;
};
using TruthFn = std::function<std::optional<TruthSample>()>;

// Lateral (mm, + = to the docked robot's left) and heading (deg) error of `pose` from the docked
// pose, and its depth error along the dock axis (mm, + = not far enough in).
struct DockError {
  double lateral_mm = 0.0;
  double heading_deg = 0.0;
  double depth_mm = 0.0;
};
DockError dockError(const world::DockStation& dock, const robot::Pose2D& pose);
bool isDocked(const world::DockStation& dock, const TruthSample& truth);

struct TrialLimits {
  double max_time_s = 600.0;  // simulated (or robot) time cap
  // STUCK: the robot's true position stays within kStuckRadiusMm for this long while not finished.
  double stuck_after_s = 60.0;
};
inline constexpr double kStuckRadiusMm = 100.0;

struct TraceRow {
  double time_s = 0.0;
  controller::DockingState state = controller::DockingState::kWander;
  robot::Pose2D true_pose;  // NaN where no truth is known
  robot::Pose2D odometry;
  std::string landmark;
  int obs_x = controller::kNotSeen;
  int obs_y = controller::kNotSeen;
  double cmd_vel_mm_s = 0.0;
  double cmd_heading_deg = 0.0;
  bool left_stalled = false;
  bool right_stalled = false;
  // Navigate profile: the localizer's estimate (NaN for the other profiles), its position spread
  // and whether it had converged; and the controller's events of the cycle.
  robot::Pose2D estimate;
  double estimate_std_mm = 0.0;
  bool estimate_converged = false;
  // Navigate profile: the controller's particle sample and planned path of the cycle (map frame;
  // CycleRecord::particles and ::path), empty for the other profiles. trace.csv does not hold
  // them; writeTraceCsv() puts them in nav.jsonl beside it.
  std::vector<robot::Pose2D> particles;
  std::vector<world::Point2> path;
  std::vector<controller::DockingEvent> events;
};

// Navigate profile: how the localizer's estimate held against ground truth over the trial.
// Wrong convergence: the estimate converged yet more than kWrongConvergenceMm from the truth for
// longer than kWrongConvergenceS without a break.
inline constexpr double kWrongConvergenceMm = 500.0;
inline constexpr double kWrongConvergenceS = 5.0;
struct LocalizationResult {
  std::optional<double> converge_time_s;  // the first cycle with a converged estimate
  // Over the cycles with a converged estimate (empty when there were none): the position error
  // (mm) and the absolute heading error (deg) of the estimate, percentiles 50 and 95.
  std::optional<double> position_error_p50_mm;
  std::optional<double> position_error_p95_mm;
  std::optional<double> heading_error_p50_deg;
  std::optional<double> heading_error_p95_deg;
  double longest_wrong_convergence_s = 0.0;  // the longest such run
  bool wrong_convergence = false;            // it lasted longer than kWrongConvergenceS
};

struct TrialResult {
  Outcome outcome = Outcome::kError;
  std::string detail;  // why: the controller's verdict, the error message...
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  std::optional<double> time_to_dock_s;
  std::map<std::string, double> time_in_state_s;
  double path_length_mm = 0.0;
  int recoveries = 0;      // StallRecover engagements
  int reacquisitions = 0;  // landmark lost then found again
  int retries = 0;         // improved profile: phases restarted
  bool controller_declared_docked = false;
  std::optional<robot::Pose2D> start_pose;
  std::optional<robot::Pose2D> final_pose;
  std::optional<double> lateral_error_mm;
  std::optional<double> heading_error_deg;
  // Navigate profile with ground truth; empty otherwise.
  std::optional<LocalizationResult> localization;
  std::vector<TraceRow> trace;  // filled when asked
};

struct LoopOptions {
  TrialLimits limits;
  bool keep_trace = false;
  // Called after every cycle (for video frames, progress); may be empty.
  std::function<void(const controller::CycleRecord&, const TraceRow&)> on_cycle;
  // True once the run was asked to stop (Ctrl-C on hardware); may be empty. The loop then ends as
  // INTERRUPTED, whatever the robot base answered, with `interruption_detail()` as its detail when
  // given.
  std::function<bool()> interrupted;
  std::function<std::string()> interruption_detail;
};

// Runs the controller against any backend until it finishes, the link is lost, the robot is stuck
// or time runs out, and judges the outcome with `truth` (when it gives nothing, a declared docking
// is reported as the controller's verdict DOCKED with detail "unverified").
TrialResult runDockingLoop(robot::RobotBase& base, controller::VisionSource& vision,
                           controller::DockingController& controller,
                           const world::DockStation* dock, const TruthFn& truth,
                           const LoopOptions& options);

// The JSON object of `result` (outcome, sim_time_s, wall_time_s, time_in_state_s,
// lateral_error_mm, heading_error_deg, ...; not the trace). Wall-clock fields are named wall_*.
// "localization" (converge_time_s, position_error_p50_mm, position_error_p95_mm,
// heading_error_p50_deg, heading_error_p95_deg, longest_wrong_convergence_s, wrong_convergence)
// only when the trial has one, so that the other profiles' records stay as they were.
nlohmann::json toJson(const TrialResult& result);
// The inverse of toJson. Throws std::invalid_argument naming the key that is missing, unknown or of
// the wrong type; `caller_keys` must be present too and are left to the caller to read.
TrialResult trialResultFromJson(const nlohmann::json& json,
                                const std::vector<std::string>& caller_keys = {});

}  // namespace speedy::engine
