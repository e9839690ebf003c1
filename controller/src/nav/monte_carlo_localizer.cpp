#include "speedy/controller/nav/monte_carlo_localizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <stdexcept>
#include <tuple>

#include <Eigen/Eigenvalues>

#include "speedy/robot/units.hpp"

namespace speedy::controller::nav {
namespace {

double wrapRad(double angle_rad) {
  return robot::wrapDeg(angle_rad * robot::kRadToDeg) * robot::kDegToRad;
}

// `params`, or std::invalid_argument naming what is out of range (before the expected-range table
// is built from them).
const LocalizerParams& checked(const LocalizerParams& params) {
  if (params.min_particles == 0 || params.max_particles < params.min_particles) {
    throw std::invalid_argument("localizer: need 0 < min_particles <= max_particles");
  }
  if (params.cone_rays < 1 || !(params.cone_deg >= 0.0) || !(params.hit_sigma_mm > 0.0) ||
      !(params.max_usable_range_mm > 0.0) || !(params.likelihood_exponent > 0.0) ||
      !(params.short_weight >= 0.0) || !(params.short_mean_free_mm > 0.0)) {
    throw std::invalid_argument(
        "localizer: need cone_rays >= 1, cone_deg >= 0, short_weight >= 0 and positive "
        "hit_sigma_mm, short_mean_free_mm, max_usable_range_mm and likelihood_exponent");
  }
  if (!(params.camera_sigma_mm > 0.0) || !(params.camera_sigma_per_range >= 0.0) ||
      !(params.camera_false_weight > 0.0) || !(params.camera_false_weight < 1.0) ||
      !(params.camera_miss_probability > 0.0) || !(params.camera_miss_probability <= 1.0) ||
      !(params.camera_exponent >= 0.0) || !(params.camera_fit_weight >= 0.0)) {
    throw std::invalid_argument(
        "localizer: need positive camera_sigma_mm, camera_sigma_per_range >= 0, "
        "0 < camera_false_weight < 1, 0 < camera_miss_probability <= 1, camera_exponent >= 0 and "
        "camera_fit_weight >= 0");
  }
  return params;
}

// Beyond this from a reading the hit's Gaussian is negligible: the expected range is looked for
// no farther than the reading plus this.
double hitWindowMm(const LocalizerParams& params) { return 4.0 * params.hit_sigma_mm; }

// The farthest judge() looks for the expected range: a reading just short of the usable range
// plus the wider of the hit's window and the agreement's.
double farthestJudgedMm(const LocalizerParams& params) {
  return params.max_usable_range_mm + std::max(hitWindowMm(params), params.agree_mm);
}

}  // namespace

MonteCarloLocalizer::MonteCarloLocalizer(const world::LabMap& map, LocalizerParams params,
                                         std::uint64_t seed, const robot::Pioneer1Params& robot,
                                         const robot::CameraModel& camera)
    : params_(checked(params)),
      robot_(robot),
      min_pos_(map.min_pos),
      max_pos_(map.max_pos),
      ranges_(ExpectedRangeTable::forMap(map, params.cone_deg, params.cone_rays,
                                         farthestJudgedMm(params), params.hit_sigma_mm)),
      camera_(camera),
      green_(map.green ? std::optional<world::OrientedBox>(map.green->area) : std::nullopt),
      floor_(world::reachableFromHome(map)),
      random_(seed) {}

bool MonteCarloLocalizer::onFloor(const Eigen::Vector3d& pose) const {
  return floor_.contains({pose.x(), pose.y()});
}

Eigen::Vector3d MonteCarloLocalizer::randomFloorPose() {
  std::uniform_real_distribution<double> x(min_pos_.x_mm, max_pos_.x_mm);
  std::uniform_real_distribution<double> y(min_pos_.y_mm, max_pos_.y_mm);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  // Rejection sampling over the bounds; the reachable floor is most of a room.
  for (int tries = 0; tries < 100000; ++tries) {
    const Eigen::Vector3d pose(x(random_), y(random_), heading(random_));
    if (onFloor(pose)) return pose;
  }
  throw std::invalid_argument("localizer: the map's reachable floor is too small to sample");
}

void MonteCarloLocalizer::startGlobal(const robot::Pose2D& odometry) {
  particles_.clear();
  while (particles_.size() < params_.max_particles) particles_.push_back({randomFloorPose(), 1.0});
  likelihood_slow_ = likelihood_fast_ = 0.0;
  updates_since_start_ = 0;
  required_updates_ = params_.min_updates;
  fit_ = 0.0;
  last_odometry_ = odometry;
  started_ = true;
}

void MonteCarloLocalizer::startAt(const robot::Pose2D& pose, const robot::Pose2D& odometry,
                                  double spread_mm, double spread_deg) {
  std::normal_distribution<double> offset(0.0, spread_mm);
  std::normal_distribution<double> turn(0.0, spread_deg * robot::kDegToRad);
  particles_.clear();
  for (std::size_t k = 0; k < params_.max_particles; ++k) {
    particles_.push_back(
        {Eigen::Vector3d(pose.x_mm + offset(random_), pose.y_mm + offset(random_),
                         wrapRad(pose.heading_deg * robot::kDegToRad + turn(random_))),
         1.0});
  }
  likelihood_slow_ = likelihood_fast_ = 0.0;
  updates_since_start_ = 0;
  required_updates_ = 0;
  fit_ = 1.0;
  last_odometry_ = odometry;
  started_ = true;
}

bool MonteCarloLocalizer::update(const robot::RobotStatus& status, const GreenSighting& sighting) {
  if (!started_) throw std::logic_error("localizer: update() before startGlobal() or startAt()");
  const robot::Pose2D& odometry = status.odometry;
  const double moved_mm =
      std::hypot(odometry.x_mm - last_odometry_.x_mm, odometry.y_mm - last_odometry_.y_mm);
  const double turned_deg =
      std::abs(robot::wrapDeg(odometry.heading_deg - last_odometry_.heading_deg));
  if (moved_mm < params_.update_after_mm && turned_deg < params_.update_after_deg) return false;
  predict(last_odometry_, odometry);
  last_odometry_ = odometry;
  // The sighting judged from the belief as it stood: one that lands off the rectangle resets.
  reset_from_camera_ = false;
  if (sighting.usable && sighting.floor_mm && green_ && params_.camera_reset_particles > 0) {
    const PoseEstimate before = spread();
    const Eigen::Vector3d at(before.pose.x_mm, before.pose.y_mm,
                             before.pose.heading_deg * robot::kDegToRad);
    reset_from_camera_ =
        sightingOffRectangleMm(*sighting.floor_mm, at) >
        params_.camera_agree_mm + params_.camera_sigma_per_range * sighting.floor_mm->norm();
  }
  const double likelihood = weigh(status, sighting);
  if (likelihood > 0.0) {
    // The first update sets both averages: there is nothing to compare with yet.
    const bool first = likelihood_slow_ == 0.0;
    likelihood_slow_ +=
        (first ? 1.0 : params_.recovery_slow_rate) * (likelihood - likelihood_slow_);
    likelihood_fast_ +=
        (first ? 1.0 : params_.recovery_fast_rate) * (likelihood - likelihood_fast_);
  }
  injected_share_ =
      likelihood_slow_ > 0.0 ? std::max(0.0, 1.0 - likelihood_fast_ / likelihood_slow_) : 0.0;
  resample(injected_share_, reset_from_camera_ ? sighting.floor_mm : std::nullopt);
  ++updates_;
  // From a global start the first update's agreement sets the fit: there is nothing before it.
  const double agreeing = agreement(status, spread().pose, sighting);
  const bool first_global = updates_since_start_ == 0 && required_updates_ > 0;
  fit_ = first_global ? agreeing : fit_ + params_.fit_rate * (agreeing - fit_);
  ++updates_since_start_;
  return true;
}

void MonteCarloLocalizer::predict(const robot::Pose2D& from, const robot::Pose2D& to) {
  const double dx = to.x_mm - from.x_mm;
  const double dy = to.y_mm - from.y_mm;
  const double from_heading = from.heading_deg * robot::kDegToRad;
  double translation_mm = std::hypot(dx, dy);
  double rotation1 = translation_mm < 1.0 ? 0.0 : wrapRad(std::atan2(dy, dx) - from_heading);
  // Driving backwards: a small first rotation and a negative translation, not a half turn.
  if (std::abs(rotation1) > std::numbers::pi / 2) {
    rotation1 = wrapRad(rotation1 - std::numbers::pi);
    translation_mm = -translation_mm;
  }
  const double rotation2 =
      wrapRad((to.heading_deg - from.heading_deg) * robot::kDegToRad - rotation1);
  const double metres = std::abs(translation_mm) / 1000.0;
  const double rotation1_std =
      params_.rotation_per_rotation * std::abs(rotation1) + params_.rotation_per_metre_rad * metres;
  const double rotation2_std =
      params_.rotation_per_rotation * std::abs(rotation2) + params_.rotation_per_metre_rad * metres;
  const double translation_std_mm =
      params_.translation_per_metre * std::abs(translation_mm) +
      params_.translation_per_rotation_mm * (std::abs(rotation1) + std::abs(rotation2));
  std::normal_distribution<double> unit(0.0, 1.0);
  for (Particle& particle : particles_) {
    const double turn1 = rotation1 + rotation1_std * unit(random_);
    const double drive_mm = translation_mm + translation_std_mm * unit(random_);
    const double turn2 = rotation2 + rotation2_std * unit(random_);
    Eigen::Vector3d& pose = particle.pose;
    pose.x() += drive_mm * std::cos(pose.z() + turn1);
    pose.y() += drive_mm * std::sin(pose.z() + turn1);
    pose.z() = wrapRad(pose.z() + turn1 + turn2);
  }
}

MonteCarloLocalizer::Placed::Placed(const Eigen::Vector3d& at)
    : pose(at), cos(std::cos(at.z())), sin(std::sin(at.z())) {}

double MonteCarloLocalizer::expectedRangeMm(std::size_t i, const Placed& placed,
                                            double reach_mm) const {
  const double c = placed.cos, s = placed.sin;
  const Eigen::Vector3d& pose = placed.pose;
  const robot::SonarMount& mount = robot_.sonars[i];
  const world::Point2 origin{pose.x() + c * mount.x_mm - s * mount.y_mm,
                             pose.y() + s * mount.x_mm + c * mount.y_mm};
  return std::min(reach_mm,
                  ranges_->rangeMm(origin, pose.z() + mount.heading_deg * robot::kDegToRad));
}

MonteCarloLocalizer::JudgedReading MonteCarloLocalizer::judge(const robot::RobotStatus& status,
                                                              std::size_t i, const Placed& pose,
                                                              double window_mm) const {
  const double range_mm_max = params_.max_usable_range_mm;
  const double range_mm = status.sonar_range_mm[i];
  JudgedReading reading;
  if (!(std::isfinite(range_mm) && range_mm < range_mm_max)) {
    // With no echo, any surface in range makes it a miss.
    reading.range_mm = std::numeric_limits<double>::infinity();
    reading.expected_mm = expectedRangeMm(i, pose, range_mm_max);
    reading.kind = reading.expected_mm < range_mm_max ? Reading::kMissed : Reading::kClear;
    return reading;
  }
  reading.range_mm = range_mm;
  // The nearest surface in the cone, looked for only as far as it matters.
  const double reach_mm = range_mm + std::max(window_mm, params_.agree_mm);
  reading.expected_mm = expectedRangeMm(i, pose, reach_mm);
  const double error_mm = range_mm - reading.expected_mm;
  reading.kind = reading.expected_mm >= reach_mm || error_mm < -params_.agree_mm ? Reading::kShort
                 : error_mm > params_.agree_mm                                   ? Reading::kBeyond
                                                                                 : Reading::kHit;
  return reading;
}

bool MonteCarloLocalizer::greenInView(const robot::Pose2D& pose) const {
  return greenInViewFrom(
      Eigen::Vector3d(pose.x_mm, pose.y_mm, pose.heading_deg * robot::kDegToRad));
}

bool MonteCarloLocalizer::greenInViewFrom(const Eigen::Vector3d& pose) const {
  if (!green_) return false;
  const double dx = green_->center.x_mm - pose.x(), dy = green_->center.y_mm - pose.y();
  const double range_mm = std::hypot(dx, dy);
  if (range_mm > params_.camera_range_mm) return false;
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const std::optional<Eigen::Vector2d> pixel =
      camera_.pixelOfFloorPoint(Eigen::Vector2d(c * dx + s * dy, -s * dx + c * dy));
  if (!pixel) return false;
  const double margin_px = params_.camera_margin_px;
  const robot::CameraIntrinsics& image = camera_.intrinsics();
  if (pixel->x() < margin_px || pixel->x() > image.width_px - 1 - margin_px ||
      pixel->y() < margin_px || pixel->y() > image.height_px - 1 - margin_px) {
    return false;
  }
  // Nothing that echoes between: a desk or a box hides the tape.
  return range_mm < 1.0 || ranges_->field().rayMm({pose.x(), pose.y()}, dx / range_mm,
                                                  dy / range_mm, range_mm) >= range_mm;
}

double MonteCarloLocalizer::sightingOffRectangleMm(const Eigen::Vector2d& floor_mm,
                                                   const Eigen::Vector3d& pose) const {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  return distanceToBoxMm(*green_, {pose.x() + c * floor_mm.x() - s * floor_mm.y(),
                                   pose.y() + s * floor_mm.x() + c * floor_mm.y()});
}

double MonteCarloLocalizer::cameraLogLikelihood(const GreenSighting& sighting,
                                                const Eigen::Vector3d& pose) const {
  if (!sighting.usable || !green_) return 0.0;
  if (!sighting.floor_mm) {
    return greenInViewFrom(pose) ? std::log(params_.camera_miss_probability) : 0.0;
  }
  const double sigma_mm =
      params_.camera_sigma_mm + params_.camera_sigma_per_range * sighting.floor_mm->norm();
  const double off_mm = sightingOffRectangleMm(*sighting.floor_mm, pose);
  return std::log((1.0 - params_.camera_false_weight) *
                      std::exp(-off_mm * off_mm / (2.0 * sigma_mm * sigma_mm)) +
                  params_.camera_false_weight);
}

double MonteCarloLocalizer::agreement(const robot::RobotStatus& status, const robot::Pose2D& pose,
                                      const GreenSighting& sighting) const {
  const Eigen::Vector3d at(pose.x_mm, pose.y_mm, pose.heading_deg * robot::kDegToRad);
  double agreed = 0.0, counted = robot::kSonarCount;
  const Placed placed(at);
  for (std::size_t i = 0; i < robot::kSonarCount; ++i) {
    const Reading kind = judge(status, i, placed, params_.agree_mm).kind;
    if (kind == Reading::kHit || kind == Reading::kClear) agreed += 1.0;
  }
  if (sighting.usable && green_) {
    const bool in_view = greenInViewFrom(at);
    if (sighting.floor_mm || in_view) {
      const bool agrees =
          sighting.floor_mm &&
          sightingOffRectangleMm(*sighting.floor_mm, at) <=
              params_.camera_agree_mm + params_.camera_sigma_per_range * sighting.floor_mm->norm();
      counted += params_.camera_fit_weight;
      if (agrees) agreed += params_.camera_fit_weight;
    }
  }
  return agreed / counted;
}

double MonteCarloLocalizer::sonarLogLikelihood(const robot::RobotStatus& status,
                                               const robot::Pose2D& pose) const {
  return sonarLogLikelihoodAt(
             status, shortShares(status),
             Eigen::Vector3d(pose.x_mm, pose.y_mm, pose.heading_deg * robot::kDegToRad))
      .weighed;
}

MonteCarloLocalizer::ShortShares MonteCarloLocalizer::shortShares(
    const robot::RobotStatus& status) const {
  // The exponential density of the first unmapped thing along the beam, over a bin of
  // hit_sigma_mm, as sonarLogLikelihoodAt() scores every reading by.
  const double short_peak =
      params_.short_weight * params_.hit_sigma_mm / params_.short_mean_free_mm;
  ShortShares shares{};
  for (std::size_t i = 0; i < robot::kSonarCount; ++i) {
    const double range_mm = status.sonar_range_mm[i];
    if (std::isfinite(range_mm)) {
      shares[i] = short_peak * std::exp(-range_mm / params_.short_mean_free_mm);
    }
  }
  return shares;
}

MonteCarloLocalizer::SonarLogLikelihood MonteCarloLocalizer::sonarLogLikelihoodAt(
    const robot::RobotStatus& status, const ShortShares& short_shares,
    const Eigen::Vector3d& pose) const {
  // Every outcome as a probability: a finite reading's density over a bin of hit_sigma_mm.
  const double bin_mm = params_.hit_sigma_mm;
  const double unexplained = params_.random_weight * bin_mm / params_.max_usable_range_mm;
  const double hit_peak =
      params_.hit_weight * bin_mm / (std::sqrt(2.0 * std::numbers::pi) * params_.hit_sigma_mm);
  const double two_sigma2 = 2.0 * params_.hit_sigma_mm * params_.hit_sigma_mm;
  const double clear = 1.0 - params_.random_weight;
  const double window_mm = hitWindowMm(params_);
  SonarLogLikelihood result;
  const Placed placed(pose);
  for (std::size_t i = 0; i < robot::kSonarCount; ++i) {
    const JudgedReading reading = judge(status, i, placed, window_mm);
    double probability = 0.0;
    if (reading.kind == Reading::kClear) {
      probability = clear;
    } else if (reading.kind == Reading::kMissed) {
      probability = params_.miss_probability;
    } else {
      const double error_mm = reading.range_mm - reading.expected_mm;
      probability = hit_peak * std::exp(-error_mm * error_mm / two_sigma2) + unexplained;
      if (error_mm < 0.0) {
        probability += short_shares[i];
      }
    }
    result.weighed += std::log(probability);
    // For the recovery's average: a short reading (Reading::kShort) scores as a hit. Something the
    // map does not hold (a box, a moved chair, a closed door) explains it from the right pose as
    // well as from any other, so it must not make the filter believe it was carried off: injected
    // particles would then win wherever the map happens to have a surface at that range, and the
    // belief would leave the truth.
    result.explained +=
        std::log(reading.kind == Reading::kShort ? std::max(probability, hit_peak + unexplained)
                                                 : probability);
  }
  return result;
}

double MonteCarloLocalizer::weigh(const robot::RobotStatus& status, const GreenSighting& sighting) {
  std::vector<double> log_weights(particles_.size());
  std::vector<double> recovery_log_weights(particles_.size(),
                                           -std::numeric_limits<double>::infinity());
  double best = -std::numeric_limits<double>::infinity();
  double best_recovery = best;
  const ShortShares short_shares = shortShares(status);
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    const Eigen::Vector3d& pose = particles_[k].pose;
    if (!onFloor(pose)) {
      log_weights[k] = -std::numeric_limits<double>::infinity();
      continue;
    }
    const SonarLogLikelihood sonar = sonarLogLikelihoodAt(status, short_shares, pose);
    recovery_log_weights[k] = params_.likelihood_exponent * sonar.explained;
    log_weights[k] = std::log(particles_[k].weight) + params_.likelihood_exponent * sonar.weighed +
                     params_.camera_exponent * cameraLogLikelihood(sighting, pose);
    best = std::max(best, log_weights[k]);
    best_recovery = std::max(best_recovery, recovery_log_weights[k]);
  }
  if (!std::isfinite(best)) {
    // Every particle left the floor: keep them, equally weighted, and let resampling go on.
    for (Particle& particle : particles_) particle.weight = 1.0;
    return 0.0;
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    particles_[k].weight = std::exp(log_weights[k] - best);
    sum += std::exp(recovery_log_weights[k] - best_recovery);
  }
  // The mean likelihood of the echoes (those short of the map as hits), as the geometric mean per
  // transducer (so that it compares across updates): log(mean) = best + log(sum / n), per reading,
  // undoing the tempering.
  return std::exp((best_recovery + std::log(sum / static_cast<double>(particles_.size()))) /
                  (params_.likelihood_exponent * static_cast<double>(robot::kSonarCount)));
}

