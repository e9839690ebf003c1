#include <cmath>
#include <cstdlib>

#include "speedy/controller/docking_actions.hpp"
#include "speedy/controller/docking_constants.hpp"

namespace speedy::controller {

KeepYellowLandmark::KeepYellowLandmark(DockingBoard& board)
    : DockingAction("KeepYellowLandmark", board), lost_counter_(kYellowLost) {}

void KeepYellowLandmark::resetState() {
  flag_ = Flag::kGo;
  lost_counter_ = kYellowLost;
  last_centred_cycle_.reset();
}

DockingState KeepYellowLandmark::state() const {
  return flag_ == Flag::kGo ? DockingState::kKeepYellow : DockingState::kYellowLost;
}

double KeepYellowLandmark::steering(int yellow_x) const {
  if (board_.settings.literal_arithmetic) return -yellow_x / kKeepFactor;
  return -static_cast<double>(yellow_x) / kKeepFactor;
}

bool KeepYellowLandmark::dockEvidence() const {
  return last_centred_cycle_ &&
         board_.cycle - *last_centred_cycle_ <=
             static_cast<std::uint64_t>(board_.settings.dock_evidence_cycles);
}

bool KeepYellowLandmark::bridgingGap(const CycleContext& context) const {
  const robot::Pose2D& here = context.status.odometry;
  return std::hypot(here.x_mm - lost_at_.x_mm, here.y_mm - lost_at_.y_mm) <
         board_.settings.strip_gap_bridge_mm;
}

std::optional<DesiredMotion> KeepYellowLandmark::fire(const DesiredMotion&,
                                                      const CycleContext& context) {
  beginVisit(context);
  // Arrival is both motors stalled against the end stops: stall recovery off (from the next cycle).
  if (board_.stall_recover->isActive()) board_.stall_recover->deactivate();

  if (timeInVisitS(context) > board_.settings.follow_timeout_s) {
    board_.note(DockingEvent::kPhaseTimeout);
    board_.failAttempt(*this, true);
    return std::nullopt;
  }

  const int yellow_x = context.observation(Landmark::kYellow).x;
  const bool seen = yellow_x != kNotSeen;
  if (seen && std::abs(yellow_x) < kAlignmentTolerance) last_centred_cycle_ = board_.cycle;

  const bool needs_evidence = board_.settings.dock_needs_yellow_evidence;
  const bool both_stalled = context.status.left_stalled && context.status.right_stalled;
  // The listing checks the stall only in GO; the improved profile also while the strip is out of
  // view, which it is for the last few centimetres into the station.
  if (both_stalled && (flag_ == Flag::kGo || needs_evidence)) {
    if (!needs_evidence || dockEvidence()) {
      board_.docked = true;
      board_.note(DockingEvent::kDocked);
      deactivate();
      return std::nullopt;
    }
    board_.note(DockingEvent::kStallNotDocked);
    board_.failAttempt(*this, true);
    return std::nullopt;
  }

  DesiredMotion desired;
  switch (flag_) {
    case Flag::kGo:
      if (seen) {
        desired.setVel(board_.settings.follow_vel_mm_s);
        desired.setDeltaHeading(steering(yellow_x));
      } else {
        flag_ = Flag::kLostTemp;
        board_.note(DockingEvent::kYellowLost);
        lost_at_ = context.status.odometry;
        desired.setVel(bridgingGap(context) ? board_.settings.follow_vel_mm_s
                                            : lostSpeed(--lost_counter_, kYellowLost,
                                                        board_.settings.follow_vel_mm_s));
      }
      break;
    case Flag::kLostTemp:
      if (!seen) {
        if (bridgingGap(context)) {
          desired.setVel(board_.settings.follow_vel_mm_s);
          break;
        }
        if (--lost_counter_ == 0) {
          lost_counter_ = kYellowLost;
          flag_ = Flag::kGo;
          board_.request = Landmark::kGreen;
          board_.note(DockingEvent::kYellowLostForGood);
          board_.failAttempt(*this, true);
          return std::nullopt;
        }
        desired.setVel(lostSpeed(lost_counter_, kYellowLost, board_.settings.follow_vel_mm_s));
        break;
      }
      lost_counter_ = kYellowLost;
      flag_ = Flag::kGo;
      ++board_.counters.yellow_reacquisitions;
      board_.note(DockingEvent::kYellowReacquired);
      desired.setVel(board_.settings.follow_vel_mm_s);
      desired.setDeltaHeading(steering(yellow_x));
      break;
  }
  board_.request = Landmark::kYellow;
  return desired;
}

}  // namespace speedy::controller
