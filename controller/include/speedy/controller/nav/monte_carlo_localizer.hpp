#pragma once
// Monte Carlo localization on the lab map with the Pioneer's seven sonars and its odometry, as a
// Pioneer lab would have run ARIA's sonar localization: a particle filter whose
//   - motion model samples the odometry's increment as a rotation, a translation and a rotation,
//     each with noise growing with the motion (Thrun, Burgard, Fox, Probabilistic Robotics, 5.4);
//   - sensor model is the beam model (6.3) over each transducer's cone, cast on the map's distance
//     grid (LikelihoodField::rayMm) and kept per cell and beam direction (ExpectedRangeTable: one
//     lookup per reading, cast from the cell's centre along the direction's bin centre, the bins
//     fine enough that half a bin moves the beam's end sideways by at most the hit model's sigma
//     at the farthest range judged), tempered (LocalizerParams::likelihood_exponent);
//   - update runs only once the odometry has moved (a robot standing still hears the same echoes
//     again: counting them twice would make the filter sure of anything);
//   - resampling is low-variance, and the particle count adapts (KLD sampling, 8.3.7): as many
//     particles as the spread of the belief needs, few once it has converged.
// When the particles stop explaining the echoes, some are drawn afresh (augmented MCL): the filter
// recovers from being carried off. The estimate says it has converged only when it is tight and
// the readings agree with the map seen from it (PoseEstimate::fit), so a belief collapsed on the
// wrong place is not passed off as known; MapNavigator drops one the sonar keeps contradicting.
// Particles live only on the floor the robot can reach (world::ReachableFloor): a pose inside a
// desk or outside the room's walls gets no weight.
// The camera is a landmark sensor (GreenSighting): the green rectangle, whose pose the map holds,
// seen at a floor point places the robot where that point lands on the rectangle; not seen, it
// contradicts every particle from which the rectangle would be in clear view within the detector's
// range. Both enter the particles' weights and the estimate's fit: a belief in a place that looks
// the same to the sonar both ways (a closed corridor) is told apart by where the rectangle is.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "speedy/controller/nav/expected_range_table.hpp"
#include "speedy/controller/nav/likelihood_field.hpp"
#include "speedy/robot/camera_model.hpp"
#include "speedy/robot/pioneer1.hpp"
#include "speedy/robot/robot_status.hpp"
#include "speedy/world/lab_map.hpp"
#include "speedy/world/reachable_floor.hpp"

