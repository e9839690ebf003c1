#include "odometry_integrator.hpp"

#include <cmath>
#include <numbers>

#include "speedy/robot/firmware_motion_model.hpp"

namespace speedy::world::detail {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

}  // namespace

OdometryIntegrator::OdometryIntegrator(double wheel_track_mm, const OdometryNoise& noise,
                                       std::mt19937_64 random)
    : wheel_track_mm_(wheel_track_mm), noise_(noise), random_(random) {
  if (noise_.enabled) {
    left_scale_ = 1.0 + noise_.scale_error_sd * normal_(random_);
    right_scale_ = 1.0 + noise_.scale_error_sd * normal_(random_);
  }
}

void OdometryIntegrator::reset(const robot::Pose2D& pose) {
  x_mm_ = pose.x_mm;
  y_mm_ = pose.y_mm;
  heading_deg_ = robot::wrapDeg(pose.heading_deg);
}

double OdometryIntegrator::noisy(double distance_mm, double scale) {
  if (!noise_.enabled || distance_mm == 0.0) return distance_mm;
  return distance_mm * scale +
         noise_.noise_per_sqrt_mm * std::sqrt(std::abs(distance_mm)) * normal_(random_);
}

void OdometryIntegrator::integrate(double left_mm, double right_mm) {
  const double left = noisy(left_mm, left_scale_);
  const double right = noisy(right_mm, right_scale_);
  const double distance_mm = (left + right) / 2.0;
  const double heading_rad = heading_deg_ / kRadToDeg;
  x_mm_ += distance_mm * std::cos(heading_rad);
  y_mm_ += distance_mm * std::sin(heading_rad);
  heading_deg_ += (right - left) / wheel_track_mm_ * kRadToDeg;
  if (heading_deg_ > 180.0 || heading_deg_ <= -180.0) heading_deg_ = robot::wrapDeg(heading_deg_);
}

robot::Pose2D OdometryIntegrator::pose() const { return {x_mm_, y_mm_, heading_deg_}; }

}  // namespace speedy::world::detail
