#include "speedy/world/sim_world.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "odometry_integrator.hpp"
#include "physics_scene.hpp"
#include "sonar_model.hpp"
#include "speedy/robot/random_stream.hpp"
#include "speedy/robot/units.hpp"
#include "speedy/world/robot_footprint.hpp"
#include "stall_detector.hpp"
#include "wheel_traction.hpp"

namespace speedy::world {

namespace {

using robot::kDegToRad;
using robot::kRadToDeg;
// A wheel turning slower than this counts as still for the status packet's "moving" type.
constexpr double kStillWheelMmS = 1.0;
// How far back truePoseAt() can look: the camera's latency, readout and exposure (at most
// 0.3 + 0.1 + 0.1 s by render::SensorEffects' limits, 0.21 s in the randomized ranges) fit in it.
constexpr double kPoseHistoryS = 0.5;

void require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("SimConfig: " + what);
}

// Physics steps per status cycle; the step must divide the cycle.
int validateConfig(const SimConfig& config) {
  require(std::isfinite(config.physics_dt_s) && config.physics_dt_s > 0.0 &&
              config.physics_dt_s <= 0.01 + 1e-12,
          "physics_dt_s must be in (0, 0.01] (physics at 100 Hz or more), got " +
              std::to_string(config.physics_dt_s));
  const double cycle_s = config.robot.status_cycle_s;
  require(std::isfinite(cycle_s) && cycle_s > 0.0, "robot.status_cycle_s must be positive");
  const double steps = cycle_s / config.physics_dt_s;
  const long rounded = std::lround(steps);
  require(rounded >= 1 && std::abs(steps - static_cast<double>(rounded)) < 1e-6,
          "physics_dt_s must divide the status cycle (" + std::to_string(cycle_s) +
              " s) evenly, got " + std::to_string(config.physics_dt_s));
  require(config.velocity_iterations >= 1, "velocity_iterations must be at least 1");
  require(config.position_iterations >= 1, "position_iterations must be at least 1");
  require(config.sonar_rays_per_cone >= 1, "sonar_rays_per_cone must be at least 1");
  require(config.sonar_cone_deg >= 0.0 && config.sonar_cone_deg < 180.0,
          "sonar_cone_deg must be in [0, 180)");
  require(config.sonar_noise_sd_mm >= 0.0, "sonar_noise_sd_mm must not be negative");
  require(config.sonar_dropout_probability >= 0.0 && config.sonar_dropout_probability <= 1.0,
          "sonar_dropout_probability must be in [0, 1]");
  require(config.sonar_min_range_mm >= 0.0 && config.sonar_max_range_mm > config.sonar_min_range_mm,
          "sonar ranges need 0 <= sonar_min_range_mm < sonar_max_range_mm");
  require(config.odometry_scale_error_sd >= 0.0 && config.odometry_noise_per_sqrt_mm >= 0.0,
          "odometry noise figures must not be negative");
  require(config.robot_mass_kg > 0.0, "robot_mass_kg must be positive");
  require(config.motor_force_limit_n > 0.0, "motor_force_limit_n must be positive");
  require(config.lateral_grip_n >= 0.0, "lateral_grip_n must not be negative");
  require(config.robot_friction >= 0.0, "robot_friction must not be negative");
  require(config.stall_min_setpoint_mm_s >= 0.0, "stall_min_setpoint_mm_s must not be negative");
  require(config.stall_speed_fraction >= 0.0 &&
              config.stall_clear_fraction >= config.stall_speed_fraction &&
              config.stall_clear_fraction <= 1.0,
          "stall fractions need 0 <= stall_speed_fraction <= stall_clear_fraction <= 1");
  require(config.stall_time_s >= 0.0, "stall_time_s must not be negative");
  require(config.robot.wheel_track_mm > 0.0, "robot.wheel_track_mm must be positive");
  require(config.robot.length_mm > 2.0 * kFootprintChamferMm &&
              config.robot.width_mm > 2.0 * kFootprintChamferMm,
          "robot.length_mm and robot.width_mm must exceed twice the footprint chamfer");
  const SimRealism& realism = config.realism;
  for (const double error : {realism.left_wheel_diameter_error, realism.right_wheel_diameter_error,
                             realism.wheel_track_error}) {
    require(std::isfinite(error) && std::abs(error) <= 0.2,
            "realism: wheel diameter and track errors must be in [-0.2, 0.2]");
  }
  require(realism.turn_slip_full_slide >= 0.0 && realism.turn_slip_full_slide <= 0.9,
          "realism.turn_slip_full_slide must be in [0, 0.9]");
  require(realism.motor_lag_s >= 0.0 && realism.motor_lag_s <= 1.0,
          "realism.motor_lag_s must be in [0, 1]");
  require(realism.specular_max_incidence_deg >= 0.0 && realism.specular_max_incidence_deg <= 90.0,
          "realism.specular_max_incidence_deg must be in [0, 90]");
  require(!realism.sonar_multipath || realism.sonar_specular,
          "realism.sonar_multipath needs realism.sonar_specular (the ghost is the mirrored ray)");
  require(realism.crosstalk_probability >= 0.0 && realism.crosstalk_probability <= 1.0,
          "realism.crosstalk_probability must be in [0, 1]");
  require(realism.soft_echo_strength >= 0.0 && realism.soft_echo_strength <= 1.0,
          "realism.soft_echo_strength must be in [0, 1]");
  return static_cast<int>(rounded);
}

// splitmix64-style accumulation of bit patterns.
class StateHasher {
 public:
  void add(std::uint64_t value) {
    state_ ^= value + 0x9e3779b97f4a7c15ULL + (state_ << 6) + (state_ >> 2);
    state_ = (state_ ^ (state_ >> 31)) * 0xbf58476d1ce4e5b9ULL;
  }
  void add(double value) { add(std::bit_cast<std::uint64_t>(value)); }
  void add(bool value) { add(static_cast<std::uint64_t>(value)); }
  std::uint64_t value() const { return state_; }

