#include <cstdlib>

#include "speedy/controller/docking_actions.hpp"
#include "speedy/controller/docking_constants.hpp"

namespace speedy::controller {

SearchYellowLandmark::SearchYellowLandmark(DockingBoard& board)
    : DockingAction("SearchYellowLandmark", board) {}

void SearchYellowLandmark::resetState() {
  flag_ = Flag::kRotation;
  counter_ = 0;
  search_angle_deg_ = kSearchAngle;
}

DockingState SearchYellowLandmark::state() const {
  return flag_ == Flag::kRotation ? DockingState::kSearchYellow : DockingState::kStopBeforeKeep;
}

std::optional<DesiredMotion> SearchYellowLandmark::fire(const DesiredMotion&,
                                                        const CycleContext& context) {
  beginVisit(context);
  // Aligning turns on the spot next to the station: obstacle avoidance off (from the next cycle).
  if (board_.avoid_front->isActive()) board_.avoid_front->deactivate();

  int yellow_x = context.observation(Landmark::kYellow).x;
  if (yellow_x == kNotSeen) {
    yellow_x = kYellowMax;
  } else if (board_.settings.search_turns_towards_strip && yellow_x != 0) {
    // Turning left moves the image to the right: a strip on the left (x < 0) needs a left turn.
    search_angle_deg_ = yellow_x < 0 ? -kSearchAngle : kSearchAngle;
  }

  DesiredMotion desired;
  switch (flag_) {
    case Flag::kRotation:
      if (++counter_ == board_.settings.search_limit_cycles) {
        counter_ = 0;
        flag_ = Flag::kRotation;
        board_.request = Landmark::kGreen;
        board_.note(DockingEvent::kAlignmentFailed);
        board_.failAttempt(*this, false);
        return std::nullopt;
      }
      if (std::abs(yellow_x) < kAlignmentTolerance) {
        flag_ = Flag::kStopBeforeKeep;
        board_.request = Landmark::kYellow;
        counter_ = 0;
        board_.note(DockingEvent::kAligned);
        desired.setVel(0.0);
        desired.setDeltaHeading(0.0);
        break;
      }
      desired.setVel(0.0);
      desired.setDeltaHeading(search_angle_deg_);
      break;
    case Flag::kStopBeforeKeep:
      if (++counter_ == kStopDuration) {
        // The listing leaves the flag at STOP_BEFORE_KEEP: the next visit skips the rotation
        // unless the profile resets the state on activation.
        counter_ = 0;
        board_.request = Landmark::kYellow;
        board_.note(DockingEvent::kFollowStarted);
        board_.handOver(*this, *board_.keep_yellow);
        return std::nullopt;
      }
      desired.setVel(0.0);
      desired.setDeltaHeading(0.0);
      break;
  }
  board_.request = Landmark::kYellow;
  return desired;
}

}  // namespace speedy::controller
