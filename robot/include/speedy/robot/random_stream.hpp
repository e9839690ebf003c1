#pragma once
// Every random stream in speedy is derived from (seed, purpose[, index]) so that adding a new
// consumer never shifts another's numbers, and the same seed gives the same run bit for bit.
// No global or default-seeded generators anywhere.

#include <cstdint>
#include <random>
#include <string_view>

namespace speedy::robot {

// A 64-bit seed for the stream named `purpose` (e.g. "sonar-noise") of run `seed`, item `index`.
std::uint64_t deriveSeed(std::uint64_t seed, std::string_view purpose, std::uint64_t index = 0);

inline std::mt19937_64 makeRandomStream(std::uint64_t seed, std::string_view purpose,
                                        std::uint64_t index = 0) {
  return std::mt19937_64(deriveSeed(seed, purpose, index));
}

}  // namespace speedy::robot
