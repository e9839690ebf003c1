#include "speedy/controller/docking_actions.hpp"
#include "speedy/controller/docking_constants.hpp"

namespace speedy::controller {

GoToGreenLandmark::GoToGreenLandmark(DockingBoard& board)
    : DockingAction("GoToGreenLandmark", board), lost_counter_(kGreenLost) {}

void GoToGreenLandmark::resetState() {
  flag_ = Flag::kGo;
  lost_counter_ = kGreenLost;
  near_counter_ = 0;
}

DockingState GoToGreenLandmark::state() const {
  switch (flag_) {
    case Flag::kGo: return DockingState::kGoToGreen;
    case Flag::kLostTemp: return DockingState::kGreenLost;
    case Flag::kNear: return DockingState::kNearGreen;
  }
  return DockingState::kGoToGreen;
}

double GoToGreenLandmark::steering(int green_x) const {
  if (board_.settings.literal_arithmetic) return (kXOffset - green_x) / kGoFactor;
  return static_cast<double>(kXOffset - green_x) / kGoFactor;
}

void GoToGreenLandmark::approach(const Observation& green, DesiredMotion& desired) {
  if (green.y > kYThreshold) {
    flag_ = Flag::kNear;
    board_.note(DockingEvent::kGreenReached);
    desired.setVel(kNearVelocity);
    desired.setDeltaHeading(0.0);
  } else if (green.y < kYThreshold || !board_.settings.literal_arithmetic) {
    desired.setVel(board_.settings.approach_vel_mm_s);
    desired.setDeltaHeading(steering(green.x));
  }
}

std::optional<DesiredMotion> GoToGreenLandmark::fire(const DesiredMotion&,
                                                     const CycleContext& context) {
  beginVisit(context);
  if (timeInVisitS(context) > board_.settings.approach_timeout_s) {
    board_.note(DockingEvent::kPhaseTimeout);
    board_.failApproach(*this, true);
    return std::nullopt;
  }

  const Observation green = context.observation(Landmark::kGreen);
  const bool lost = green.x == kNotSeen && green.y == kNotSeen;
  if (!lost && board_.settings.false_green_strikes > 0) {
    board_.last_green_mm = greenFloorPointMm(green, context.status.odometry, board_.camera);
  }
  DesiredMotion desired;
  switch (flag_) {
    case Flag::kGo:
      if (lost) {
        flag_ = Flag::kLostTemp;
        board_.note(DockingEvent::kGreenLost);
        desired.setVel(lostSpeed(--lost_counter_, kGreenLost, board_.settings.approach_vel_mm_s));
      } else {
        approach(green, desired);
      }
      break;
    case Flag::kLostTemp:
      if (lost) {
        if (--lost_counter_ == 0) {
          lost_counter_ = kGreenLost;
          board_.request = Landmark::kGreen;
          board_.note(DockingEvent::kGreenLostForGood);
          board_.failApproach(*this, board_.settings.pan_after_green_lost);
          return std::nullopt;
        }
        desired.setVel(lostSpeed(lost_counter_, kGreenLost, board_.settings.approach_vel_mm_s));
        break;
      }
      lost_counter_ = kGreenLost;
      flag_ = Flag::kGo;
      ++board_.counters.green_reacquisitions;
      board_.note(DockingEvent::kGreenReacquired);
      if (!board_.settings.lost_falls_through_to_near) {
        // A sighting that ends a loss is a sighting like any other, and GO's tests apply to it,
        // the near row included. The centroid is below row 220 only over the last 10 cm or so
        // before the rectangle leaves the image's bottom edge (about a second at 100 mm/s), so
        // when the green flickers there (a dropped frame, a tape hue at the edge of the
        // detector's gate) each of those sightings may be a re-acquisition: taken only for "go",
        // the robot drove onto the rectangle, lost it below the image and counted the approach
        // as lost with the rectangle under its wheels.
        approach(green, desired);
        break;
      }
      desired.setVel(board_.settings.approach_vel_mm_s);
      desired.setDeltaHeading(steering(green.x));
      // The listing's missing break: the re-acquisition also runs the NEAR case.
      board_.note(DockingEvent::kNearFallThrough);
      [[fallthrough]];
    case Flag::kNear:
      if (++near_counter_ == kNearStop) {
        near_counter_ = 0;
        flag_ = Flag::kGo;
        board_.request = Landmark::kYellow;
        board_.note(DockingEvent::kNearDone);
        board_.search_since_s.reset();  // the search is over: the attempt begins
        board_.clearLostGreen();
        board_.handOver(*this, *board_.search_yellow);
        return std::nullopt;
      }
      desired.setVel(kNearVelocity);
      desired.setDeltaHeading(0.0);
      break;
  }
  board_.request = Landmark::kGreen;
  return desired;
}

}  // namespace speedy::controller
