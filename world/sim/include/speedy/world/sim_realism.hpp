#pragma once
// Realism factors of the simulated robot and its sonar (issue 13, section 1, "Robot" and
// "Sonar"): how a real Pioneer departs from the model the firmware, the odometry and the nominal
// simulator assume. SimRealism holds one trial's values (SimConfig::realism); its defaults switch
// every factor off, and the simulator then behaves bit for bit as without it.
// SimRealismRanges holds what a randomized trial draws from (the [realism.sim] section of the
// configuration file); sampleSimRealism() draws one trial's values, for any subset of the factors.
//
// The models (see also sim_world.hpp):
// - Wheel diameter: each wheel's real rolling radius is (1 + error) times the one the firmware and
//   the odometry assume. The velocity servo holds the encoder rate, so the wheel's ground speed is
//   (1 + error) times its setpoint, while the encoder (and so the odometry and the status packet's
//   wheel speeds) reports the setpoint: the body drives 1 % further than the odometry says.
// - Wheel track: the real distance between the wheels' contact points is (1 + error) times the
//   assumed one. The firmware splits a turn rate into wheel speeds, and the odometry turns the
//   encoder difference into heading, with the assumed track; the body turns by the real one.
// - Turn slip: each tyre creeps under the horizontal force its load needs to follow the wheel's
//   curved path. The load over a wheel (half the mass) needs (m/2) |v_wheel * omega|, the
//   centripetal force of a point moving at the wheel's speed along a path turning at omega; as a
//   share q of the tyre's grip (SimConfig::lateral_grip_n), a brush-model tyre's slip is
//   full_slide * (1 - (1 - q)^(1/3)) (linear in q for small q, reaching full_slide when the whole
//   contact patch slides at q = 1). The slip is lost travel along the wheel's rolling direction,
//   which the encoder does not see: turns on the spot fall short of the odometry's, and in a
//   driving turn the outer wheel, whose demand is larger, loses more, so the turn widens.
// - Motor lag: each wheel's velocity servo follows its setpoint through a first-order lag of
//   motor_lag_s (the motor's electrical and mechanical time constant and the servo's loop).
// - Specular sonar: a smooth surface (a wall, a hard obstacle) returns no echo along a ray that
//   meets it more than specular_max_incidence_deg from its normal: the sound is mirrored away,
//   as with Polaroid-type transducers. Soft surfaces scatter and are exempt.
// - Multipath ghost (implies specular): the mirrored ray goes on; when it meets a second surface
//   within the incidence limit, the echo comes back along the same path and reads its whole
//   length, longer than the true range. One reflection is followed (the retro-reflection of a
//   corner, which returns along a parallel path, is not modelled).
// - Crosstalk: the transducers fire in turn; with crosstalk_probability per reading, a
//   transducer also hears one neighbour's echo (either neighbour, equally likely) and reads
//   whichever echo comes first.
// - Soft obstacles (SimConfig::soft_obstacle_labels, e.g. fabric chairs): their echo has
//   soft_echo_strength times a hard surface's amplitude. With the amplitude falling as
//   1 / range^2 and the receiver's threshold met by a hard surface at the sonar's maximum range,
//   a soft obstacle is heard out to sqrt(strength) * sonar_max_range_mm and absorbs the ray
//   beyond (0: never heard).

#include <array>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

namespace speedy::world {

struct SimRealism {
  // Robot. Errors are fractions: real / assumed - 1.
  double left_wheel_diameter_error = 0.0;
  double right_wheel_diameter_error = 0.0;
  double wheel_track_error = 0.0;
  // The brush-model slip at full sliding; 0: no turn slip.
  double turn_slip_full_slide = 0.0;
  double motor_lag_s = 0.0;  // 0: the servo follows its setpoint at once

  // Sonar.
  bool sonar_specular = false;
  double specular_max_incidence_deg = 30.0;  // used when sonar_specular
  bool sonar_multipath = false;              // requires sonar_specular
  double crosstalk_probability = 0.0;
  // Echo amplitude of the soft obstacles, a fraction of a hard surface's; 1: as hard.
  double soft_echo_strength = 1.0;

