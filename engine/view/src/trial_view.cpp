#include "speedy/engine/trial_view.hpp"

#include <fmt/format.h>

namespace speedy::engine {

// The trial's backend as the page sees it: observed (its last status for the cycle events) and, on
// a robot link, with the page's STOP in front of the robot's commands.
class TrialView::StoppableBackend : public TrialBackend {
 public:
  StoppableBackend(TrialBackend& inner, ViewServer& server)
      : observed_(inner, {}), server_(server), base_(*this) {}

  robot::RobotBase& base() override { return base_; }
  controller::VisionSource& vision() override { return observed_.vision(); }
  TruthFn truth() override { return observed_.truth(); }
  const world::DockStation* dock() const override { return observed_.dock(); }
  bool interrupted() const override { return observed_.interrupted() || stopped_.load(); }
  std::string interruptionDetail() const override {
    if (!stopped_.load()) return observed_.interruptionDetail();
    std::lock_guard<std::mutex> lock(mutex_);
    return stop_detail_;
  }
  void endSession(bool controller_declared_docked) override {
    observed_.endSession(controller_declared_docked);
  }

  // Thread-safe: the page's server thread asks, the trial loop acts on it.
  void requestStop() { stop_requested_ = true; }
  robot::RobotStatus lastStatus() const { return observed_.lastStatus(); }
  nlohmann::json linkJson() const { return observed_.linkJson(); }

 private:
  class Base : public robot::RobotBase {
   public:
    explicit Base(StoppableBackend& owner) : owner_(owner) {}
    robot::StatusUpdate nextStatus() override {
      robot::StatusUpdate update = owner_.observed_.base().nextStatus();
      if (update.ok && stop_sent_at_s_) owner_.judgeStop(update.status, *stop_sent_at_s_);
      return update;
    }
    void send(const robot::MotionCommand& command) override {
      if (!owner_.stop_requested_.load()) {
        owner_.observed_.base().send(command);
        return;
      }
      owner_.observed_.base().send(robot::MotionCommand::stop());
      if (!stop_sent_at_s_) {
        stop_sent_at_s_ = owner_.observed_.lastStatus().time_s;
        owner_.server_.publish("stop", {{"state", "sent"}, {"t_robot_s", *stop_sent_at_s_}});
      }
    }
    std::string name() const override { return owner_.observed_.base().name(); }

   private:
    StoppableBackend& owner_;
    std::optional<double> stop_sent_at_s_;  // robot clock (RobotStatus::time_s)
  };

  // After STOP went out at `sent_at_s`: a status with both wheels at rest is the robot's
  // acknowledgement; none within kStopAckTimeoutS ends the run all the same.
  void judgeStop(const robot::RobotStatus& status, double sent_at_s) {
    if (stopped_.load()) return;
    const double after_s = status.time_s - sent_at_s;
    const bool at_rest = status.left_wheel_mm_s == 0.0 && status.right_wheel_mm_s == 0.0;
    if (!at_rest && after_s < kStopAckTimeoutS) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_detail_ = at_rest
                         ? fmt::format(
                               "stopped from the viewer: the robot reported both wheels at rest "
                               "{:.2f} s after STOP",
                               after_s)
                         : fmt::format(
                               "stopped from the viewer: STOP sent, but the robot still reported "
                               "its wheels moving {:.1f} s later",
                               after_s);
    }
    server_.publish("stop", {{"state", at_rest ? "acknowledged" : "unacknowledged"},
                             {"t_robot_s", status.time_s},
                             {"after_s", after_s}});
    stopped_ = true;
  }

  ObservedBackend observed_;
  ViewServer& server_;
  Base base_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> stopped_{false};
  mutable std::mutex mutex_;
  std::string stop_detail_;
};

TrialView::TrialView(Kind kind, const ListenAddress& address, const world::LabMap* map,
                     const Config& config, const std::string& title, const nlohmann::json& settings)
    : kind_(kind), pace_(1.0, false) {
  nlohmann::json scene = viewScene(kind == Kind::kRobot ? ViewMode::kRobot : ViewMode::kSimulation,
                                   title, map, config, settings);
  // The page shows only these controls (`speedy view` has them all).
  scene["controls"] = kind == Kind::kRobot ? nlohmann::json::array({"stop"})
                                           : nlohmann::json::array({"pause", "step", "speed"});
  server_ = std::make_unique<ViewServer>(
      address, scene,
      [this](const std::string& command, const std::map<std::string, std::string>& params) {
        return control(command, params);
      });
}

TrialView::~TrialView() = default;

std::string TrialView::url() const { return server_->url(); }
int TrialView::port() const { return server_->port(); }

TrialBackend& TrialView::observe(TrialBackend& inner) {
  backend_ = std::make_unique<StoppableBackend>(inner, *server_);
  return *backend_;
}

void TrialView::afterCycle(const controller::CycleRecord& record, const TraceRow& row) {
  nlohmann::json cycle = cycleJson(1, record, row, backend_->lastStatus());
  if (kind_ == Kind::kRobot) cycle["link"] = backend_->linkJson();
  server_->publish("cycle", cycle);
  if (kind_ == Kind::kSimulated) pace_.afterCycle(row.time_s, [] { return false; });
}

void TrialView::showFrame(const robot::CameraFrame& frame) {
  if (frame.ok) server_->publishFrame(frame.image_bgr);
}

void TrialView::finish(const TrialResult& result) {
  finished_ = true;
  server_->publish("outcome", {{"trial", 1},
                               {"outcome", toString(result.outcome)},
                               {"detail", result.detail},
                               {"sim_time_s", result.sim_time_s}});
}

ControlReply TrialView::control(const std::string& command,
                                const std::map<std::string, std::string>& params) {
  if (kind_ == Kind::kRobot) {
    if (command != "stop") {
      return {403, "'" + command + "' refused: on a robot the viewer sends only STOP"};
    }
    expectOnlyParams(params, {}, command);
    if (finished_.load() || !backend_) return {409, "the run has ended: the robot was stopped"};
    backend_->requestStop();
    server_->publish("stop", {{"state", "requested"}});
    return {200, "STOP: every command is STOP from the next status cycle"};
  }
  if (std::optional<ControlReply> paced = pace_.control(command, params)) {
    server_->publish("control", {{"trial", 1},
                                 {"running", !finished_.load()},
                                 {"paused", pace_.paused()},
                                 {"speed", pace_.speed()}});
    return *paced;
  }
  return {404, "unknown control '" + command +
                   "': `speedy dock --view` has pause, resume, step and speed (restart, drop, "
                   "lighting and realism are `speedy view`'s)"};
}

}  // namespace speedy::engine
