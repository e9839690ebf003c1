#include "speedy/hw/host_clock.hpp"

#include <chrono>

namespace speedy::hw {

double hostClockS() {
  static const auto epoch = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch).count();
}

}  // namespace speedy::hw
