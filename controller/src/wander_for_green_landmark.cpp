#include "speedy/controller/docking_actions.hpp"
#include "speedy/controller/docking_constants.hpp"

namespace speedy::controller {

WanderForGreenLandmark::WanderForGreenLandmark(DockingBoard& board)
    : DockingAction("WanderForGreenLandmark", board) {}

void WanderForGreenLandmark::resetState() {
  flag_ = Flag::kWander;
  counter_ = 0;
}

DockingState WanderForGreenLandmark::state() const {
  return flag_ == Flag::kPanRotation ? DockingState::kPanRotation : DockingState::kWander;
}

std::optional<DesiredMotion> WanderForGreenLandmark::fire(const DesiredMotion&,
                                                          const CycleContext& context) {
  beginVisit(context);
  // The search switches both helpers on (they fire from the next cycle: they rank higher).
  if (!board_.stall_recover->isActive()) board_.stall_recover->activate();
  if (!board_.avoid_front->isActive()) board_.avoid_front->activate();

  // The search bound covers its approaches that lost the green too, until the rectangle is reached.
  if (!board_.search_since_s) board_.search_since_s = context.nowS();
  if (context.nowS() - *board_.search_since_s > board_.settings.search_timeout_s) {
    board_.note(DockingEvent::kPhaseTimeout);
    board_.giveUp(*this, "no green landmark found within the search time limit");
    return std::nullopt;
  }

  const Observation green = context.observation(Landmark::kGreen);
  const bool seen = green.x != kNotSeen || green.y != kNotSeen;
  if (board_.pan_requested) {
    if (flag_ != Flag::kPanRotation) board_.note(DockingEvent::kPanStarted);
    flag_ = Flag::kPanRotation;
  }

  DesiredMotion desired;
  switch (flag_) {
    case Flag::kPanRotation:
      board_.pan_requested = false;
      if (seen) {
        counter_ = 0;
        board_.request = Landmark::kGreen;
        flag_ = Flag::kWander;
        board_.note(DockingEvent::kGreenFound);
        board_.handOver(*this, *board_.go_to_green);
        return std::nullopt;
      }
      if (++counter_ == board_.settings.pan_cycles) {
        counter_ = 0;
        flag_ = Flag::kWander;
        board_.note(DockingEvent::kPanFinished);
        return std::nullopt;
      }
      desired.setVel(0.0);
      desired.setDeltaHeading(kWanderAngle);
      break;
    case Flag::kWander:
      if (seen) {
        counter_ = 0;
        board_.request = Landmark::kGreen;
        flag_ = Flag::kWander;
        board_.note(DockingEvent::kGreenFound);
        board_.handOver(*this, *board_.go_to_green);
        return std::nullopt;
      }
      desired.setVel(kWanderVelocity);
      desired.setDeltaHeading(0.0);
      break;
  }
  board_.request = Landmark::kGreen;
  return desired;
}

}  // namespace speedy::controller
