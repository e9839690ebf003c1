#include "speedy/controller/desired_motion.hpp"

#include <algorithm>
#include <cmath>

#include "speedy/robot/firmware_motion_model.hpp"

namespace speedy::controller {

void DesiredChannel::set(double value, double strength, bool use_slowest) {
  value_ = value;
  strength_ = std::min(strength, kMaxStrength);
  if (strength_ < kMinStrength) strength_ = kNoStrength;
  use_slowest_ = use_slowest;
}

void DesiredChannel::reset() {
  value_ = 0.0;
  strength_ = kNoStrength;
  use_slowest_ = true;
}

double DesiredChannel::slowest(double a, double b) const {
  return slowest_is_less_ ? std::min(a, b) : std::max(a, b);
}

void DesiredChannel::merge(const DesiredChannel& lower) {
  const double old_strength = strength_;
  // The lower priority only gets the strength that is left.
  const double lower_share = std::min(lower.strength_, kMaxStrength - strength_);
  strength_ += lower_share;
  use_slowest_ = use_slowest_ && lower.use_slowest_;
  if (strength_ < kMinStrength) return;
  if (use_slowest_) {
    if (old_strength >= kMinStrength && lower.isSet()) {
      value_ = slowest(value_, lower.value_);
    } else if (lower.isSet()) {
      value_ = lower.value_;
    }
    return;
  }
  value_ = (old_strength * value_ + lower.value_ * lower_share) / strength_;
}

void DesiredChannel::startAverage() {
  value_total_ = value_ * strength_;
  strength_total_ = strength_;
}

void DesiredChannel::addAverage(const DesiredChannel& other) {
  use_slowest_ = use_slowest_ && other.use_slowest_;
  if (use_slowest_ && other.isSet()) {
    // ARIA compares against the averaging object's own strength, which stays zero until
    // endAverage, so within one priority its "slowest" limit is really the last one set. We take
    // the slowest of those already added, which is what its documentation promises.
    const bool have_one = strength_total_ >= kMinStrength;
    value_ = have_one ? slowest(value_, other.value_) : other.value_;
  }
  value_total_ += other.value_ * other.strength_;
  strength_total_ += other.strength_;
}

void DesiredChannel::endAverage() {
  if (strength_total_ < kMinStrength) {
    strength_ = kNoStrength;
    return;
  }
  if (!use_slowest_) value_ = value_total_ / strength_total_;
  strength_ = std::min(strength_total_, kMaxStrength);
}

DesiredMotion::DesiredMotion() { reset(); }

void DesiredMotion::setVel(double vel_mm_s, double strength) { vel_.set(vel_mm_s, strength); }

void DesiredMotion::setDeltaHeading(double delta_heading_deg, double strength) {
  delta_heading_.set(delta_heading_deg, strength);
}

void DesiredMotion::setHeading(double heading_deg, double strength) {
  heading_deg_ = heading_deg;
  heading_strength_ = strength;
  heading_set_ = true;
}

void DesiredMotion::setRotVel(double rot_vel_deg_s, double strength) {
  rot_vel_.set(rot_vel_deg_s, strength);
}

void DesiredMotion::setMaxVel(double max_vel_mm_s, double strength, bool use_slowest) {
  max_vel_.set(max_vel_mm_s, strength, use_slowest);
}

void DesiredMotion::setMaxNegVel(double max_neg_vel_mm_s, double strength, bool use_slowest) {
  max_neg_vel_.set(max_neg_vel_mm_s, strength, use_slowest);
}

void DesiredMotion::setMaxRotVel(double max_rot_vel_deg_s, double strength, bool use_slowest) {
  max_rot_vel_.set(max_rot_vel_deg_s, strength, use_slowest);
}

void DesiredMotion::reset() {
  vel_.reset();
  delta_heading_.reset();
  rot_vel_.reset();
  max_vel_.reset();
  max_neg_vel_.reset();
  max_rot_vel_.reset();
  heading_deg_ = 0.0;
  heading_strength_ = kNoStrength;
  heading_set_ = false;
}

bool DesiredMotion::isAnythingDesired() const {
  return vel_.isSet() || delta_heading_.isSet() || rot_vel_.isSet() || max_vel_.isSet() ||
         max_neg_vel_.isSet() || max_rot_vel_.isSet() ||
         (heading_set_ && heading_strength_ >= kMinStrength);
}

void DesiredMotion::accountForRobotHeading(double robot_heading_deg) {
  if (heading_set_) {
    setDeltaHeading(robot::wrapDeg(heading_deg_ - robot_heading_deg), heading_strength_);
  }
  heading_set_ = false;
}

void DesiredMotion::sanityCheck() {
  const auto bound = [](DesiredChannel& channel, bool lower_bound_zero) {
    if (!channel.isSet()) return;
    const long rounded = std::lround(channel.value());
    if (lower_bound_zero ? rounded < 0 : rounded > 0) {
      channel.set(0.0, channel.strength(), channel.usesSlowest());
    }
  };
  bound(max_vel_, true);
  bound(max_neg_vel_, false);
  bound(max_rot_vel_, true);
}

void DesiredMotion::merge(const DesiredMotion& lower) {
  vel_.merge(lower.vel_);
  // Whichever of delta heading and rot vel the result already holds excludes the other.
  if (delta_heading_.strength() > kNoStrength) {
    delta_heading_.merge(lower.delta_heading_);
  } else if (rot_vel_.strength() > kNoStrength) {
    rot_vel_.merge(lower.rot_vel_);
  } else {
    delta_heading_.merge(lower.delta_heading_);
    rot_vel_.merge(lower.rot_vel_);
  }
  max_vel_.merge(lower.max_vel_);
  max_neg_vel_.merge(lower.max_neg_vel_);
  max_rot_vel_.merge(lower.max_rot_vel_);
}

void DesiredMotion::startAverage() {
  vel_.startAverage();
  delta_heading_.startAverage();
  rot_vel_.startAverage();
  max_vel_.startAverage();
  max_neg_vel_.startAverage();
  max_rot_vel_.startAverage();
}

void DesiredMotion::addAverage(const DesiredMotion& other) {
  vel_.addAverage(other.vel_);
  // ARIA checks rot vel first here (and delta heading first in merge); the averaging object has no
  // strength until endAverage, so in practice both channels are averaged.
  if (rot_vel_.strength() > kNoStrength) {
    rot_vel_.addAverage(other.rot_vel_);
  } else if (delta_heading_.strength() > kNoStrength) {
    delta_heading_.addAverage(other.delta_heading_);
  } else {
    rot_vel_.addAverage(other.rot_vel_);
    delta_heading_.addAverage(other.delta_heading_);
  }
  max_vel_.addAverage(other.max_vel_);
  max_neg_vel_.addAverage(other.max_neg_vel_);
  max_rot_vel_.addAverage(other.max_rot_vel_);
}

void DesiredMotion::endAverage() {
  vel_.endAverage();
  delta_heading_.endAverage();
  rot_vel_.endAverage();
  max_vel_.endAverage();
  max_neg_vel_.endAverage();
  max_rot_vel_.endAverage();
}

}  // namespace speedy::controller
