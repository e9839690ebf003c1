#include "speedy/robot/random_stream.hpp"

namespace speedy::robot {

namespace {

// splitmix64's finaliser: a cheap, well-mixed 64-bit bijection.
std::uint64_t mix(std::uint64_t value) {
  value += 0x9e3779b97f4a7c15ULL;
  value = (value ^ (value >> 30)) * 0xbf58476d1ce4e5b9ULL;
  value = (value ^ (value >> 27)) * 0x94d049bb133111ebULL;
  return value ^ (value >> 31);
}

}  // namespace

std::uint64_t deriveSeed(std::uint64_t seed, std::string_view purpose, std::uint64_t index) {
  // FNV-1a over the purpose, then mixed with the seed and the index.
  std::uint64_t purpose_hash = 0xcbf29ce484222325ULL;
  for (const char character : purpose) {
    purpose_hash = (purpose_hash ^ static_cast<unsigned char>(character)) * 0x100000001b3ULL;
  }
  return mix(mix(seed ^ purpose_hash) ^ index);
}

}  // namespace speedy::robot