namespace speedy::controller::nav {

struct LocalizerParams {
  // Odometry noise, standard deviations: of each rotation, per radian turned and per metre
  // driven; of the translation, per metre driven and per radian turned. A Pioneer's odometry
  // drifts by a few per cent of the distance and more in turns (skid steering slips).
  double rotation_per_rotation = 0.1;       // rad per rad
  double rotation_per_metre_rad = 0.05;     // rad per m
  double translation_per_metre = 0.05;      // m per m
  double translation_per_rotation_mm = 20;  // mm per rad
  // Sensor model (the beam model, 6.3): each transducer's range is the nearest surface anywhere in
  // its cone, as the sonar hears it, so the reading a particle expects is the shortest of
  // `cone_rays` rays spread over `cone_deg`, cast on the map from the transducer. A reading near
  // it scores by a Gaussian hit; a reading short of it by the exponential "short" share too
  // (something the map does not hold stood in the beam: a person, a box, furniture moved, a door
  // closed; the first such thing along a beam is met at an exponentially distributed range, of
  // mean short_mean_free_mm); any reading by a uniform share (crosstalk, multipath ghosts). No
  // echo where the map has a surface within range is a miss, of probability `miss_probability`
  // (drop-outs, mirror-like incidence); no echo where the map has none is what the map says.
  // Echoes are thus evidence where they end and where they do not, unequally: a reading that
  // passes through a mapped wall (only the uniform share explains it), or silence facing a near
  // one, counts strongly against the pose; a reading short of the map (Reading::kShort) weakly,
  // since an unmapped thing explains it from the right pose too.
  double cone_deg = 30.0;
  int cone_rays = 5;
  double hit_sigma_mm = 100.0;
  double hit_weight = 0.6;     // share of echoes the map explains
  double short_weight = 0.2;   // share ending on unmapped things nearer than the map's surface
  double random_weight = 0.2;  // share of ghosts, uniform over the usable range
  // Mean range at which a beam crossing the lab's open floor meets something the map does not
  // hold: a few metres in a lab with people and boxes about.
  double short_mean_free_mm = 1500.0;
  double miss_probability = 0.1;
  // Readings at or beyond this range count as no echo within it: at long range a smooth wall
  // returns only near normal incidence and ghosts of multipath are common.
  double max_usable_range_mm = 5000.0;
  // The seven echoes of one update, and those of the next 50 mm on, are far from independent
  // (the same walls, a shared pose error): each update's log-likelihood is scaled by this, so
  // that the belief does not collapse on the first place that fits (tempered likelihood).
  double likelihood_exponent = 0.3;
  // The filter updates once the odometry has moved this far or turned this much.
  double update_after_mm = 50.0;
  double update_after_deg = 5.0;
  // KLD sampling: the particle count that keeps the belief's sampling error below `kld_epsilon`
  // with probability of the normal quantile `kld_z`, over bins of this size.
  std::size_t min_particles = 300;
  std::size_t max_particles = 5000;
  double kld_epsilon = 0.05;
  double kld_z = 2.33;  // 99 %
  double kld_bin_mm = 250.0;
  double kld_bin_deg = 15.0;
  // Recovery (augmented MCL, 8.3.5): short- and long-term averages of how well the particles
  // explain the echoes; when the short one falls below the long one (the robot was carried off,
  // or the belief converged on the wrong place), that share of the next particles is drawn
  // afresh over the reachable floor. The rates are per update.
  double recovery_slow_rate = 0.001;
  double recovery_fast_rate = 0.1;
  // The estimate is tight when its position and heading spreads are below these.
  double converged_position_std_mm = 150.0;
  double converged_heading_std_deg = 8.0;
  // Honesty: a tight belief is only as good as the place it sits on. At each update the readings
  // are compared with what the map has from the estimate (the beam model's expected range, the
  // nearest surface in the cone): a reading agrees when it is within agree_mm of it (Reading::kHit),
  // or when there is no echo and the map has no surface in range (Reading::kClear). A reading
  // ending more than agree_mm short of it is Reading::kShort, one more than agree_mm beyond it
  // Reading::kBeyond. The fit is that share, averaged over
  // updates at fit_rate. The estimate counts as converged only when tight, with a fit of at least
  // converged_min_fit, and after min_updates updates since the start (a few readings fit many
  // places).
  double agree_mm = 250.0;
  double fit_rate = 0.2;
  double converged_min_fit = 0.75;
  std::size_t min_updates = 10;
  // The camera (GreenSighting). Seen: the sighting's floor point, carried into the map from a
  // particle, scores by a Gaussian in its distance from the green rectangle (camera_sigma_mm plus
  // camera_sigma_per_range of the point's range: far pixels project poorly), plus a uniform share
  // camera_false_weight for green things that are not the rectangle (a binder box, a sticker).
  // Not seen: a particle from which the rectangle's centre lies in the image (camera_margin_px in
  // from its border), within camera_range_mm of the robot's centre and with no echoing surface
  // between, expected to see it: its weight is scaled by camera_miss_probability. Each update's
  // camera log-likelihood is tempered by camera_exponent (successive frames are far from
  // independent). In the fit, the camera counts as camera_fit_weight readings when it is
  // informative (green seen, or the rectangle in view from the estimate): it agrees when the
  // sighting lands within camera_agree_mm (plus camera_sigma_per_range of its range) of the
  // rectangle, or when the rectangle is out of view and none is seen.
  double camera_sigma_mm = 250.0;
  double camera_sigma_per_range = 0.15;
  double camera_false_weight = 0.2;
  double camera_miss_probability = 0.25;
  double camera_margin_px = 20.0;
  double camera_range_mm = 1300.0;
  double camera_exponent = 1.0;
  double camera_agree_mm = 500.0;
  double camera_fit_weight = 2.0;
  // Sensor resetting (Lenser and Veloso): a sighting that lands farther than camera_agree_mm
  // (plus its range share) from the rectangle seen from the estimate adds camera_reset_particles
  // particles (within max_particles) at the poses that see the rectangle's centre there, any
  // heading, camera_reset_spread_mm about it, so that a belief collapsed on a place that sounds
  // like the true one (the mirror image of a symmetric room) is offered the truth; the sonar and
  // the next frames decide.
  std::size_t camera_reset_particles = 500;
  double camera_reset_spread_mm = 50.0;
};

// What the camera told the localizer at one update. `usable` is false when there was no fresh
// observation of the green landmark (stale vision, or the other landmark asked for): the camera
// then counts for nothing.
struct GreenSighting {
  bool usable = false;
  // The floor point (robot frame, mm) at the green observation's centroid; empty when not seen.
  std::optional<Eigen::Vector2d> floor_mm;
};

// One sonar reading judged against the map's nearest surface in the transducer's cone (the
// expected range), as both the particles' weights and the recovery's average classify it.
enum class Reading {
  kClear,   // no echo, and the map has no surface within the usable range
  kMissed,  // no echo, but the map has a surface within the usable range
  kHit,     // an echo within agree_mm of the expected range
  kShort,   // an echo more than agree_mm short of the expected range: something unmapped
  kBeyond,  // an echo more than agree_mm beyond the expected range: through a mapped surface
};

struct Particle {
  Eigen::Vector3d pose;  // x_mm, y_mm, heading_rad
  double weight = 1.0;
};

struct PoseEstimate {
  robot::Pose2D pose;            // the particles' weighted mean (heading: circular mean)
  double position_std_mm = 0.0;  // sqrt of the position covariance's larger eigenvalue
  double heading_std_deg = 0.0;  // circular standard deviation
  bool tight = false;            // both spreads below the thresholds
  // Share of the readings the map explains from the estimate, averaged over the last updates
  // (LocalizerParams::fit_rate); 0 before the first update.
  double fit = 0.0;
  bool converged = false;  // tight, fitting, and after enough updates
};

class MonteCarloLocalizer {
 public:
  // Throws std::invalid_argument when the map has no reachable floor (see ReachableFloor).
  // `camera`: the one the green sightings come from; a map without the green rectangle leaves the
  // camera out.
  MonteCarloLocalizer(const world::LabMap& map, LocalizerParams params, std::uint64_t seed,
                      const robot::Pioneer1Params& robot = robot::pioneer1(),
                      const robot::CameraModel& camera = {});