 private:
  std::uint64_t state_ = 0x6a09e667f3bcc909ULL;
};

}  // namespace

struct SimWorld::Impl {
  Impl(const LabMap& lab_map, robot::Pose2D start_pose, std::uint64_t seed,
       const SimConfig& sim_config)
      : map(lab_map),
        config(sim_config),
        steps_per_cycle(validateConfig(sim_config)),
        scene(sim_config.velocity_iterations, sim_config.position_iterations,
              sim_config.free_flight),
        firmware(sim_config.robot),
        odometry(sim_config.robot.wheel_track_mm,
                 {sim_config.sensor_noise, sim_config.odometry_scale_error_sd,
                  sim_config.odometry_noise_per_sqrt_mm},
                 robot::makeRandomStream(seed, "odometry")),
        sonar(
            sim_config.robot.sonars,
            {sim_config.sonar_cone_deg, sim_config.sonar_rays_per_cone,
             sim_config.sonar_min_range_mm, sim_config.sonar_max_range_mm, sim_config.sensor_noise,
             sim_config.sonar_noise_sd_mm, sim_config.sonar_dropout_probability,
             sim_config.realism.sonar_specular, sim_config.realism.specular_max_incidence_deg,
             sim_config.realism.sonar_multipath, sim_config.realism.crosstalk_probability},
            robot::makeRandomStream(seed, "sonar"), robot::makeRandomStream(seed, "sonar-realism")),
        wheel_realism_on(hasWheelRealism(sim_config.realism)) {
    const detail::StallThresholds thresholds{
        config.stall_min_setpoint_mm_s, config.stall_speed_fraction, config.stall_clear_fraction,
        static_cast<int>(std::ceil(config.stall_time_s / config.physics_dt_s - 1e-9))};
    stall = {detail::StallDetector(thresholds), detail::StallDetector(thresholds)};
    buildStatics();
    const Footprint footprint = robotFootprint(config.robot);
    double body_radius_mm = 0.0;
    for (const Point2 vertex : footprint) {
      body_radius_mm = std::max(body_radius_mm, std::hypot(vertex.x_mm, vertex.y_mm));
    }
    const SimRealism& realism = config.realism;
    // Real wheels larger than assumed, or a real track narrower, drive and turn the body faster
    // than the firmware's limits say; slip and lag only slow it.
    const double realism_speed_factor =
        (1.0 + std::max(std::abs(realism.left_wheel_diameter_error),
                        std::abs(realism.right_wheel_diameter_error))) /
        std::min(1.0, 1.0 + realism.wheel_track_error);
    const double max_point_speed_mm_s =
        (config.robot.max_vel_mm_s + config.robot.max_rot_vel_deg_s * kDegToRad * body_radius_mm) *
        realism_speed_factor;
    scene.createRobot(footprint, config.robot_mass_kg, config.robot_friction, max_point_speed_mm_s,
                      {start_pose.x_mm, start_pose.y_mm, start_pose.heading_deg * kDegToRad});
    // The body turns by the real track; the firmware and the odometry use the assumed one.
    traction = {scene.robotMassKg(), scene.robotInertiaKgMm2(),
                (1.0 + realism.wheel_track_error) * config.robot.wheel_track_mm / 2.0,
                config.motor_force_limit_n, config.lateral_grip_n};
    wheel_realism = detail::WheelRealism(
        {1.0 + realism.left_wheel_diameter_error, 1.0 + realism.right_wheel_diameter_error,
         realism.turn_slip_full_slide, realism.motor_lag_s, scene.robotMassKg() / 2.0,
         config.lateral_grip_n},
        config.physics_dt_s);
    pose_history.reserve(poseHistoryCapacity());
    restartAt(start_pose);
  }

