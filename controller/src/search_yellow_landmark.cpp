#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "speedy/controller/docking_actions.hpp"
#include "speedy/controller/docking_constants.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::controller {

SearchYellowLandmark::SearchYellowLandmark(DockingBoard& board)
    : DockingAction("SearchYellowLandmark", board) {}

void SearchYellowLandmark::resetState() {
  flag_ = Flag::kRotation;
  counter_ = 0;
  search_angle_deg_ = kSearchAngle;
  last_sighting_.reset();
  strip_heading_deg_.reset();
}

void SearchYellowLandmark::noteOffCentre(int yellow_x, const CycleContext& context) {
  // The heading the robot had when the frame was taken: the frame is older than the status by
  // the camera's latency (up to 150 ms, 3 deg at the 20 deg/s of the turn).
  const Observation& yellow = context.observation(Landmark::kYellow);
  const double age_s = std::max(0.0, context.nowS() - yellow.taken_at_s);
  const double heading_deg =
      robot::wrapDeg(context.status.odometry.heading_deg -
                     (std::isfinite(age_s) ? context.status.rot_vel_deg_s * age_s : 0.0));
  // Two sightings on opposite sides of the centre within the band's width of turn are the same
  // straight strip: it crossed the centre between them. The band's x is about proportional to the
  // strip's bearing, so the strip lies where x interpolates to 0. Wider apart they may be two
  // passes of a turn, and no heading between them is known.
  if (last_sighting_ && (last_sighting_->x < 0) != (yellow_x < 0)) {
    const double swung_deg = robot::wrapDeg(heading_deg - last_sighting_->heading_deg);
    if (std::abs(swung_deg) < board_.camera.horizontalFovDeg()) {
      const double share = static_cast<double>(last_sighting_->x) / (last_sighting_->x - yellow_x);
      strip_heading_deg_ = robot::wrapDeg(last_sighting_->heading_deg + share * swung_deg);
    }
  }
  last_sighting_ = Sighting{yellow_x, heading_deg};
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
  if (board_.settings.align_across_unseen_centre && flag_ == Flag::kRotation &&
      yellow_x != kNotSeen && std::abs(yellow_x) >= kAlignmentTolerance) {
    noteOffCentre(yellow_x, context);
  }
  if (yellow_x == kNotSeen) {
    // Not in view at the first turn: the way the map shows the strip, the shorter way round.
    if (flag_ == Flag::kRotation && counter_ == 0 && board_.strip_heading_hint_deg) {
      const double remaining_deg =
          robot::wrapDeg(*board_.strip_heading_hint_deg - context.status.odometry.heading_deg);
      search_angle_deg_ = remaining_deg > 0.0 ? -kSearchAngle : kSearchAngle;
    }
    yellow_x = kYellowMax;
  } else if (board_.settings.search_turns_towards_strip && yellow_x != 0) {
    // Turning left moves the image to the right: a strip on the left (x < 0) needs a left turn.
    search_angle_deg_ = yellow_x < 0 ? -kSearchAngle : kSearchAngle;
  }

  DesiredMotion desired;
  // Aligned with the strip: stand still this cycle and keep to it from the next.
  const auto startKeeping = [&] {
    flag_ = Flag::kStopBeforeKeep;
    board_.request = Landmark::kYellow;
    counter_ = 0;
    board_.note(DockingEvent::kAligned);
    desired.setVel(0.0);
    desired.setDeltaHeading(0.0);
  };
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
        startKeeping();
        break;
      }
      if (strip_heading_deg_) {
        // Seen on both sides, never centred: the strip is unseen where the band crosses it (a
        // gap in the tape at the band's distance from the rectangle; the band's sides look at
        // farther floor, beyond the gap). Turn back to it; the follower's gap bridge drives over
        // the gap on that heading.
        const double remaining_deg =
            robot::wrapDeg(*strip_heading_deg_ - context.status.odometry.heading_deg);
        if (std::abs(remaining_deg) <= kTurnAwayDoneDeg) {
          startKeeping();
          break;
        }
        desired.setVel(0.0);
        desired.setDeltaHeading(std::clamp(remaining_deg, 1.0 * kSearchAngle, -1.0 * kSearchAngle));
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
