#pragma once
// The simulated Speedy: a Pioneer 1 in a Box2D lab world, stepped at a fixed physics rate and read
// out once per 100 ms status cycle, as the real robot sends its status packets.
//
// The model, and where it departs from the device (all figures are SimConfig defaults):
// - Body: top-down, zero gravity; the footprint of robot_footprint.hpp (500 x 400 mm box with 10 mm
//   chamfers), 9 kg (assumed), its centre of mass on the wheel axle midpoint, which is also the
//   robot's reference point. Box2D works in units of 100 mm so that its 5 mm "linear slop" becomes
//   0.5 mm: bodies come to rest about 1.5 mm apart instead of 15 mm.
// - Drive: two wheels at +/- wheel_track/2 (330 mm, assumed; Pioneer1Params) on the axle through the
//   centre, the castor free. robot::FirmwareMotionModel turns the client's commands into wheel speed
//   setpoints; each physics step each motor acts as an ideal velocity servo whose impulse is bounded
//   by motor_force_limit_n (20 N per wheel), and the tyres cancel sideways motion up to
//   lateral_grip_n (22 N per wheel, about mu 0.5 of the wheel's load). Contacts with walls act after
//   the wheels within the step, so a solid always deflects the robot: driving into a wall at an angle
//   the robot slides along it or stops, and pushed against the end stops its wheels stop turning.
//   The motor limit is below the tyres' rolling traction, so a blocked wheel stalls rather than
//   spinning in place.
// - Stepping: Box2D (2.4) resolves every contact. While no solid is within reach of the robot in
//   the next steps (a broad-phase query and exact GJK distances, at the robot's top speed), nothing
//   but the wheels acts on it, and its motion is integrated the way Box2D would (symplectic Euler)
//   without calling b2World::Step: a large saving, as that call's fixed costs dominate a one-body
//   scene. SimConfig::free_flight turns this off.
// - Encoders: the measured wheel speed is the body's velocity at the wheel along the forward axis
//   (the wheel rolls without slip along its own direction; sideways sliding is not seen).
// - Stall bits, per wheel, like the firmware: a wheel whose |setpoint| is at least
//   stall_min_setpoint_mm_s (10 mm/s) and whose measured speed stays below stall_speed_fraction
//   (25 %) of it, in its direction, for stall_time_s (0.2 s) is stalled; the bit clears when the
//   wheel turns at stall_clear_fraction (50 %) of its setpoint or is no longer commanded.
// - Odometry: integrated each physics step from the encoder distances, with a per-run wheel scale
//   error (odometry_scale_error_sd, 0.1 %) and a random walk per wheel whose sd grows with the
//   square root of the distance it rolled (odometry_noise_per_sqrt_mm, 0.03 mm per sqrt(mm), i.e.
//   0.95 mm after a metre; drawn once per status cycle), in mm and degrees. The firmware model
//   steers by the odometric heading, as the real firmware does.
// - Sonar: the 7 transducers of Pioneer1Params::sonars, each a sonar_cone_deg (30 deg) cone of
//   sonar_rays_per_cone (5) Box2D raycasts spread evenly over it, nearest hit wins; sampled once per
//   status cycle. Echoes nearer than sonar_min_range_mm (100 mm) read 100 mm; none within
//   sonar_max_range_mm (5 m) reads robot::kNoEcho. Gaussian noise of sonar_noise_sd_mm (10 mm) and
//   drop-outs (no echo) with sonar_dropout_probability (2 %). Specular reflection, multipath
//   ghosts, crosstalk and soft obstacles are realism factors, off by default. Tape and the dock's
//   contacts are sensors (not solid, not seen), obstacles with sonar_reflects=false are solid but
//   not seen; flat (non-solid) distractors are not in the physics at all.
// - Realism (SimConfig::realism, sim_realism.hpp): wheel diameters and track that differ from
//   the assumed ones, tyre slip in fast turns, motor lag, and the sonar factors above. The
//   odometry, the firmware's wheel split and the status packet keep using the assumed
//   Pioneer1Params; the body moves by the real ones. All off by default.
// - Randomness: every stream is robot::makeRandomStream(seed, purpose) ("sonar", "odometry",
//   "sonar-realism"), so the same map, seed and commands give bit-identical runs.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "speedy/robot/firmware_motion_model.hpp"
#include "speedy/robot/motion_command.hpp"
#include "speedy/robot/pioneer1.hpp"
#include "speedy/robot/robot_base.hpp"
#include "speedy/robot/robot_status.hpp"
#include "speedy/world/lab_map.hpp"
// robotFitsAt(), to be used when placing the robot (see the constructor).
#include "speedy/world/robot_footprint.hpp"
#include "speedy/world/sim_realism.hpp"

namespace speedy::world {

struct SimConfig {
  // Physics step. Must be positive, at most 0.01 s (>= 100 Hz) and divide the status cycle evenly.
  double physics_dt_s = 0.01;
  int velocity_iterations = 4;  // Box2D solver iterations: few, the scene is one body on statics
  int position_iterations = 2;
  // true: away from every solid the robot's free motion is integrated without b2World::Step (see
  // the file comment); false: every step is a Box2D step (slower; for checking the shortcut).
  bool free_flight = true;

  // false: no sonar noise, no drop-outs and exact odometry (for tests).
  bool sensor_noise = true;
  double sonar_noise_sd_mm = 10.0;
  double sonar_dropout_probability = 0.02;
  double sonar_cone_deg = 30.0;
  int sonar_rays_per_cone = 5;  // >= 1; 1 casts along the transducer axis only
  double sonar_min_range_mm = 100.0;
  // Echoes at or beyond this read robot::kNoEcho: 5 m, where ARIA ignores readings.
  double sonar_max_range_mm = 5000.0;