  // Factors that act between the setpoints and the wheels (the track acts through `traction`).
  static bool hasWheelRealism(const SimRealism& realism) {
    return realism.left_wheel_diameter_error != 0.0 || realism.right_wheel_diameter_error != 0.0 ||
           realism.turn_slip_full_slide != 0.0 || realism.motor_lag_s != 0.0;
  }

  void buildStatics() {
    for (const Segment& wall : map.walls) {
      // Zero-length segments (a map's stray points) have no normal and block nothing.
      if (std::hypot(wall.b.x_mm - wall.a.x_mm, wall.b.y_mm - wall.a.y_mm) < 1.0) continue;
      scene.addWall(wall);
    }
    for (const BoxObstacle& obstacle : map.obstacles) {
      const bool soft =
          std::find(config.soft_obstacle_labels.begin(), config.soft_obstacle_labels.end(),
                    obstacle.label) != config.soft_obstacle_labels.end();
      scene.addSolidBox(obstacle.footprint, detail::ShapeTag::kObstacle, obstacle.sonar_reflects,
                        soft ? config.realism.soft_echo_strength : 1.0);
    }
    for (const Distractor& distractor : map.distractors) {
      if (distractor.solid) {
        scene.addSolidBox(distractor.footprint, detail::ShapeTag::kDistractor, true);
      }
    }
    if (map.green) scene.addSensorBox(map.green->area, detail::ShapeTag::kGreenTape);
    if (map.yellow) scene.addSensorBox(map.yellow->asBox(), detail::ShapeTag::kYellowTape);
    if (map.dock) {
      const DockStation& dock = *map.dock;
      for (const OrientedBox& guide : dock.guides) {
        scene.addSolidBox(guide, detail::ShapeTag::kGuide, true);
      }
      scene.addSolidBox(dock.end_stops[0], detail::ShapeTag::kEndStopLeft, true);
      scene.addSolidBox(dock.end_stops[1], detail::ShapeTag::kEndStopRight, true);
      scene.addSolidBox(dock.base, detail::ShapeTag::kStationBase, true);
      scene.addSensorBox(dock.contacts, detail::ShapeTag::kContacts);
    }
  }

