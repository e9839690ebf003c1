#include "speedy/engine/trial.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "speedy/engine/batch_stats.hpp"
#include "speedy/robot/firmware_motion_model.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::engine {

namespace {

using robot::kDegToRad;

nlohmann::json poseJson(const robot::Pose2D& pose) {
  return {{"x_mm", pose.x_mm}, {"y_mm", pose.y_mm}, {"heading_deg", pose.heading_deg}};
}

template <typename T>
nlohmann::json optionalJson(const std::optional<T>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

// Reads the keys of one JSON object strictly: each asked for once, wrongly typed or missing keys
// and keys nobody asked for are errors naming the key.
class StrictObject {
 public:
  StrictObject(const nlohmann::json& json, std::string what) : json_(json), what_(std::move(what)) {
    if (!json_.is_object()) fail("", "is not a JSON object");
  }
  bool has(const std::string& key) const { return json_.contains(key); }
  const nlohmann::json& at(const std::string& key) {
    const auto found = json_.find(key);
    if (found == json_.end()) fail(key, "is missing");
    used_.push_back(key);
    return *found;
  }
  double number(const std::string& key) {
    const nlohmann::json& value = at(key);
    if (!value.is_number()) fail(key, "is not a number");
    return value.get<double>();
  }
  std::optional<double> optionalNumber(const std::string& key) {
    if (at(key).is_null()) return std::nullopt;
    return number(key);
  }
  int integer(const std::string& key) {
    const nlohmann::json& value = at(key);
    if (!value.is_number_integer()) fail(key, "is not an integer");
    return value.get<int>();
  }
  bool boolean(const std::string& key) {
    const nlohmann::json& value = at(key);
    if (!value.is_boolean()) fail(key, "is not true or false");
    return value.get<bool>();
  }
  std::string string(const std::string& key) {
    const nlohmann::json& value = at(key);
    if (!value.is_string()) fail(key, "is not a string");
    return value.get<std::string>();
  }
  std::optional<robot::Pose2D> optionalPose(const std::string& key) {
    if (at(key).is_null()) return std::nullopt;
    StrictObject pose(at(key), what_ + " key \"" + key + "\"");
    robot::Pose2D result{pose.number("x_mm"), pose.number("y_mm"), pose.number("heading_deg")};
    pose.finish();
    return result;
  }
  // Throws for a key nobody read.
  void finish() const {
    for (const auto& [key, value] : json_.items()) {
      if (std::find(used_.begin(), used_.end(), key) == used_.end()) fail(key, "is not known");
    }
  }
  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw std::invalid_argument(what_ + (key.empty() ? "" : ": key \"" + key + "\"") + " " + why);
  }

 private:
  const nlohmann::json& json_;
  std::string what_;
  std::vector<std::string> used_;
};

// Gathers the localizer's estimate against the truth, cycle by cycle.
class LocalizationTally {
 public:
  void add(double time_s, const robot::Pose2D& estimate, bool converged,
           const robot::Pose2D& truth) {
    if (!converged) {
      wrong_since_s_ = kNotWrong;
      return;
    }
    if (!result_.converge_time_s) result_.converge_time_s = time_s;
    const double error_mm = std::hypot(estimate.x_mm - truth.x_mm, estimate.y_mm - truth.y_mm);
    position_errors_mm_.push_back(error_mm);
    heading_errors_deg_.push_back(
        std::abs(robot::wrapDeg(estimate.heading_deg - truth.heading_deg)));
    if (error_mm <= kWrongConvergenceMm) {
      wrong_since_s_ = kNotWrong;
      return;
    }
    if (std::isnan(wrong_since_s_)) wrong_since_s_ = time_s;
    result_.longest_wrong_convergence_s =
        std::max(result_.longest_wrong_convergence_s, time_s - wrong_since_s_);
    if (result_.longest_wrong_convergence_s > kWrongConvergenceS) result_.wrong_convergence = true;
  }
  LocalizationResult result() const {
    LocalizationResult result = result_;
    if (!position_errors_mm_.empty()) {
      result.position_error_p50_mm = percentile(position_errors_mm_, 50);
      result.position_error_p95_mm = percentile(position_errors_mm_, 95);
      result.heading_error_p50_deg = percentile(heading_errors_deg_, 50);
      result.heading_error_p95_deg = percentile(heading_errors_deg_, 95);
    }
    return result;
  }

