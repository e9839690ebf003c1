#pragma once
// What one action wants the robot to do this cycle, channel by channel, as ARIA's ArActionDesired
// expresses it: translational velocity (mm/s), a heading change relative to the current heading
// (deg), an absolute heading (deg, turned into a heading change before resolution), a rotational
// velocity (deg/s), and limits on the translational and rotational speed. Each channel carries a
// strength in 0..1; a channel with no strength is "not desired".
//
// The combination rules (merge, average) are ARIA's, restated:
// - merge (a higher priority's result takes in a lower one's): the strengths add up to at most 1.0;
//   the value is the strength-weighted mean, the lower priority contributing only the strength that
//   is left. Once a channel holds 1.0, lower priorities cannot change it.
// - average (the actions of one priority): the strength-weighted mean, strengths summed then capped
//   at 1.0.
// - limit channels (max vel, max negative vel, max rot vel) set "use slowest" take the slowest value
//   of everyone who set them, whatever the priority or strength.
// - delta heading and rotational velocity exclude each other: once the result holds one of them,
//   the other one coming from elsewhere is ignored.

namespace speedy::controller {

// ARIA's strength bounds: below kMinStrength a channel counts as not set.
inline constexpr double kNoStrength = 0.0;
inline constexpr double kMinStrength = 0.000001;
inline constexpr double kMaxStrength = 1.0;

class DesiredChannel {
 public:
  // `slowest_is_less`: for a "use slowest" limit, whether the slowest value is the least (max vel,
  // max rot vel) or the greatest (max negative vel, a negative number).
  explicit DesiredChannel(bool slowest_is_less = true) : slowest_is_less_(slowest_is_less) {}

  // Strength is clamped to 0..1; below kMinStrength the channel is unset. `use_slowest` makes this
  // channel combine by the slowest value (limits) rather than by strength.
  void set(double value, double strength, bool use_slowest = false);
  void reset();
  double value() const { return value_; }
  double strength() const { return strength_; }
  bool isSet() const { return strength_ >= kMinStrength; }
  bool usesSlowest() const { return use_slowest_; }

  // `lower` joins this channel (which has precedence) with whatever strength is left.
  void merge(const DesiredChannel& lower);
  // Averaging of one priority level: startAverage, addAverage for each action, endAverage.
  void startAverage();
  void addAverage(const DesiredChannel& other);
  void endAverage();

 private:
  double slowest(double a, double b) const;

  double value_ = 0.0;
  double strength_ = kNoStrength;
  // ARIA's "allow override": true on an unset channel, so that it does not veto the slowest rule.
  bool use_slowest_ = true;
  bool slowest_is_less_ = true;
  double value_total_ = 0.0;
  double strength_total_ = 0.0;
};

class DesiredMotion {
 public:
  DesiredMotion();

  // Setters; strength defaults to full (1.0), as in ARIA.
  void setVel(double vel_mm_s, double strength = kMaxStrength);
  void setDeltaHeading(double delta_heading_deg, double strength = kMaxStrength);
  // An absolute heading. The resolver turns it into a delta heading right after the action fires
  // (accountForRobotHeading); until then the delta heading channel is untouched.
  void setHeading(double heading_deg, double strength = kMaxStrength);
  void setRotVel(double rot_vel_deg_s, double strength = kMaxStrength);
  // Limits: `use_slowest` (the default) takes the slowest of everyone's limit.
  void setMaxVel(double max_vel_mm_s, double strength = kMaxStrength, bool use_slowest = true);
  // `max_neg_vel_mm_s` is the fastest allowed backwards speed, as a negative number (or zero).
  void setMaxNegVel(double max_neg_vel_mm_s, double strength = kMaxStrength,
                    bool use_slowest = true);
  void setMaxRotVel(double max_rot_vel_deg_s, double strength = kMaxStrength,
                    bool use_slowest = true);
  void reset();

  const DesiredChannel& vel() const { return vel_; }
  const DesiredChannel& deltaHeading() const { return delta_heading_; }
  const DesiredChannel& rotVel() const { return rot_vel_; }
  const DesiredChannel& maxVel() const { return max_vel_; }
  const DesiredChannel& maxNegVel() const { return max_neg_vel_; }
  const DesiredChannel& maxRotVel() const { return max_rot_vel_; }
  // The absolute heading set by setHeading and not yet accounted for.
  bool headingSet() const { return heading_set_; }
  double heading() const { return heading_deg_; }
  double headingStrength() const { return heading_strength_; }

  // True when any channel is set (or an absolute heading is pending).
  bool isAnythingDesired() const;

  // Turns a pending absolute heading into a delta heading from `robot_heading_deg`.
  void accountForRobotHeading(double robot_heading_deg);
  // ARIA's bounds: limits may not be negative (max vel, max rot vel) or positive (max neg vel).
  void sanityCheck();

  // Resolver internals (see the header comment). `lower` must have had accountForRobotHeading.
  void merge(const DesiredMotion& lower);
  void startAverage();
  void addAverage(const DesiredMotion& other);
  void endAverage();

 private:
  DesiredChannel vel_;
  DesiredChannel delta_heading_;
  DesiredChannel rot_vel_;
  DesiredChannel max_vel_;
  DesiredChannel max_neg_vel_{false};
  DesiredChannel max_rot_vel_;
  double heading_deg_ = 0.0;
  double heading_strength_ = kNoStrength;
  bool heading_set_ = false;
};

}  // namespace speedy::controller
