#include <algorithm>
#include <cmath>
#include <random>

#include "speedy/controller/docking_actions.hpp"
#include "speedy/controller/docking_constants.hpp"
#include "speedy/controller/sonar_view.hpp"
#include "speedy/robot/firmware_motion_model.hpp"

namespace speedy::controller {

WanderForGreenLandmark::WanderForGreenLandmark(DockingBoard& board)
    : DockingAction("WanderForGreenLandmark", board) {}

void WanderForGreenLandmark::resetState() {
  flag_ = Flag::kWander;
  counter_ = 0;
  higher_turn_sign_ = 0;
  ignoring_false_green_ = false;
  last_odometry_.reset();
  course_mm_ = 0.0;
}

void WanderForGreenLandmark::startTurnTo(double course_deg) {
  turn_away_target_deg_ = course_deg;
  flag_ = Flag::kTurnAway;
  counter_ = 0;
  course_mm_ = 0.0;
  board_.note(DockingEvent::kTurnAwayStarted);
}

DockingState WanderForGreenLandmark::state() const {
  return flag_ == Flag::kPanRotation ? DockingState::kPanRotation : DockingState::kWander;
}

std::optional<DesiredMotion> WanderForGreenLandmark::handOverToApproach() {
  counter_ = 0;
  board_.request = Landmark::kGreen;
  flag_ = Flag::kWander;
  board_.note(DockingEvent::kGreenFound);
  board_.handOver(*this, *board_.go_to_green);
  return std::nullopt;
}

std::optional<DesiredMotion> WanderForGreenLandmark::fire(const DesiredMotion& current_desired,
                                                          const CycleContext& context) {
  beginVisit(context);
  const ProfileSettings& settings = board_.settings;
  // The search switches both helpers on (they fire from the next cycle: they rank higher).
  if (!board_.stall_recover->isActive()) board_.stall_recover->activate();
  if (!board_.avoid_front->isActive()) board_.avoid_front->activate();

  // The search bound covers its approaches that lost the green too, until the rectangle is reached.
  if (!board_.search_since_s) board_.search_since_s = context.nowS();
  if (context.nowS() - *board_.search_since_s > settings.search_timeout_s) {
    board_.note(DockingEvent::kPhaseTimeout);
    board_.giveUp(*this, "no green landmark found within the search time limit");
    return std::nullopt;
  }

  const robot::Pose2D& odometry = context.status.odometry;
  if (last_odometry_ && flag_ == Flag::kWander) {
    course_mm_ +=
        std::hypot(odometry.x_mm - last_odometry_->x_mm, odometry.y_mm - last_odometry_->y_mm);
  }
  last_odometry_ = odometry;
  // A course (turn in deg from the heading) the sonar sees clear for kCourseClearMm. Courses
  // behind the sonar ring are never taken: turning round to one that is blocked made the robot
  // swing back and forth between an obstacle and its avoidance.
  const auto clear_course = [&](double turn_deg) {
    if (std::abs(turn_deg) > 90.0) return false;
    const PolarReading closest =
        closestSonarReading(context.status, context.robot, turn_deg - kCourseClearHalfAngleDeg,
                            turn_deg + kCourseClearHalfAngleDeg);
    return !closest.found || closest.range_mm - context.robot.radius_mm > kCourseClearMm;
  };

  const Observation green = context.observation(Landmark::kGreen);
  const bool in_view = green.x != kNotSeen || green.y != kNotSeen;
  const bool ignored =
      in_view &&
      ((settings.false_green_strikes > 0 &&
        board_.isFalseGreen(*greenFloorPointMm(green, odometry, board_.camera), context.nowS())) ||
       (board_.green_implausible && board_.green_implausible(green)));
  if (ignored && !ignoring_false_green_) board_.note(DockingEvent::kFalseGreenIgnored);
  ignoring_false_green_ = ignored;
  const bool seen = in_view && !ignored;
  if (board_.pan_requested) {
    if (flag_ != Flag::kPanRotation) board_.note(DockingEvent::kPanStarted);
    flag_ = Flag::kPanRotation;
  } else if (settings.seek_unseen_floor && flag_ == Flag::kWander &&
             course_mm_ >= kCourseReviewEveryMm) {
    // Now and then: is there much more unseen floor another way?
    course_mm_ = 0.0;
    const std::optional<CoverageCourse> best =
        board_.coverage.bestCourse(odometry, board_.random, clear_course);
    if (best && best->unseen_cells >= board_.coverage.unseenAlong(odometry, odometry.heading_deg) +
                                          kCourseReviewMarginCells) {
      startTurnTo(best->heading_deg);
    }
  }

  // A turn of a higher priority that has just ended starts the turn-away, onwards the way it
  // turned (never back towards the obstacle).
  if (settings.turn_away_max_deg > 0.0 && flag_ != Flag::kPanRotation) {
    const DesiredChannel& higher_turn = current_desired.deltaHeading();
    if (higher_turn.isSet() && higher_turn.value() != 0.0) {
      higher_turn_sign_ = higher_turn.value() > 0.0 ? 1 : -1;
    } else if (higher_turn_sign_ != 0) {
      const int away_sign = higher_turn_sign_;
      higher_turn_sign_ = 0;
      const std::optional<CoverageCourse> best =
          settings.seek_unseen_floor
              ? board_.coverage.bestCourse(odometry, board_.random,
                                           [&](double turn_deg) {
                                             return turn_deg * away_sign >= 0.0 &&
                                                    clear_course(turn_deg);
                                           })
              : std::nullopt;
      if (best) {
        startTurnTo(best->heading_deg);
      } else {
        std::uniform_real_distribution<double> more_deg(settings.turn_away_min_deg,
                                                        settings.turn_away_max_deg);
        startTurnTo(robot::wrapDeg(odometry.heading_deg + away_sign * more_deg(board_.random)));
      }
    }
  }

  DesiredMotion desired;
  switch (flag_) {
    case Flag::kPanRotation:
      board_.pan_requested = false;
      if (seen) return handOverToApproach();
      if (++counter_ == settings.pan_cycles) {
        counter_ = 0;
        flag_ = Flag::kWander;
        board_.note(DockingEvent::kPanFinished);
        return std::nullopt;
      }
      desired.setVel(0.0);
      desired.setDeltaHeading(kWanderAngle);
      break;
    case Flag::kTurnAway: {
      if (seen) return handOverToApproach();
      const double remaining_deg = robot::wrapDeg(turn_away_target_deg_ - odometry.heading_deg);
      if (std::abs(remaining_deg) > kTurnAwayDoneDeg && ++counter_ <= kTurnAwayMaxCycles) {
        desired.setVel(0.0);
        desired.setDeltaHeading(std::clamp(remaining_deg, -1.0 * kWanderAngle, 1.0 * kWanderAngle));
        break;
      }
      counter_ = 0;
      flag_ = Flag::kWander;
      [[fallthrough]];
    }
    case Flag::kWander:
      if (seen) return handOverToApproach();
      desired.setVel(settings.wander_velocity_mm_s);
      desired.setDeltaHeading(0.0);
      break;
  }
  board_.request = Landmark::kGreen;
  return desired;
}

}  // namespace speedy::controller
