#pragma once
// Following a planned path, as ARIA's ArActionGoto drives to one goal: each cycle the action turns
// towards the next waypoint and drives when it faces it (slower the more it must turn, and slower
// close to the end), passes on to the next waypoint within a radius of it, and at the last one turns
// on the spot to the goal's heading. The pose is the localizer's, in the map frame, set by its owner
// every cycle before the resolver fires (MapNavigator). It ranks below StallRecover and AvoidFront,
// which keep the body off what the map does not hold; when the sonar hears something in the way
// before the next waypoint for a few cycles (an echo the map does not explain) the action says so
// (blocked()) and stops, and its owner plans again around it.

#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "speedy/controller/action.hpp"
#include "speedy/robot/robot_status.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::controller::nav {

struct FollowPathParams {
  double max_vel_mm_s = 350.0;  // the improved wander's speed
  double min_vel_mm_s = 100.0;  // near the goal
  // Driving stops when the waypoint is more than this far off the heading; below it the speed
  // scales with the cosine of the error, stretched to reach 0 there.
  double drive_within_deg = 35.0;
  double max_turn_deg = 30.0;  // the largest delta heading asked for in one cycle
  // The speed is at most this factor times the distance left to the goal (a gentle stop).
  double stop_gain_per_s = 0.8;
  double waypoint_reached_mm = 250.0;
  double goal_reached_mm = 120.0;
  double goal_heading_tolerance_deg = 6.0;
  // Blocked: a sonar echo within +-blocked_half_angle_deg of the way to the waypoint, nearer than
  // the waypoint and than blocked_range_mm from the robot's centre, for blocked_cycles cycles.
  double blocked_half_angle_deg = 20.0;
  double blocked_range_mm = 900.0;
  int blocked_cycles = 3;
};

class FollowPath : public Action {
 public:
  explicit FollowPath(FollowPathParams params = {});
  const FollowPathParams& params() const { return params_; }

  // A new path (map frame, first point the start); the goal's heading (deg), if it has one.
  void setPath(std::vector<world::Point2> waypoints, std::optional<double> goal_heading_deg);
  void clearPath();
  // The robot's pose in the map frame for this cycle.
  void setPose(const robot::Pose2D& map_pose) { pose_ = map_pose; }
  // Echoes at points (map frame) for which this returns true are the map's own surfaces, which
  // the path already keeps clear of: they never block (empty: every echo may block).
  void setExpectedEcho(std::function<bool(world::Point2)> expected) {
    expected_echo_ = std::move(expected);
  }

  std::optional<DesiredMotion> fire(const DesiredMotion& current_desired,
                                    const CycleContext& context) override;

  bool hasPath() const { return !waypoints_.empty(); }
  bool arrived() const { return arrived_; }
  // At the goal's position, turning on the spot to its heading (or arrived).
  bool atGoal() const { return at_goal_; }
  bool blocked() const { return blocked_; }
  // Where the blocking echo was (map frame), once blocked().
  std::optional<world::Point2> blockingEcho() const { return blocking_echo_; }
  std::size_t nextWaypoint() const { return next_; }
  const std::vector<world::Point2>& waypoints() const { return waypoints_; }

 private:
  FollowPathParams params_;
  std::vector<world::Point2> waypoints_;
  std::optional<double> goal_heading_deg_;
  std::size_t next_ = 0;
  robot::Pose2D pose_;
  bool arrived_ = false;
  bool at_goal_ = false;
  bool blocked_ = false;
  int blocked_count_ = 0;
  std::optional<world::Point2> blocking_echo_;
  std::function<bool(world::Point2)> expected_echo_;
};

}  // namespace speedy::controller::nav
