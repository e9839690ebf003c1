#pragma once
// The four docking actions of the original navigation program (the report's appendix A) and the
// state they share, which the listing kept in globals (DockingBoard). Exactly one of the four is
// active at a time; each hands over to the next from inside its own fire(), as the listing does:
//
//   WanderForGreenLandmark (60)  search: WANDER at 120 mm/s, or the recovery PAN (+10 deg a cycle for
//                                80 cycles) when one was requested; green seen -> GoToGreenLandmark.
//                                Switches StallRecover and AvoidFront on.
//   GoToGreenLandmark (59)       GO at 100 mm/s steering (160 - x) / 10; y > 220 -> NEAR (80 mm/s
//                                straight for 30 cycles) -> SearchYellowLandmark; green lost ->
//                                LOST_TEMP (20 cycles, speed counter / 20 * 100), found again -> GO,
//                                lost for good -> search.
//   SearchYellowLandmark (58)    ROTATION -10 deg a cycle (strip not seen = x 50) until |x| < 20 ->
//                                STOP_BEFORE_KEEP 5 cycles -> KeepYellowLandmark; 100 cycles -> search
//                                (no pan). Switches AvoidFront off.
//   KeepYellowLandmark (57)      80 mm/s steering -x / 5; both motors stalled -> docked; lost ->
//                                LOST_TEMP (20 cycles, speed counter / 20 * 80), lost for good ->
//                                search with the recovery pan. Switches StallRecover off.
//
// Which landmark the vision is asked for follows the listing's type_of_request: green while
// searching and approaching, yellow while aligning and following. The profile (profiles.hpp)
// decides each quirk; these classes implement both behaviours.

#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "speedy/controller/action.hpp"
#include "speedy/controller/coverage_map.hpp"
#include "speedy/controller/profiles.hpp"
#include "speedy/controller/vision_types.hpp"
#include "speedy/robot/camera_model.hpp"

namespace speedy::controller {

// The docking state after a cycle: the active docking action and its internal flag.
enum class DockingState {
  kWander,          // WanderForGreenLandmark, WANDER
  kPanRotation,     // WanderForGreenLandmark, PAN_ROTATION
  kGoToGreen,       // GoToGreenLandmark, GO
  kGreenLost,       // GoToGreenLandmark, LOST_TEMP
  kNearGreen,       // GoToGreenLandmark, NEAR
  kSearchYellow,    // SearchYellowLandmark, ROTATION
  kStopBeforeKeep,  // SearchYellowLandmark, STOP_BEFORE_KEEP
  kKeepYellow,      // KeepYellowLandmark, GO
  kYellowLost,      // KeepYellowLandmark, LOST_TEMP
  kNavigate,        // navigate profile: following the planned path to the staging pose
  kDocked,
  kGaveUp,
};
// "wander", "pan_rotation", "go_to_green", "green_lost", "near_green", "search_yellow",
// "stop_before_keep", "keep_yellow", "yellow_lost", "navigate", "docked", "gave_up".
std::string toString(DockingState state);

// What happened in a cycle, for logs and tests.
enum class DockingEvent {
  kPanStarted,
  kPanFinished,
  kGreenFound,
  kGreenLost,
  kGreenReacquired,
  kNearFallThrough,  // seed: a re-acquisition counted as a near cycle
  kGreenReached,
  kGreenLostForGood,
  kNearDone,
  kAligned,
  kAlignmentFailed,
  kFollowStarted,
  kYellowLost,
  kYellowReacquired,
  kYellowLostForGood,
  kDocked,
  kStallNotDocked,  // improved: both motors stalled without the strip centred recently
  kPhaseTimeout,
  kRetry,
  kGaveUp,
  kTurnAwayStarted,    // improved: the random turn after an avoidance
  kFalseGreenIgnored,  // improved: the search saw green where approaches keep losing it
  kLocalized,          // navigate: the localizer converged and the path to the staging pose starts
  kReplanned,          // navigate: the sonar heard the way blocked, a new path around it
  kStagingReached,     // navigate: at the staging pose
  kNavigationFailed,   // navigate: no path, blocked too often or too slow: explore a while
  kLocalizationDropped,  // navigate: the sonar contradicts the estimate: localize afresh
  kNoProgress,  // navigate: following, the odometry has not moved for a while: escape by exploring
};
std::string toString(DockingEvent event);

struct DockingCounters {
  int retries = 0;  // returns to the search after a failed attempt
  int green_reacquisitions = 0;
  int yellow_reacquisitions = 0;
};

class DockingAction;

// The listing's shared globals plus the improved profile's bookkeeping. Owned by the controller;
// the actions keep a reference.
struct DockingBoard {
  // `robot_camera`: the camera the observations come from (Speedy's webcam by default), through
  // which the coverage map and the false-green memory place what it sees on the floor.
  explicit DockingBoard(ProfileSettings profile_settings,
                        const robot::CameraModel& robot_camera = {})
      : settings(profile_settings), camera(robot_camera), coverage(CoverageMapParams{}, camera) {}