  bool operator==(const SimRealism&) const = default;
};

// Every factor off: what SimRealism{} is.
bool isNominal(const SimRealism& realism);

// Every value of SimRealism by name, in a fixed order: a real, or a switch (then `real` is null).
// Trial records write and read them through this table.
struct SimRealismField {
  std::string_view name;
  double SimRealism::*real = nullptr;
  bool SimRealism::*flag = nullptr;
};
extern const std::array<SimRealismField, 10> kSimRealismFields;

// One trial's factor values as (name, value) pairs in kSimRealismFields' order; switches are 0
// or 1.
std::vector<std::pair<std::string_view, double>> describeSimRealism(const SimRealism& realism);

// What a randomized trial draws from: each value uniformly within its range.
struct SimRealismRanges {
  // Issue 13: +-1 %, each wheel independently (a common error and a left/right difference).
  double wheel_diameter_error_max = 0.01;
  // Issue 13: +-2 %.
  double wheel_track_error_max = 0.02;
  // Assumed: a brush-model tyre slides fully at a slip of 3 mu N / C; small solid rubber tyres
  // with mu about 0.5 and a longitudinal stiffness C of 5..15 times their load give 0.1..0.3.
  double turn_slip_full_slide_min = 0.1;
  double turn_slip_full_slide_max = 0.3;
  // Assumed ("a few tens of ms"): small geared DC motors' mechanical time constants with the
  // servo loop.
  double motor_lag_min_s = 0.02;
  double motor_lag_max_s = 0.06;
  // Issue 13 ("~30 deg" from the normal, as Polaroid-type transducers behave); the spread around
  // it is assumed.
  double specular_max_incidence_min_deg = 25.0;
  double specular_max_incidence_max_deg = 35.0;
  // Assumed: occasional, a few readings in a hundred.
  double crosstalk_probability_min = 0.0;
  double crosstalk_probability_max = 0.05;
  // Assumed: fabric returns weak or no echoes; 0.1 is heard out to 1.6 m of the 5 m range.
  double soft_echo_strength_min = 0.0;
  double soft_echo_strength_max = 0.1;
};

// The factors, each switchable on its own (bits of a SimRealismFactors mask).
enum class SimRealismFactor : std::uint32_t {
  kWheelDiameter = 1u << 0,
  kWheelTrack = 1u << 1,
  kTurnSlip = 1u << 2,
  kMotorLag = 1u << 3,
  kSonarSpecular = 1u << 4,
  kSonarMultipath = 1u << 5,  // draws the specular limit too: the ghost needs the mirror
  kSonarCrosstalk = 1u << 6,
  kSoftObstacles = 1u << 7,
};
using SimRealismFactors = std::uint32_t;
inline constexpr SimRealismFactors kNoSimRealismFactors = 0;
inline constexpr SimRealismFactors kAllSimRealismFactors = 0xffu;

constexpr SimRealismFactors factorBit(SimRealismFactor factor) {
  return static_cast<SimRealismFactors>(factor);
}

// Every factor with its name ("wheel_diameter", ...), in bit order: for --realism options and the
// per-factor ablation table.
struct SimRealismFactorName {
  SimRealismFactor factor;
  std::string_view name;
};
extern const std::array<SimRealismFactorName, 8> kSimRealismFactorNames;

// Throws std::invalid_argument naming the field when a range is reversed or out of what the
// simulator accepts.
void validate(const SimRealismRanges& ranges);

// One trial's values of the factors in `factors`, drawn from `ranges`; the others off. Each
// factor draws from its own stream (robot::makeRandomStream(seed, "sim-realism", bit index)), so
// a factor's value does not depend on which others are on, and the same seed gives the same draw.
SimRealism sampleSimRealism(const SimRealismRanges& ranges, std::uint64_t seed,
                            SimRealismFactors factors = kAllSimRealismFactors);

}  // namespace speedy::world
