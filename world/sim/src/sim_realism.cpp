#include "speedy/world/sim_realism.hpp"

#include <bit>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "speedy/robot/random_stream.hpp"

namespace speedy::world {

namespace {

void require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("SimRealismRanges: " + what);
}

void requireRange(double min_value, double max_value, double lowest, double highest,
                  const std::string& name) {
  require(std::isfinite(min_value) && std::isfinite(max_value) && lowest <= min_value &&
              min_value <= max_value && max_value <= highest,
          name + "_min .. " + name + "_max must lie in [" + std::to_string(lowest) + ", " +
              std::to_string(highest) + "] with min <= max");
}

// The factor's own stream: its bit index is the stream's index.
std::mt19937_64 streamFor(std::uint64_t seed, SimRealismFactor factor) {
  return robot::makeRandomStream(seed, "sim-realism",
                                 static_cast<std::uint64_t>(std::countr_zero(factorBit(factor))));
}

double uniform(std::mt19937_64& random, double min_value, double max_value) {
  return std::uniform_real_distribution<double>(min_value, max_value)(random);
}

}  // namespace

const std::array<SimRealismFactorName, 8> kSimRealismFactorNames = {{
    {SimRealismFactor::kWheelDiameter, "wheel_diameter"},
    {SimRealismFactor::kWheelTrack, "wheel_track"},
    {SimRealismFactor::kTurnSlip, "turn_slip"},
    {SimRealismFactor::kMotorLag, "motor_lag"},
    {SimRealismFactor::kSonarSpecular, "sonar_specular"},
    {SimRealismFactor::kSonarMultipath, "sonar_multipath"},
    {SimRealismFactor::kSonarCrosstalk, "sonar_crosstalk"},
    {SimRealismFactor::kSoftObstacles, "soft_obstacles"},
}};

bool isNominal(const SimRealism& realism) {
  return realism.left_wheel_diameter_error == 0.0 && realism.right_wheel_diameter_error == 0.0 &&
         realism.wheel_track_error == 0.0 && realism.turn_slip_full_slide == 0.0 &&
         realism.motor_lag_s == 0.0 && !realism.sonar_specular && !realism.sonar_multipath &&
         realism.crosstalk_probability == 0.0 && realism.soft_echo_strength == 1.0;
}

const std::array<SimRealismField, 10> kSimRealismFields = {{
    {"left_wheel_diameter_error", &SimRealism::left_wheel_diameter_error},
    {"right_wheel_diameter_error", &SimRealism::right_wheel_diameter_error},
    {"wheel_track_error", &SimRealism::wheel_track_error},
    {"turn_slip_full_slide", &SimRealism::turn_slip_full_slide},
    {"motor_lag_s", &SimRealism::motor_lag_s},
    {"sonar_specular", nullptr, &SimRealism::sonar_specular},
    {"specular_max_incidence_deg", &SimRealism::specular_max_incidence_deg},
    {"sonar_multipath", nullptr, &SimRealism::sonar_multipath},
    {"crosstalk_probability", &SimRealism::crosstalk_probability},
    {"soft_echo_strength", &SimRealism::soft_echo_strength},
}};

std::vector<std::pair<std::string_view, double>> describeSimRealism(const SimRealism& realism) {
  std::vector<std::pair<std::string_view, double>> values;
  for (const SimRealismField& field : kSimRealismFields) {
    values.emplace_back(field.name,
                        field.real ? realism.*field.real : (realism.*field.flag ? 1.0 : 0.0));
  }
  return values;
}

void validate(const SimRealismRanges& ranges) {
  require(std::isfinite(ranges.wheel_diameter_error_max) &&
              ranges.wheel_diameter_error_max >= 0.0 && ranges.wheel_diameter_error_max <= 0.2,
          "wheel_diameter_error_max must be in [0, 0.2]");
  require(std::isfinite(ranges.wheel_track_error_max) && ranges.wheel_track_error_max >= 0.0 &&
              ranges.wheel_track_error_max <= 0.2,
          "wheel_track_error_max must be in [0, 0.2]");
  requireRange(ranges.turn_slip_full_slide_min, ranges.turn_slip_full_slide_max, 0.0, 0.9,
               "turn_slip_full_slide");
  requireRange(ranges.motor_lag_min_s, ranges.motor_lag_max_s, 0.0, 1.0, "motor_lag");
  requireRange(ranges.specular_max_incidence_min_deg, ranges.specular_max_incidence_max_deg, 0.0,
               90.0, "specular_max_incidence");
  requireRange(ranges.crosstalk_probability_min, ranges.crosstalk_probability_max, 0.0, 1.0,
               "crosstalk_probability");
  requireRange(ranges.soft_echo_strength_min, ranges.soft_echo_strength_max, 0.0, 1.0,
               "soft_echo_strength");
}

SimRealism sampleSimRealism(const SimRealismRanges& ranges, std::uint64_t seed,
                            SimRealismFactors factors) {
  validate(ranges);
  const auto on = [factors](SimRealismFactor factor) { return (factors & factorBit(factor)) != 0; };
  SimRealism realism;
  if (on(SimRealismFactor::kWheelDiameter)) {
    std::mt19937_64 random = streamFor(seed, SimRealismFactor::kWheelDiameter);
    const double max_error = ranges.wheel_diameter_error_max;
    realism.left_wheel_diameter_error = uniform(random, -max_error, max_error);
    realism.right_wheel_diameter_error = uniform(random, -max_error, max_error);
  }
  if (on(SimRealismFactor::kWheelTrack)) {
    std::mt19937_64 random = streamFor(seed, SimRealismFactor::kWheelTrack);
    realism.wheel_track_error =
        uniform(random, -ranges.wheel_track_error_max, ranges.wheel_track_error_max);
  }
  if (on(SimRealismFactor::kTurnSlip)) {
    std::mt19937_64 random = streamFor(seed, SimRealismFactor::kTurnSlip);
    realism.turn_slip_full_slide =
        uniform(random, ranges.turn_slip_full_slide_min, ranges.turn_slip_full_slide_max);
  }
  if (on(SimRealismFactor::kMotorLag)) {
    std::mt19937_64 random = streamFor(seed, SimRealismFactor::kMotorLag);
    realism.motor_lag_s = uniform(random, ranges.motor_lag_min_s, ranges.motor_lag_max_s);
  }
  // The multipath ghost needs the mirror: it draws the same incidence limit from the specular
  // factor's stream.
  if (on(SimRealismFactor::kSonarSpecular) || on(SimRealismFactor::kSonarMultipath)) {
    std::mt19937_64 random = streamFor(seed, SimRealismFactor::kSonarSpecular);
    realism.sonar_specular = true;
    realism.specular_max_incidence_deg = uniform(random, ranges.specular_max_incidence_min_deg,
                                                 ranges.specular_max_incidence_max_deg);
  }
  realism.sonar_multipath = on(SimRealismFactor::kSonarMultipath);
  if (on(SimRealismFactor::kSonarCrosstalk)) {
    std::mt19937_64 random = streamFor(seed, SimRealismFactor::kSonarCrosstalk);
    realism.crosstalk_probability =
        uniform(random, ranges.crosstalk_probability_min, ranges.crosstalk_probability_max);
  }
  if (on(SimRealismFactor::kSoftObstacles)) {
    std::mt19937_64 random = streamFor(seed, SimRealismFactor::kSoftObstacles);
    realism.soft_echo_strength =
        uniform(random, ranges.soft_echo_strength_min, ranges.soft_echo_strength_max);
  }
  return realism;
}

}  // namespace speedy::world