 private:
  LocalizationResult result_;
  std::vector<double> position_errors_mm_;
  std::vector<double> heading_errors_deg_;
  // Since when the converged estimate has been wrong; NaN while it is not.
  static constexpr double kNotWrong = std::numeric_limits<double>::quiet_NaN();
  double wrong_since_s_ = kNotWrong;
};

robot::Pose2D unknownPose() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {nan, nan, nan};
}

}  // namespace

std::string toString(Outcome outcome) {
  switch (outcome) {
    case Outcome::kDocked: return "DOCKED";
    case Outcome::kFalseDock: return "FALSE_DOCK";
    case Outcome::kTimeout: return "TIMEOUT";
    case Outcome::kStuck: return "STUCK";
    case Outcome::kGaveUp: return "GAVE_UP";
    case Outcome::kLinkLost: return "LINK_LOST";
    case Outcome::kInterrupted: return "INTERRUPTED";
    case Outcome::kClientFailed: return "CLIENT_FAILED";
    case Outcome::kError: return "ERROR";
  }
  return "ERROR";
}

Outcome parseOutcome(const std::string& text) {
  for (const Outcome outcome :
       {Outcome::kDocked, Outcome::kFalseDock, Outcome::kTimeout, Outcome::kStuck, Outcome::kGaveUp,
        Outcome::kLinkLost, Outcome::kInterrupted, Outcome::kClientFailed, Outcome::kError}) {
    if (toString(outcome) == text) return outcome;
  }
  throw std::invalid_argument("unknown trial outcome '" + text + "'");
}

DockError dockError(const world::DockStation& dock, const robot::Pose2D& pose) {
  const robot::Pose2D& docked = dock.docked_pose;
  const double c = std::cos(docked.heading_deg * kDegToRad);
  const double s = std::sin(docked.heading_deg * kDegToRad);
  const double dx = pose.x_mm - docked.x_mm;
  const double dy = pose.y_mm - docked.y_mm;
  DockError error;
  error.depth_mm = -(c * dx + s * dy);  // positive: the robot stopped short of the end stops
  error.lateral_mm = -s * dx + c * dy;
  error.heading_deg = robot::wrapDeg(pose.heading_deg - docked.heading_deg);
  return error;
}

bool isDocked(const world::DockStation& dock, const TruthSample& truth) {
  const DockError error = dockError(dock, truth.pose);
  const bool posed = std::abs(error.lateral_mm) <= kDockLateralToleranceMm &&
                     std::abs(error.heading_deg) <= kDockHeadingToleranceDeg &&
                     std::abs(error.depth_mm) <= kDockDepthToleranceMm;
  const bool touching =
      truth.contacts_touched.value_or(true) && truth.both_end_stops_touched.value_or(true);
  return posed && touching;
}

