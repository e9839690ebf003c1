#pragma once
// A number typed by a person (a flag, a viewer control's parameter): the whole text one finite
// decimal number, or nothing.

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace speedy::engine {

inline std::optional<double> finiteNumberOf(const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

}  // namespace speedy::engine