  // The robot at rest at `pose`, firmware, odometry and stall state as after power-up.
  void restartAt(robot::Pose2D pose) {
    scene.setRobotState({pose.x_mm, pose.y_mm, robot::wrapDeg(pose.heading_deg) * kDegToRad});
    odometry.reset(config.odometry_from_start_pose ? pose : robot::Pose2D{});
    firmware.reset(timeS(), odometry.headingDeg());
    for (detail::StallDetector& detector : stall) detector.reset();
    wheel_realism.reset();
    measured = {};
    setpoints = {};
    last_status.odometry = odometry.pose();
    fillStatus(last_status);
    // A teleport: no motion to interpolate across.
    pose_history.clear();
    pose_history_next = 0;
    recordPose();
  }

  robot::Pose2D truePose() const {
    const detail::BodyState body = scene.robotState();
    return {body.x_mm, body.y_mm, robot::wrapDeg(body.angle_rad * kRadToDeg)};
  }

  // The true pose now into the ring of the last kPoseHistoryS, oldest overwritten.
  void recordPose() {
    const std::size_t capacity = poseHistoryCapacity();
    const TimedPose entry{timeS(), truePose()};
    if (pose_history.size() < capacity) {
      pose_history.push_back(entry);
    } else {
      pose_history[pose_history_next] = entry;
    }
    pose_history_next = (pose_history_next + 1) % capacity;
  }

  std::size_t poseHistoryCapacity() const {
    return static_cast<std::size_t>(std::ceil(kPoseHistoryS / config.physics_dt_s)) + 2;
  }

  robot::Pose2D truePoseAt(double time_s) const {
    // The ring in time order (never empty: restartAt() records a pose); it starts at
    // pose_history_next once full.
    const std::size_t count = pose_history.size();
    const std::size_t start = pose_history_next % count;
    const auto at = [&](std::size_t index) -> const TimedPose& {
      return pose_history[(start + index) % count];
    };
    if (time_s <= at(0).time_s) return at(0).pose;
    if (time_s >= at(count - 1).time_s) return at(count - 1).pose;
    std::size_t later = count - 1;
    while (at(later - 1).time_s > time_s) --later;
    const TimedPose& a = at(later - 1);
    const TimedPose& b = at(later);
    const double fraction = (time_s - a.time_s) / (b.time_s - a.time_s);
    return {a.pose.x_mm + fraction * (b.pose.x_mm - a.pose.x_mm),
            a.pose.y_mm + fraction * (b.pose.y_mm - a.pose.y_mm),
            robot::wrapDeg(a.pose.heading_deg +
                           fraction * robot::wrapDeg(b.pose.heading_deg - a.pose.heading_deg))};
  }

  double timeS() const { return static_cast<double>(step_count) * config.physics_dt_s; }

  void physicsStep() {
    const double dt_s = config.physics_dt_s;
    const detail::BodyState before = scene.robotState();
    setpoints = firmware.update(timeS(), dt_s, odometry.headingDeg());
    const double cos_heading = std::cos(before.angle_rad);
    const double sin_heading = std::sin(before.angle_rad);
    detail::WheelSpeeds targets{setpoints.left_mm_s, setpoints.right_mm_s};
    if (wheel_realism_on) {
      targets = wheel_realism.groundTargets(setpoints, before, cos_heading, sin_heading,
                                            traction.half_track_mm);
    }
    const detail::BodyState driven = detail::driveWheels(
        before, cos_heading, sin_heading, targets.left_mm_s, targets.right_mm_s, traction, dt_s);
    scene.setRobotVelocity(driven.vx_mm_s, driven.vy_mm_s, driven.omega_rad_s);
    scene.step(dt_s);
    ++step_count;

    // The wheels rolled along the heading they had during the step.
    measured =
        detail::wheelSpeeds(scene.robotState(), cos_heading, sin_heading, traction.half_track_mm);
    if (wheel_realism_on) measured = wheel_realism.encoderSpeeds(measured);
    odometry.integrate(measured.left_mm_s * dt_s, measured.right_mm_s * dt_s);
    stall[0].update(setpoints.left_mm_s, measured.left_mm_s);
    stall[1].update(setpoints.right_mm_s, measured.right_mm_s);
    recordPose();
  }