  ProfileSettings settings;
  robot::CameraModel camera;
  // The helpers and the four docking actions (set by the controller before the first cycle).
  Action* stall_recover = nullptr;
  Action* avoid_front = nullptr;
  DockingAction* wander = nullptr;
  DockingAction* go_to_green = nullptr;
  DockingAction* search_yellow = nullptr;
  DockingAction* keep_yellow = nullptr;

  bool pan_requested = false;           // rotation_for_recover
  Landmark request = Landmark::kGreen;  // type_of_request: what the vision is asked for next
  bool docked = false;
  bool gave_up = false;
  std::string detail;  // why it gave up
  // The age (s) of this cycle's reading of `request` (StaleVisionGuard looks at it).
  double request_age_s = kUnbounded;
  std::uint64_t cycle = 0;  // the controller cycle being fired
  double now_s = 0.0;       // its status time
  DockingCounters counters;
  std::vector<DockingEvent> events;  // this cycle's
  // The controller's own random stream (the improved wander's turn-aways), seeded from
  // ControllerConfig::random_seed.
  std::mt19937_64 random;
  // Navigate: true when a green sighting cannot be the rectangle where the localizer puts the robot
  // (empty: no such knowledge). The search ignores such green.
  std::function<bool(const Observation&)> green_implausible;
  // Navigate: the strip's heading (deg, odometry frame) from the map through the localizer's
  // estimate, while the estimate is trusted (empty: no such knowledge). The alignment's turn starts
  // towards it when the strip is not in view.
  std::optional<double> strip_heading_hint_deg;
  // Improved (seek_unseen_floor): what the search has seen, fed by the controller every cycle.
  CoverageMap coverage;

  void note(DockingEvent event) { events.push_back(event); }
  // `from` activates `to` and deactivates itself, as the listing's actions do.
  void handOver(DockingAction& from, DockingAction& to);
  // A failed attempt ends in `from`: back to the search (requesting the pan if `pan`), or, once the
  // profile's max_retries returns have been made, give up. An attempt is what follows reaching the
  // green rectangle (alignment, following, the stall at the end).
  void failAttempt(DockingAction& from, bool pan);
  // The approach lost the green rectangle (or timed out): back to the search, still searching. A
  // retry only when the profile's approach_failure_is_retry says so.
  void failApproach(DockingAction& from, bool pan);
  // The search began at this time (s) and has not reached the rectangle since (empty: not searching).
  std::optional<double> search_since_s;
  void giveUp(DockingAction& from, std::string why);

  // Improved (profiles.hpp, 13): the places where approaches lost the green (odometry frame, mm).
  struct LostGreenPlace {
    cv::Point2d where_mm;
    int strikes = 0;
    double last_s = 0.0;
  };
  std::vector<LostGreenPlace> lost_green_places;
  // Where the approach last saw the green (odometry frame): set by GoToGreenLandmark.
  std::optional<cv::Point2d> last_green_mm;
  // The approach lost the green at last_green_mm (a strike for the place there).
  void strikeLostGreen(double now_s);
  // The approach reached the rectangle at last_green_mm: no distractor there.
  void clearLostGreen();
  // True when green seen at `where_mm` is to be ignored.
  bool isFalseGreen(cv::Point2d where_mm, double now_s) const;
};

// The floor point (odometry frame, mm) of a green sighting, from the robot's odometry pose and the
// geometry of the camera that saw it; empty when not seen. A pixel at or beyond the horizon lands
// 1000 m away.
std::optional<cv::Point2d> greenFloorPointMm(const Observation& green,
                                             const robot::Pose2D& odometry,
                                             const robot::CameraModel& camera);

// Common base: remembers when the action was entered and, when the profile says so, starts each
// visit from a clean state.
class DockingAction : public Action {
 public:
  DockingAction(std::string name, DockingBoard& board);
  void activate() override;
  virtual DockingState state() const = 0;

 protected:
  // Call first in fire(): stamps the time of entry on the first cycle of a visit.
  void beginVisit(const CycleContext& context);
  double timeInVisitS(const CycleContext& context) const { return context.nowS() - entered_s_; }
  virtual void resetState() = 0;
  // The listing's lost-landmark speed: (counter / total) * vel, in integers or exactly.
  double lostSpeed(int counter, int total, int vel_mm_s) const;

  DockingBoard& board_;