std::size_t MonteCarloLocalizer::kldParticleCount(std::size_t occupied_bins) const {
  if (occupied_bins <= 1) return params_.min_particles;
  const double k = static_cast<double>(occupied_bins - 1);
  const double a = 2.0 / (9.0 * k);
  const double n =
      k / (2.0 * params_.kld_epsilon) * std::pow(1.0 - a + std::sqrt(a) * params_.kld_z, 3.0);
  return std::clamp(static_cast<std::size_t>(std::ceil(n)), params_.min_particles,
                    params_.max_particles);
}

std::optional<Eigen::Vector3d> MonteCarloLocalizer::poseSeeingGreenAt(
    const Eigen::Vector2d& floor_mm) {
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  std::normal_distribution<double> spread(0.0, params_.camera_reset_spread_mm);
  for (int tries = 0; tries < 20; ++tries) {
    const double qx = green_->center.x_mm + spread(random_);
    const double qy = green_->center.y_mm + spread(random_);
    const double theta = heading(random_);
    const double c = std::cos(theta), s = std::sin(theta);
    const Eigen::Vector3d pose(qx - c * floor_mm.x() + s * floor_mm.y(),
                               qy - s * floor_mm.x() - c * floor_mm.y(), theta);
    if (onFloor(pose)) return pose;
  }
  return std::nullopt;
}