  void fillStatus(robot::RobotStatus& status) {
    status.time_s = timeS();
    status.odometry = odometry.pose();
    status.left_wheel_mm_s = measured.left_mm_s;
    status.right_wheel_mm_s = measured.right_mm_s;
    status.vel_mm_s = (measured.left_mm_s + measured.right_mm_s) / 2.0;
    status.rot_vel_deg_s =
        (measured.right_mm_s - measured.left_mm_s) / config.robot.wheel_track_mm * kRadToDeg;
    status.left_stalled = stall[0].stalled();
    status.right_stalled = stall[1].stalled();
    status.motors_enabled = firmware.motorsEnabled();
    status.moving = std::abs(measured.left_mm_s) > kStillWheelMmS ||
                    std::abs(measured.right_mm_s) > kStillWheelMmS || setpoints.left_mm_s != 0.0 ||
                    setpoints.right_mm_s != 0.0;
    status.battery_v = config.battery_v;
    status.heading_setpoint_deg = firmware.headingSetpointDeg();
    const detail::BodyState body = scene.robotState();
    status.sonar_range_mm = sonar.sample(scene, body.x_mm, body.y_mm, body.angle_rad);
  }

  LabMap map;
  SimConfig config;
  int steps_per_cycle;
  detail::PhysicsScene scene;
  robot::FirmwareMotionModel firmware;
  detail::OdometryIntegrator odometry;
  detail::SonarModel sonar;
  std::array<detail::StallDetector, 2> stall;
  detail::TractionModel traction;
  bool wheel_realism_on;
  detail::WheelRealism wheel_realism;
  std::int64_t step_count = 0;
  robot::WheelSetpoints setpoints;
  detail::WheelSpeeds measured;
  robot::RobotStatus last_status;
  // The true pose after each physics step (and at each restart), for truePoseAt().
  struct TimedPose {
    double time_s;
    robot::Pose2D pose;
  };
  std::vector<TimedPose> pose_history;
  std::size_t pose_history_next = 0;
};

SimWorld::SimWorld(const LabMap& map, robot::Pose2D start_pose, std::uint64_t seed,
                   SimConfig config)
    : impl_(std::make_unique<Impl>(map, start_pose, seed, config)) {}

SimWorld::~SimWorld() = default;
SimWorld::SimWorld(SimWorld&&) noexcept = default;
SimWorld& SimWorld::operator=(SimWorld&&) noexcept = default;

void SimWorld::apply(const robot::MotionCommand& command) {
  impl_->firmware.apply(command, impl_->timeS(), impl_->odometry.headingDeg());
}

robot::RobotStatus SimWorld::advanceToNextStatus() {
  for (int step = 0; step < impl_->steps_per_cycle; ++step) impl_->physicsStep();
  impl_->odometry.addRandomWalk();
  ++impl_->last_status.cycle;
  impl_->fillStatus(impl_->last_status);
  return impl_->last_status;
}

const robot::RobotStatus& SimWorld::lastStatus() const { return impl_->last_status; }

robot::Pose2D SimWorld::truePose() const { return impl_->truePose(); }

robot::Pose2D SimWorld::truePoseAt(double time_s) const { return impl_->truePoseAt(time_s); }

double SimWorld::timeS() const { return impl_->timeS(); }

