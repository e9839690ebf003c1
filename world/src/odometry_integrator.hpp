#pragma once
// Dead reckoning from the wheel encoders, as the firmware integrates it, with the encoder errors of
// a real base: a per-run scale error per wheel (tyre diameter, wear) and a random walk per step
// (slip, quantisation). See sim_world.hpp for the figures.

#include <random>

#include "speedy/robot/robot_status.hpp"

namespace speedy::world::detail {

struct OdometryNoise {
  bool enabled = true;
  double scale_error_sd = 0.002;
  double noise_per_sqrt_mm = 0.05;
};

class OdometryIntegrator {
 public:
  // `random` is the run's "odometry" stream; the scale errors are drawn from it here.
  OdometryIntegrator(double wheel_track_mm, const OdometryNoise& noise, std::mt19937_64 random);

  void reset(const robot::Pose2D& pose);
  // Adds one step's encoder distances, mm (forward positive). The position advances along the
  // heading at the start of the step, then the heading turns, matching the physics integrator.
  void integrate(double left_mm, double right_mm);
  // Heading wrapped to (-180, 180].
  robot::Pose2D pose() const;
  double headingDeg() const { return heading_deg_; }

 private:
  double noisy(double distance_mm, double scale);

  double wheel_track_mm_;
  OdometryNoise noise_;
  std::mt19937_64 random_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double left_scale_ = 1.0;
  double right_scale_ = 1.0;
  double x_mm_ = 0.0;
  double y_mm_ = 0.0;
  double heading_deg_ = 0.0;
};

}  // namespace speedy::world::detail