void MonteCarloLocalizer::resample(double injected_share,
                                   const std::optional<Eigen::Vector2d>& reset_from) {
  double total = 0.0;
  for (const Particle& particle : particles_) total += particle.weight;
  // The bins the current belief occupies set how many particles the next one needs.
  std::set<std::tuple<long, long, long>> bins;
  for (const Particle& particle : particles_) {
    if (particle.weight <= 1e-12 * total) continue;
    bins.emplace(
        static_cast<long>(std::floor(particle.pose.x() / params_.kld_bin_mm)),
        static_cast<long>(std::floor(particle.pose.y() / params_.kld_bin_mm)),
        static_cast<long>(std::floor(particle.pose.z() * robot::kRadToDeg / params_.kld_bin_deg)));
  }
  const std::size_t count = kldParticleCount(bins.size());
  // Low-variance resampling: one random offset, `count` evenly spaced pointers into the weights.
  std::vector<Particle> next;
  next.reserve(count);
  const double step = total / static_cast<double>(count);
  double pointer = std::uniform_real_distribution<double>(0.0, step)(random_);
  double cumulative = particles_.front().weight;
  std::size_t k = 0;
  std::bernoulli_distribution afresh(std::min(injected_share, 1.0));
  for (std::size_t drawn = 0; drawn < count; ++drawn) {
    while (pointer > cumulative && k + 1 < particles_.size()) cumulative += particles_[++k].weight;
    next.push_back(
        {injected_share > 0.0 && afresh(random_) ? randomFloorPose() : particles_[k].pose, 1.0});
    pointer += step;
  }
  if (reset_from) {
    const std::size_t room = params_.max_particles - std::min(params_.max_particles, next.size());
    for (std::size_t added = 0; added < std::min(room, params_.camera_reset_particles); ++added) {
      if (const std::optional<Eigen::Vector3d> pose = poseSeeingGreenAt(*reset_from)) {
        next.push_back({*pose, 1.0});
      }
    }
  }
  particles_ = std::move(next);
}