 private:
  bool visit_pending_ = true;
  double entered_s_ = 0.0;
};

// The improved profile adds (profiles.hpp, 12, 13) the turn-away, reported as the wander state, and
// ignores green where approaches keep losing it.
class WanderForGreenLandmark : public DockingAction {
 public:
  enum class Flag { kPanRotation, kWander, kTurnAway };
  explicit WanderForGreenLandmark(DockingBoard& board);
  std::optional<DesiredMotion> fire(const DesiredMotion& current_desired,
                                    const CycleContext& context) override;
  DockingState state() const override;
  Flag flag() const { return flag_; }
  int panCycles() const { return counter_; }

 protected:
  void resetState() override;

 private:
  std::optional<DesiredMotion> handOverToApproach();
  void startTurnTo(double course_deg);

  Flag flag_ = Flag::kWander;
  int counter_ = 0;
  int higher_turn_sign_ = 0;  // +1 (left) / -1 while a higher priority turns the robot, else 0
  double turn_away_target_deg_ = 0.0;
  bool ignoring_false_green_ = false;
  std::optional<robot::Pose2D> last_odometry_;
  double course_mm_ = 0.0;  // wandered since the course was last chosen
};

class GoToGreenLandmark : public DockingAction {
 public:
  enum class Flag { kGo, kLostTemp, kNear };
  explicit GoToGreenLandmark(DockingBoard& board);
  std::optional<DesiredMotion> fire(const DesiredMotion& current_desired,
                                    const CycleContext& context) override;
  DockingState state() const override;
  Flag flag() const { return flag_; }
  int nearCycles() const { return near_counter_; }
  int lostCounter() const { return lost_counter_; }

 protected:
  void resetState() override;

 private:
  double steering(int green_x) const;
  // GO with the green seen: below row 220 the rectangle is reached (NEAR), above it steer to it.
  void approach(const Observation& green, DesiredMotion& desired);

  Flag flag_ = Flag::kGo;
  int lost_counter_;
  int near_counter_ = 0;
};

class SearchYellowLandmark : public DockingAction {
 public:
  enum class Flag { kRotation, kStopBeforeKeep };
  explicit SearchYellowLandmark(DockingBoard& board);
  std::optional<DesiredMotion> fire(const DesiredMotion& current_desired,
                                    const CycleContext& context) override;
  DockingState state() const override;
  Flag flag() const { return flag_; }
  int counter() const { return counter_; }
  // The delta heading (deg) each rotation cycle asks for: kSearchAngle, or its opposite after the
  // strip was seen on the left when the profile turns towards the strip.
  double searchAngleDeg() const { return search_angle_deg_; }

 protected:
  void resetState() override;

 private:
  // Improved (align_across_unseen_centre): the last sighting of the strip outside the tolerance,
  // with the heading (odometry) the robot had when its frame was taken, and the heading to turn
  // back to once the strip was seen on both sides without being seen centred between.
  struct Sighting {
    int x = 0;
    double heading_deg = 0.0;
  };
  // Handles a sighting outside the tolerance (align_across_unseen_centre).
  void noteOffCentre(int yellow_x, const CycleContext& context);

  Flag flag_ = Flag::kRotation;
  int counter_ = 0;
  double search_angle_deg_ = kSearchAngle;
  std::optional<Sighting> last_sighting_;
  std::optional<double> strip_heading_deg_;
};

class KeepYellowLandmark : public DockingAction {
 public:
  enum class Flag { kGo, kLostTemp };
  explicit KeepYellowLandmark(DockingBoard& board);
  std::optional<DesiredMotion> fire(const DesiredMotion& current_desired,
                                    const CycleContext& context) override;
  DockingState state() const override;
  Flag flag() const { return flag_; }
  int lostCounter() const { return lost_counter_; }

 protected:
  void resetState() override;

 private:
  double steering(int yellow_x) const;
  // Improved: the strip was seen centred within the evidence window.
  bool dockEvidence() const;
  // The strip out of view, the robot is still within strip_gap_bridge_mm of where it lost it.
  bool bridgingGap(const CycleContext& context) const;

  Flag flag_ = Flag::kGo;
  int lost_counter_;
  robot::Pose2D lost_at_;  // odometry
  std::optional<std::uint64_t> last_centred_cycle_;
};

// Improved profile only: the limiter behind "stale vision slows and stops the robot". From the
// profile's vision_slowdown_start_s the max vel (both directions) ramps from
// stale_reference_vel_mm_s down to 0 at vision_freshness_limit_s; from then on it holds vel 0 and
// rot vel 0 at full strength, above everything else, until a fresh observation arrives.
class StaleVisionGuard : public Action {
 public:
  explicit StaleVisionGuard(const DockingBoard& board);
  std::optional<DesiredMotion> fire(const DesiredMotion& current_desired,
                                    const CycleContext& context) override;

 private:
  const DockingBoard& board_;
};

// Not one of the report's: above StallRecover, so that a blind robot stops first.
inline constexpr int kStaleVisionGuardPriority = 110;

}  // namespace speedy::controller
