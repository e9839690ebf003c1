#include "speedy/world/kidnap.hpp"

#include <cmath>
#include <stdexcept>

#include "speedy/robot/random_stream.hpp"

namespace speedy::world {

KidnapEvent drawKidnap(const LabMap& map, const ReachableFloor& floor, double at_s,
                       std::uint64_t seed, std::uint64_t index) {
  if (!(at_s > 0.0) || !std::isfinite(at_s)) {
    throw std::invalid_argument("kidnap time must be a positive number of seconds");
  }
  std::mt19937_64 random = robot::makeRandomStream(seed, "kidnap-pose", index);
  return {at_s, sampleFreePose(map, floor, kStartMarginMm, random, "a kidnap pose")};
}

}  // namespace speedy::world