  double odometry_scale_error_sd = 0.001;    // per wheel, drawn once per run
  double odometry_noise_per_sqrt_mm = 0.03;  // random walk: sd after d mm rolled is this * sqrt(d)
  // true: odometry starts at the start pose (map frame), so with noise off it equals truePose().
  // false: it starts at (0, 0, 0), as a freshly opened Pioneer reports.
  bool odometry_from_start_pose = true;

  // Traction (see the file comment).
  double robot_mass_kg = 9.0;
  double motor_force_limit_n = 20.0;  // per wheel
  double lateral_grip_n = 22.0;       // per wheel
  double robot_friction = 0.3;        // Coulomb friction of the body against walls and the dock

  // Stall detection (see the file comment).
  double stall_min_setpoint_mm_s = 10.0;
  double stall_speed_fraction = 0.25;
  double stall_clear_fraction = 0.5;
  double stall_time_s = 0.2;

  double battery_v = 12.5;  // reported as is; the battery does not drain

  robot::Pioneer1Params robot = robot::pioneer1();

  // How the real robot and its sonar depart from the model (sim_realism.hpp); all off by default.
  SimRealism realism;
  // The labels (BoxObstacle::label) of the obstacles made of soft material, e.g. fabric chairs:
  // their echoes have realism.soft_echo_strength. A fact of the lab, not drawn.
  std::vector<std::string> soft_obstacle_labels;
};

// Counters of the work a SimWorld has done, for benchmarks.
struct SimStats {
  std::uint64_t physics_steps = 0;
  std::uint64_t box2d_steps = 0;  // steps near a solid, solved by Box2D; the rest flew free
  std::uint64_t sonar_rays = 0;
};

class SimWorld {
 public:
  // Builds the world from `map` (walls, obstacles, solid distractors, the dock; copied, the map may
  // go away) with the robot at rest at `start_pose` (map frame). Throws std::invalid_argument when
  // `config` is out of range (the message names the field). The start pose is not checked for
  // collisions: use robotFitsAt() when sampling poses.
  SimWorld(const LabMap& map, robot::Pose2D start_pose, std::uint64_t seed, SimConfig config = {});
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;
  SimWorld(SimWorld&&) noexcept;
  SimWorld& operator=(SimWorld&&) noexcept;

  // Hands `command` to the firmware model at the current simulated time, as if it had just arrived
  // on the serial line; it acts from the next physics step. A command that is not
  // robot::isAcceptable() is executed as STOP (the firmware model does this).
  void apply(const robot::MotionCommand& command);

  // Runs the physics steps up to the next status-cycle boundary (100 ms) and returns the status the
  // firmware sends then: odometry, measured wheel speeds, stall bits, sonar, setpoints.
  robot::RobotStatus advanceToNextStatus();

  // The status returned by the last advanceToNextStatus() (before the first one: the state at the
  // start, cycle 0, with a sonar sample).
  const robot::RobotStatus& lastStatus() const;

  // Ground truth in the map frame, heading wrapped to (-180, 180].
  robot::Pose2D truePose() const;
  // The true pose at `time_s` (seconds, timeS()'s clock) in the last 0.5 s: the poses after each
  // physics step, interpolated linearly (the heading the short way round). Earlier than the
  // recorded poses (or than the last setPose()) gives the oldest, later than now the current pose.
  // Recording only: the simulation is the same with or without calls to it. For the simulated
  // camera's latency, motion blur and rolling shutter.
  robot::Pose2D truePoseAt(double time_s) const;
  // Simulated time since construction, seconds (a whole number of physics steps).
  double timeS() const;

  // Teleports the robot to `pose` at rest, as MobileSim's SIM_SET_POSE: velocities, ramps,
  // setpoints (heading held at the new heading) and stall bits reset, odometry restarted as at
  // construction (at `pose`, or at zero when !odometry_from_start_pose). Time goes on.
  void setPose(robot::Pose2D pose);
  // Picks the robot up and puts it down at `pose`, at rest (the kidnapped robot): the body, its
  // velocities and the true-pose history move; odometry, the firmware's setpoints and the stall
  // state do not, as the encoders saw nothing. Time goes on.
  void kidnap(robot::Pose2D pose);

  // Contact queries test the robot's body where it is now against the fixtures, with Box2D's
  // 1 mm skin per shape: bodies within about 2 mm touch (solids come to rest 1.5 mm apart).
  // True while the robot's body overlaps the dock's contacts box (false without a dock).
  bool contactsTouched() const;
  // {left, right} end stop (left as seen by the docked robot) in contact with the robot's body.
  std::array<bool, 2> endStopsTouched() const;
  // True while the robot's body overlaps the green rectangle / the yellow strip.
  bool overGreenTape() const;
  bool overYellowTape() const;

  // A hash of the true pose and velocities, time, odometry, firmware setpoints, stall state and the
  // last status: equal hashes after the same script mean bit-identical runs.
  std::uint64_t stateHash() const;

  const LabMap& map() const;
  const SimConfig& config() const;
  SimStats stats() const;
  // The firmware model as it stands (setpoints, watchdog), for logs and tests.
  const robot::FirmwareMotionModel& firmware() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The simulator behind the robot::RobotBase seam: what the controller drives in simulation.
// nextStatus() advances the world by one status cycle; send() hands the command to the firmware
// model, refusing a command that is not robot::isAcceptable() and sending STOP instead. The world
// must outlive this object.
class SimRobotBase : public robot::RobotBase {
 public:
  explicit SimRobotBase(SimWorld& world);

  robot::StatusUpdate nextStatus() override;
  void send(const robot::MotionCommand& command) override;
  std::string name() const override;  // "sim"

  SimWorld& world() { return world_; }

 private:
  SimWorld& world_;
};

}  // namespace speedy::world