  // Global localization: max_particles poses drawn uniformly over the reachable floor, any heading.
  void startGlobal(const robot::Pose2D& odometry);
  // Tracking from a known start: particles around `pose` with the given spreads. The pose is
  // trusted from the start (a fit of 1, no updates needed) until the readings say otherwise.
  void startAt(const robot::Pose2D& pose, const robot::Pose2D& odometry, double spread_mm,
               double spread_deg);

  // One status cycle, with what the camera saw in it. Returns true when the filter updated (the
  // odometry moved far enough since the last update), false when it kept its belief.
  bool update(const robot::RobotStatus& status, const GreenSighting& sighting = {});

  PoseEstimate estimate() const;
  const LocalizerParams& params() const { return params_; }
  const std::vector<Particle>& particles() const { return particles_; }
  std::size_t updates() const { return updates_; }
  // The share of `status`'s readings that agree with the map seen from `pose` (the fit's term),
  // the camera's counted as LocalizerParams::camera_fit_weight readings when it is informative.
  // A short reading (Reading::kShort) does not agree: the fit is the share the map explains, and
  // a pose from which every reading falls short of the map (open floor where the lab has walls
  // near) is no better for it.
  double agreement(const robot::RobotStatus& status, const robot::Pose2D& pose,
                   const GreenSighting& sighting = {}) const;
  // The sensor model's log-likelihood of `status`'s sonar readings from `pose` (map frame), as a
  // particle there is weighed by it, before tempering.
  double sonarLogLikelihood(const robot::RobotStatus& status, const robot::Pose2D& pose) const;
  // True when the green rectangle would be in clear view of the camera from `pose` (map frame),
  // as the not-seen term has it; false on a map without the rectangle.
  bool greenInView(const robot::Pose2D& pose) const;
  // Particles drawn afresh at the last update, a share of all (recovery).
  double lastInjectedShare() const { return injected_share_; }
  // True when the last update drew particles from the camera's sighting (sensor resetting).
  bool lastResetFromCamera() const { return reset_from_camera_; }

