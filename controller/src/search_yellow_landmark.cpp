#include <cstdlib>

#include "speedy/controller/docking_actions.hpp"
#include "speedy/controller/docking_constants.hpp"

namespace speedy::controller {

SearchYellowLandmark::SearchYellowLandmark(DockingBoard& board)
    : DockingAction("SearchYellowLandmark", board) {}

void SearchYellowLandmark::resetState() {
  flag_ = Flag::kRotation;
  counter_ = 0;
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
  if (yellow_x == kNotSeen) yellow_x = kYellowMax;

  DesiredMotion desired;
  switch (flag_) {
    case Flag::kRotation:
      if (++counter_ == kSearchLimit) {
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
      desired.setDeltaHeading(kSearchAngle);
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
