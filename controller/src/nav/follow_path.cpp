#include "speedy/controller/nav/follow_path.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "speedy/controller/sonar_view.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::controller::nav {

FollowPath::FollowPath(FollowPathParams params) : Action("FollowPath"), params_(params) {}

void FollowPath::setPath(std::vector<world::Point2> waypoints,
                         std::optional<double> goal_heading_deg) {
  waypoints_ = std::move(waypoints);
  goal_heading_deg_ = goal_heading_deg;
  next_ = waypoints_.size() > 1 ? 1 : 0;
  arrived_ = false;
  at_goal_ = false;
  blocked_ = false;
  blocked_count_ = 0;
  blocking_echo_.reset();
}

void FollowPath::clearPath() { setPath({}, std::nullopt); }

std::optional<DesiredMotion> FollowPath::fire(const DesiredMotion&, const CycleContext& context) {
  if (waypoints_.empty()) return std::nullopt;
  DesiredMotion desired;
  if (blocked_) {
    desired.setVel(0.0);
    desired.setDeltaHeading(0.0);
    return desired;
  }
  const auto distance_to = [&](const world::Point2& point) {
    return std::hypot(point.x_mm - pose_.x_mm, point.y_mm - pose_.y_mm);
  };
  while (next_ + 1 < waypoints_.size() &&
         distance_to(waypoints_[next_]) < params_.waypoint_reached_mm) {
    ++next_;
  }
  const world::Point2& target = waypoints_[next_];
  const double to_target_mm = distance_to(target);
  const bool last = next_ + 1 == waypoints_.size();
  if (arrived_ || (last && to_target_mm < params_.goal_reached_mm)) {
    // At the goal: turn on the spot to its heading, then stay.
    at_goal_ = true;
    const double error_deg =
        goal_heading_deg_ ? robot::wrapDeg(*goal_heading_deg_ - pose_.heading_deg) : 0.0;
    desired.setVel(0.0);
    if (std::abs(error_deg) <= params_.goal_heading_tolerance_deg) {
      arrived_ = true;
      desired.setDeltaHeading(0.0);
    } else {
      desired.setDeltaHeading(std::clamp(error_deg, -params_.max_turn_deg, params_.max_turn_deg));
    }
    return desired;
  }
  const double bearing_deg =
      std::atan2(target.y_mm - pose_.y_mm, target.x_mm - pose_.x_mm) * robot::kRadToDeg;
  const double error_deg = robot::wrapDeg(bearing_deg - pose_.heading_deg);
  double vel_mm_s = 0.0;
  if (std::abs(error_deg) < params_.drive_within_deg) {
    vel_mm_s = params_.max_vel_mm_s *
               std::cos(std::abs(error_deg) / params_.drive_within_deg * 0.5 * std::numbers::pi);
    double left_mm = to_target_mm;
    for (std::size_t k = next_; k + 1 < waypoints_.size(); ++k) {
      left_mm += std::hypot(waypoints_[k + 1].x_mm - waypoints_[k].x_mm,
                            waypoints_[k + 1].y_mm - waypoints_[k].y_mm);
    }
    vel_mm_s = std::max(std::min(vel_mm_s, params_.stop_gain_per_s * left_mm),
                        std::min(params_.min_vel_mm_s, vel_mm_s));
    // Something in the way before the waypoint?
    const PolarReading closest = closestSonarReading(context.status, context.robot,
                                                     error_deg - params_.blocked_half_angle_deg,
                                                     error_deg + params_.blocked_half_angle_deg);
    const double beam_rad = (pose_.heading_deg + closest.bearing_deg) * robot::kDegToRad;
    const world::Point2 echo{pose_.x_mm + closest.range_mm * std::cos(beam_rad),
                             pose_.y_mm + closest.range_mm * std::sin(beam_rad)};
    if (closest.found && closest.range_mm < std::min(to_target_mm, params_.blocked_range_mm) &&
        !(expected_echo_ && expected_echo_(echo))) {
      if (++blocked_count_ >= params_.blocked_cycles) {
        blocked_ = true;
        blocking_echo_ = echo;
        desired.setVel(0.0);
        desired.setDeltaHeading(0.0);
        return desired;
      }
    } else {
      blocked_count_ = 0;
    }
  }
  desired.setVel(vel_mm_s);
  desired.setDeltaHeading(std::clamp(error_deg, -params_.max_turn_deg, params_.max_turn_deg));
  return desired;
}

}  // namespace speedy::controller::nav