void SimWorld::setPose(robot::Pose2D pose) { impl_->restartAt(pose); }

void SimWorld::kidnap(robot::Pose2D pose) {
  impl_->scene.setRobotState({pose.x_mm, pose.y_mm, robot::wrapDeg(pose.heading_deg) * kDegToRad});
  // Lifted: no motion to interpolate across.
  impl_->pose_history.clear();
  impl_->pose_history_next = 0;
  impl_->recordPose();
}

bool SimWorld::contactsTouched() const {
  return impl_->scene.robotTouches(detail::ShapeTag::kContacts);
}

std::array<bool, 2> SimWorld::endStopsTouched() const {
  return {impl_->scene.robotTouches(detail::ShapeTag::kEndStopLeft),
          impl_->scene.robotTouches(detail::ShapeTag::kEndStopRight)};
}

bool SimWorld::overGreenTape() const {
  return impl_->scene.robotTouches(detail::ShapeTag::kGreenTape);
}

bool SimWorld::overYellowTape() const {
  return impl_->scene.robotTouches(detail::ShapeTag::kYellowTape);
}

std::uint64_t SimWorld::stateHash() const {
  StateHasher hasher;
  const detail::BodyState body = impl_->scene.robotState();
  hasher.add(static_cast<std::uint64_t>(impl_->step_count));
  for (const double value :
       {body.x_mm, body.y_mm, body.angle_rad, body.vx_mm_s, body.vy_mm_s, body.omega_rad_s}) {
    hasher.add(value);
  }
  const robot::Pose2D odometry = impl_->odometry.pose();
  for (const double value : {odometry.x_mm, odometry.y_mm, odometry.heading_deg}) hasher.add(value);
  const robot::FirmwareMotionModel& firmware = impl_->firmware;
  hasher.add(firmware.velocitySetpointMmS());
  hasher.add(firmware.headingSetpointDeg());
  hasher.add(firmware.headingMode());
  hasher.add(firmware.watchdogTripped());
  hasher.add(firmware.motorsEnabled());
  hasher.add(firmware.maxVelMmS());
  hasher.add(firmware.maxRotVelDegS());
  hasher.add(impl_->setpoints.vel_mm_s);
  hasher.add(impl_->setpoints.rot_vel_deg_s);
  const detail::WheelSpeeds lagged = impl_->wheel_realism.laggedSetpoints();
  hasher.add(lagged.left_mm_s);
  hasher.add(lagged.right_mm_s);
  for (const detail::StallDetector& detector : impl_->stall) {
    hasher.add(detector.stalled());
    hasher.add(static_cast<std::uint64_t>(detector.blockedSteps()));
  }
  const robot::RobotStatus& status = impl_->last_status;
  hasher.add(status.cycle);
  for (const double range_mm : status.sonar_range_mm) hasher.add(range_mm);
  return hasher.value();
}

const LabMap& SimWorld::map() const { return impl_->map; }
const SimConfig& SimWorld::config() const { return impl_->config; }

SimStats SimWorld::stats() const {
  SimStats stats;
  stats.physics_steps = static_cast<std::uint64_t>(impl_->step_count);
  stats.box2d_steps = impl_->scene.box2dSteps();
  stats.sonar_rays = impl_->scene.sonarRays();
  return stats;
}
const robot::FirmwareMotionModel& SimWorld::firmware() const { return impl_->firmware; }

SimRobotBase::SimRobotBase(SimWorld& world) : world_(world) {}

robot::StatusUpdate SimRobotBase::nextStatus() {
  robot::StatusUpdate update;
  update.ok = true;
  update.status = world_.advanceToNextStatus();
  return update;
}

void SimRobotBase::send(const robot::MotionCommand& command) {
  world_.apply(robot::isAcceptable(command) ? command : robot::MotionCommand::stop());
}

std::string SimRobotBase::name() const { return "sim"; }

}  // namespace speedy::world