PoseEstimate MonteCarloLocalizer::estimate() const {
  PoseEstimate estimate = spread();
  estimate.fit = fit_;
  estimate.converged = estimate.tight && fit_ >= params_.converged_min_fit &&
                       updates_since_start_ >= required_updates_;
  return estimate;
}

PoseEstimate MonteCarloLocalizer::spread() const {
  PoseEstimate estimate;
  if (particles_.empty()) return estimate;
  double total = 0.0, sum_c = 0.0, sum_s = 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Particle& particle : particles_) {
    total += particle.weight;
    mean += particle.weight * particle.pose.head<2>();
    sum_c += particle.weight * std::cos(particle.pose.z());
    sum_s += particle.weight * std::sin(particle.pose.z());
  }
  mean /= total;
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const Particle& particle : particles_) {
    const Eigen::Vector2d d = particle.pose.head<2>() - mean;
    covariance += particle.weight * d * d.transpose();
  }
  covariance /= total;
  const double resultant = std::hypot(sum_c, sum_s) / total;
  estimate.pose = {mean.x(), mean.y(), std::atan2(sum_s, sum_c) * robot::kRadToDeg};
  estimate.position_std_mm = std::sqrt(std::max(
      0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance).eigenvalues().maxCoeff()));
  estimate.heading_std_deg =
      std::sqrt(-2.0 * std::log(std::clamp(resultant, 1e-12, 1.0))) * robot::kRadToDeg;
  estimate.tight = estimate.position_std_mm < params_.converged_position_std_mm &&
                   estimate.heading_std_deg < params_.converged_heading_std_deg;
  return estimate;
}

}  // namespace speedy::controller::nav
