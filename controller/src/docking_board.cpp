#include <algorithm>
#include <cmath>
#include <utility>

#include "speedy/controller/docking_actions.hpp"
#include "speedy/robot/camera_model.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::controller {

std::string toString(DockingState state) {
  switch (state) {
    case DockingState::kWander: return "wander";
    case DockingState::kPanRotation: return "pan_rotation";
    case DockingState::kGoToGreen: return "go_to_green";
    case DockingState::kGreenLost: return "green_lost";
    case DockingState::kNearGreen: return "near_green";
    case DockingState::kSearchYellow: return "search_yellow";
    case DockingState::kStopBeforeKeep: return "stop_before_keep";
    case DockingState::kKeepYellow: return "keep_yellow";
    case DockingState::kYellowLost: return "yellow_lost";
    case DockingState::kNavigate: return "navigate";
    case DockingState::kDocked: return "docked";
    case DockingState::kGaveUp: return "gave_up";
  }
  return "unknown";
}

std::string toString(DockingEvent event) {
  switch (event) {
    case DockingEvent::kPanStarted: return "pan started";
    case DockingEvent::kPanFinished: return "pan finished";
    case DockingEvent::kGreenFound: return "green found";
    case DockingEvent::kGreenLost: return "green lost";
    case DockingEvent::kGreenReacquired: return "green reacquired";
    case DockingEvent::kNearFallThrough: return "near cycle by fall-through";
    case DockingEvent::kGreenReached: return "green reached";
    case DockingEvent::kGreenLostForGood: return "green lost for good";
    case DockingEvent::kNearDone: return "near approach done";
    case DockingEvent::kAligned: return "aligned with yellow";
    case DockingEvent::kAlignmentFailed: return "alignment failed";
    case DockingEvent::kFollowStarted: return "following yellow";
    case DockingEvent::kYellowLost: return "yellow lost";
    case DockingEvent::kYellowReacquired: return "yellow reacquired";
    case DockingEvent::kYellowLostForGood: return "yellow lost for good";
    case DockingEvent::kDocked: return "docked";
    case DockingEvent::kStallNotDocked: return "stalled, not docked";
    case DockingEvent::kPhaseTimeout: return "phase timed out";
    case DockingEvent::kRetry: return "retry";
    case DockingEvent::kGaveUp: return "gave up";
    case DockingEvent::kTurnAwayStarted: return "turn-away started";
    case DockingEvent::kFalseGreenIgnored: return "green ignored where approaches lost it";
    case DockingEvent::kLocalized: return "localized";
    case DockingEvent::kReplanned: return "path blocked, replanned";
    case DockingEvent::kStagingReached: return "staging pose reached";
    case DockingEvent::kNavigationFailed: return "navigation failed";
    case DockingEvent::kLocalizationDropped: return "localization dropped";
    case DockingEvent::kNoProgress: return "no progress";
  }
  return "unknown";
}

void DockingBoard::handOver(DockingAction& from, DockingAction& to) {
  to.activate();
  from.deactivate();
}

void DockingBoard::failAttempt(DockingAction& from, bool pan) {
  if (settings.max_retries && counters.retries >= *settings.max_retries) {
    giveUp(from, "no docking after " + std::to_string(counters.retries) + " retries");
    return;
  }
  ++counters.retries;
  note(DockingEvent::kRetry);
  search_since_s.reset();  // a new search begins
  if (pan) pan_requested = true;
  request = Landmark::kGreen;
  handOver(from, *wander);
}

void DockingBoard::failApproach(DockingAction& from, bool pan) {
  if (settings.false_green_strikes > 0) strikeLostGreen(now_s);
  if (settings.approach_failure_is_retry) {
    failAttempt(from, pan);
    return;
  }
  if (pan) pan_requested = true;
  request = Landmark::kGreen;
  handOver(from, *wander);
}

void DockingBoard::strikeLostGreen(double now_s) {
  if (!last_green_mm) return;
  auto place = std::find_if(
      lost_green_places.begin(), lost_green_places.end(), [&](const LostGreenPlace& p) {
        return cv::norm(p.where_mm - *last_green_mm) <= settings.false_green_radius_mm;
      });
  if (place == lost_green_places.end()) {
    lost_green_places.push_back({*last_green_mm, 0, now_s});
    place = std::prev(lost_green_places.end());
  }
  ++place->strikes;
  place->last_s = now_s;
  last_green_mm.reset();
}

void DockingBoard::clearLostGreen() {
  if (!last_green_mm) return;
  std::erase_if(lost_green_places, [&](const LostGreenPlace& p) {
    return cv::norm(p.where_mm - *last_green_mm) <= settings.false_green_radius_mm;
  });
}

bool DockingBoard::isFalseGreen(cv::Point2d where_mm, double now_s) const {
  return std::any_of(lost_green_places.begin(), lost_green_places.end(),
                     [&](const LostGreenPlace& p) {
                       return p.strikes >= settings.false_green_strikes &&
                              now_s - p.last_s <= settings.false_green_memory_s &&
                              cv::norm(p.where_mm - where_mm) <= settings.false_green_radius_mm;
                     });
}

std::optional<cv::Point2d> greenFloorPointMm(const Observation& green,
                                             const robot::Pose2D& odometry,
                                             const robot::CameraModel& camera) {
  if (green.x == kNotSeen && green.y == kNotSeen) return std::nullopt;
  const Eigen::Vector2d floor =
      camera.floorPointWithin({static_cast<double>(green.x), static_cast<double>(green.y)}, 1e6);
  const double heading_rad = robot::degToRad(odometry.heading_deg);
  return cv::Point2d(
      odometry.x_mm + std::cos(heading_rad) * floor.x() - std::sin(heading_rad) * floor.y(),
      odometry.y_mm + std::sin(heading_rad) * floor.x() + std::cos(heading_rad) * floor.y());
}

void DockingBoard::giveUp(DockingAction& from, std::string why) {
  gave_up = true;
  detail = std::move(why);
  note(DockingEvent::kGaveUp);
  from.deactivate();
}

DockingAction::DockingAction(std::string name, DockingBoard& board)
    : Action(std::move(name)), board_(board) {}

void DockingAction::activate() {
  Action::activate();
  visit_pending_ = true;
  if (board_.settings.reset_on_activation) resetState();
}

void DockingAction::beginVisit(const CycleContext& context) {
  if (!visit_pending_) return;
  visit_pending_ = false;
  entered_s_ = context.nowS();
}

double DockingAction::lostSpeed(int counter, int total, int vel_mm_s) const {
  if (board_.settings.integer_lost_speed) return (counter / total) * vel_mm_s;
  return static_cast<double>(counter) * vel_mm_s / total;
}

}  // namespace speedy::controller