TrialResult runDockingLoop(robot::RobotBase& base, controller::VisionSource& vision,
                           controller::DockingController& controller,
                           const world::DockStation* dock, const TruthFn& truth,
                           const LoopOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  TrialResult result;
  std::optional<TruthSample> last_truth;
  robot::Pose2D stuck_anchor;
  double stuck_anchor_time_s = 0.0;
  double previous_time_s = std::numeric_limits<double>::quiet_NaN();
  double start_time_s = std::numeric_limits<double>::quiet_NaN();
  bool finished_by_limit = false;
  std::optional<LocalizationTally> localization;

  if (truth) {
    last_truth = truth();
    if (last_truth) {
      result.start_pose = last_truth->pose;
      stuck_anchor = last_truth->pose;
    }
  }

  const auto interrupted = [&options] { return options.interrupted && options.interrupted(); };
  while (!controller.finished()) {
    const robot::StatusUpdate update = base.nextStatus();
    if (interrupted()) {
      result.outcome = Outcome::kInterrupted;
      result.detail = options.interruption_detail
                          ? options.interruption_detail()
                          : "interrupted (SIGINT/SIGTERM): the robot was stopped";
      finished_by_limit = true;
      break;
    }
    if (!update.ok) {
      result.outcome = Outcome::kLinkLost;
      result.detail = update.error;
      finished_by_limit = true;
      break;
    }
    const robot::RobotStatus& status = update.status;
    if (std::isnan(start_time_s)) {
      start_time_s = status.time_s;
      stuck_anchor_time_s = status.time_s;
    }
    const controller::CycleRecord record = controller.step(status, vision);
    for (const robot::MotionCommand& command : record.commands) base.send(command);

    if (!std::isnan(previous_time_s)) {
      result.time_in_state_s[controller::toString(record.state)] += status.time_s - previous_time_s;
    }
    previous_time_s = status.time_s;
    result.sim_time_s = status.time_s - start_time_s;

    std::optional<TruthSample> now_truth = truth ? truth() : std::nullopt;
    if (now_truth) {
      if (last_truth) {
        result.path_length_mm += std::hypot(now_truth->pose.x_mm - last_truth->pose.x_mm,
                                            now_truth->pose.y_mm - last_truth->pose.y_mm);
      }
      last_truth = now_truth;
      if (std::hypot(now_truth->pose.x_mm - stuck_anchor.x_mm,
                     now_truth->pose.y_mm - stuck_anchor.y_mm) > kStuckRadiusMm) {
        stuck_anchor = now_truth->pose;
        stuck_anchor_time_s = status.time_s;
      }
    }

    TraceRow row;
    row.time_s = result.sim_time_s;
    row.state = record.state;
    row.true_pose = now_truth ? now_truth->pose : unknownPose();
    row.odometry = status.odometry;
    row.landmark = record.landmark == controller::Landmark::kGreen ? "green" : "yellow";
    row.obs_x = record.observation.x;
    row.obs_y = record.observation.y;
    row.cmd_vel_mm_s = record.commanded_vel_mm_s;
    row.cmd_heading_deg = record.commanded_heading_deg;
    row.left_stalled = status.left_stalled;
    row.right_stalled = status.right_stalled;
    row.estimate = record.estimate.value_or(unknownPose());
    row.estimate_std_mm =
        record.estimate ? record.estimate_std_mm : std::numeric_limits<double>::quiet_NaN();
    row.estimate_converged = record.estimate_converged;
    if (options.keep_trace || options.on_cycle) {  // up to 200 poses: copied only when used
      row.particles = record.particles;
      row.path = record.path;
    }
    row.events = record.events;
    if (record.estimate && now_truth) {
      if (!localization) localization.emplace();
      localization->add(result.sim_time_s, *record.estimate, record.estimate_converged,
                        now_truth->pose);
    }
    if (options.keep_trace) result.trace.push_back(row);
    if (options.on_cycle) options.on_cycle(record, row);

    result.recoveries = record.recoveries;
    result.reacquisitions = record.reacquisitions;
    result.retries = record.retries;

    if (controller.finished()) break;
    if (result.sim_time_s >= options.limits.max_time_s) {
      result.outcome = Outcome::kTimeout;
      result.detail = "no docking within the time cap";
      finished_by_limit = true;
      break;
    }
    if (now_truth && status.time_s - stuck_anchor_time_s >= options.limits.stuck_after_s) {
      result.outcome = Outcome::kStuck;
      result.detail = "the robot stayed within " +
                      std::to_string(static_cast<int>(kStuckRadiusMm)) + " mm for " +
                      std::to_string(static_cast<int>(options.limits.stuck_after_s)) + " s";
      finished_by_limit = true;
      break;
    }
  }

  // Stop the robot whatever happened; a lost link may refuse it.
  base.send(robot::MotionCommand::stop());

  if (!finished_by_limit) {
    const controller::ControllerOutcome verdict = controller.outcome();
    if (verdict == controller::ControllerOutcome::kDocked) {
      result.controller_declared_docked = true;
      if (last_truth && dock) {
        result.outcome = isDocked(*dock, *last_truth) ? Outcome::kDocked : Outcome::kFalseDock;
        result.detail = result.outcome == Outcome::kDocked
                            ? "in the station against both end stops"
                            : "the controller declared docked outside the station";
      } else {
        result.outcome = Outcome::kDocked;
        result.detail = "the controller's verdict (no ground truth on this backend): unverified";
      }
      if (result.outcome == Outcome::kDocked) result.time_to_dock_s = result.sim_time_s;
    } else {
      result.outcome = Outcome::kGaveUp;
      result.detail = "the controller gave up";
    }
  }
  if (last_truth) {
    result.final_pose = last_truth->pose;
    if (dock) {
      const DockError error = dockError(*dock, last_truth->pose);
      result.lateral_error_mm = error.lateral_mm;
      result.heading_error_deg = error.heading_deg;
    }
  }
  if (localization) result.localization = localization->result();
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

TrialResult trialResultFromJson(const nlohmann::json& json,
                                const std::vector<std::string>& caller_keys) {
  StrictObject object(json, "trial record");
  TrialResult result;
  try {
    result.outcome = parseOutcome(object.string("outcome"));
  } catch (const std::invalid_argument& error) {
    object.fail("outcome", std::string("is not an outcome: ") + error.what());
  }
  result.detail = object.string("detail");
  result.sim_time_s = object.number("sim_time_s");
  result.wall_time_s = object.number("wall_time_s");
  result.time_to_dock_s = object.optionalNumber("time_to_dock_s");
  const nlohmann::json& states = object.at("time_in_state_s");
  if (!states.is_object()) object.fail("time_in_state_s", "is not an object");
  for (const auto& [state, seconds] : states.items()) {
    if (!seconds.is_number()) object.fail("time_in_state_s", "holds a non-number for " + state);
    result.time_in_state_s[state] = seconds.get<double>();
  }
  result.path_length_mm = object.number("path_length_mm");
  result.recoveries = object.integer("recoveries");
  result.reacquisitions = object.integer("reacquisitions");
  result.retries = object.integer("retries");
  result.controller_declared_docked = object.boolean("controller_declared_docked");
  result.start_pose = object.optionalPose("start_pose");
  result.final_pose = object.optionalPose("final_pose");
  result.lateral_error_mm = object.optionalNumber("lateral_error_mm");
  result.heading_error_deg = object.optionalNumber("heading_error_deg");
  if (object.has("localization")) {
    StrictObject part(object.at("localization"), "trial record key \"localization\"");
    LocalizationResult localization;
    localization.converge_time_s = part.optionalNumber("converge_time_s");
    localization.position_error_p50_mm = part.optionalNumber("position_error_p50_mm");
    localization.position_error_p95_mm = part.optionalNumber("position_error_p95_mm");
    localization.heading_error_p50_deg = part.optionalNumber("heading_error_p50_deg");
    localization.heading_error_p95_deg = part.optionalNumber("heading_error_p95_deg");
    localization.longest_wrong_convergence_s = part.number("longest_wrong_convergence_s");
    localization.wrong_convergence = part.boolean("wrong_convergence");
    // The four errors are measured over the same converged cycles: all or none.
    const int errors_given = localization.position_error_p50_mm.has_value() +
                             localization.position_error_p95_mm.has_value() +
                             localization.heading_error_p50_deg.has_value() +
                             localization.heading_error_p95_deg.has_value();
    if (errors_given != 0 && errors_given != 4) {
      throw std::invalid_argument(
          "trial record key \"localization\": the position and heading errors (p50, p95) must be "
          "all numbers or all null");
    }
    part.finish();
    result.localization = localization;
  }
  for (const std::string& key : caller_keys) object.at(key);
  object.finish();
  return result;
}

nlohmann::json toJson(const TrialResult& result) {
  nlohmann::json json;
  json["outcome"] = toString(result.outcome);
  json["detail"] = result.detail;
  json["sim_time_s"] = result.sim_time_s;
  json["wall_time_s"] = result.wall_time_s;
  json["time_to_dock_s"] = optionalJson(result.time_to_dock_s);
  json["time_in_state_s"] = result.time_in_state_s;
  json["path_length_mm"] = result.path_length_mm;
  json["recoveries"] = result.recoveries;
  json["reacquisitions"] = result.reacquisitions;
  json["retries"] = result.retries;
  json["controller_declared_docked"] = result.controller_declared_docked;
  json["start_pose"] = result.start_pose ? poseJson(*result.start_pose) : nlohmann::json(nullptr);
  json["final_pose"] = result.final_pose ? poseJson(*result.final_pose) : nlohmann::json(nullptr);
  json["lateral_error_mm"] = optionalJson(result.lateral_error_mm);
  json["heading_error_deg"] = optionalJson(result.heading_error_deg);
  if (result.localization) {
    const LocalizationResult& localization = *result.localization;
    json["localization"] = {
        {"converge_time_s", optionalJson(localization.converge_time_s)},
        {"position_error_p50_mm", optionalJson(localization.position_error_p50_mm)},
        {"position_error_p95_mm", optionalJson(localization.position_error_p95_mm)},
        {"heading_error_p50_deg", optionalJson(localization.heading_error_p50_deg)},
        {"heading_error_p95_deg", optionalJson(localization.heading_error_p95_deg)},
        {"longest_wrong_convergence_s", localization.longest_wrong_convergence_s},
        {"wrong_convergence", localization.wrong_convergence}};
  }
  return json;
}

}  // namespace speedy::engine