 private:
  void predict(const robot::Pose2D& from, const robot::Pose2D& to);
  // Reading i of `status` from a robot at `pose` (Reading), with the expected range it was judged
  // against: the table's (ExpectedRangeTable, to its quantisation) within `window_mm` (at least
  // agree_mm) of the reading, else the reading plus
  // window_mm (no surface that near); with no echo, the usable range unless the map has a surface
  // within it.
  struct JudgedReading {
    Reading kind = Reading::kClear;
    double range_mm = 0.0;  // the reading; infinite without an echo
    double expected_mm = 0.0;
  };
  // A robot pose with its heading's cosine and sine, computed once for all its transducers.
  struct Placed {
    explicit Placed(const Eigen::Vector3d& pose);
    Eigen::Vector3d pose;
    double cos = 1.0, sin = 0.0;
  };
  JudgedReading judge(const robot::RobotStatus& status, std::size_t i, const Placed& pose,
                      double window_mm) const;
  // The nearest surface in transducer i's cone from a robot at (x, y, heading) (ranges_), capped
  // at `reach_mm`.
  double expectedRangeMm(std::size_t i, const Placed& pose, double reach_mm) const;
  // The sonar readings' log-likelihood from `pose` (untempered), and the recovery's (a short
  // reading scored no lower than a hit).
  struct SonarLogLikelihood {
    double weighed = 0.0;
    double explained = 0.0;
  };
  // The short share's term of each of `status`'s readings: the exponential density, over a bin of
  // hit_sigma_mm, of the first unmapped thing along the beam ending at the reading's range. It
  // depends on the reading only, so one update computes it once for all its particles (0 for a
  // reading without an echo, which the term does not score).
  using ShortShares = std::array<double, robot::kSonarCount>;
  ShortShares shortShares(const robot::RobotStatus& status) const;
  SonarLogLikelihood sonarLogLikelihoodAt(const robot::RobotStatus& status,
                                          const ShortShares& short_shares,
                                          const Eigen::Vector3d& pose) const;
  // The mean's pose, spreads and tightness of the particles (the fit left out).
  PoseEstimate spread() const;
  // Returns the particles' mean likelihood of the readings (per transducer, geometric mean; the
  // camera's term left out of it, so that it compares across updates with and without a frame).
  double weigh(const robot::RobotStatus& status, const GreenSighting& sighting);
  // The camera's log-likelihood of `sighting` from a robot at `pose` (untempered).
  double cameraLogLikelihood(const GreenSighting& sighting, const Eigen::Vector3d& pose) const;
  bool greenInViewFrom(const Eigen::Vector3d& pose) const;
  // Distance (mm) from the sighting's floor point, seen from `pose`, to the green rectangle.
  double sightingOffRectangleMm(const Eigen::Vector2d& floor_mm, const Eigen::Vector3d& pose) const;
  // `injected_share` of the particles drawn afresh over the floor; with `reset_from` (a
  // sighting's floor point), camera_reset_particles more from it (poseSeeingGreenAt).
  void resample(double injected_share, const std::optional<Eigen::Vector2d>& reset_from);
  Eigen::Vector3d randomFloorPose();
  // A pose on the reachable floor from which the green rectangle is seen at `floor_mm` (robot
  // frame); empty when none was found in a few tries.
  std::optional<Eigen::Vector3d> poseSeeingGreenAt(const Eigen::Vector2d& floor_mm);
  std::size_t kldParticleCount(std::size_t occupied_bins) const;
  bool onFloor(const Eigen::Vector3d& pose) const;

  LocalizerParams params_;
  robot::Pioneer1Params robot_;
  world::Point2 min_pos_, max_pos_;
  std::shared_ptr<const ExpectedRangeTable> ranges_;  // over the map's distance grid
  robot::CameraModel camera_;
  std::optional<world::OrientedBox> green_;  // the map's green rectangle
  world::ReachableFloor floor_;
  std::mt19937_64 random_;
  std::vector<Particle> particles_;
  robot::Pose2D last_odometry_;
  bool started_ = false;
  std::size_t updates_ = 0;
  std::size_t updates_since_start_ = 0;
  std::size_t required_updates_ = 0;  // before converging: min_updates from a global start
  double fit_ = 0.0;
  double likelihood_slow_ = 0.0, likelihood_fast_ = 0.0;
  double injected_share_ = 0.0;
  bool reset_from_camera_ = false;
};

}  // namespace speedy::controller::nav
