#include "speedy/engine/view_controls.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "speedy/robot/units.hpp"
#include "speedy/world/robot_footprint.hpp"

namespace speedy::engine {

const std::string& requiredParam(const std::map<std::string, std::string>& params,
                                 const std::string& name) {
  const auto found = params.find(name);
  if (found == params.end()) throw std::invalid_argument("missing parameter '" + name + "'");
  return found->second;
}

double numberParam(const std::map<std::string, std::string>& params, const std::string& name) {
  const std::string& text = requiredParam(params, name);
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value)) {
    throw std::invalid_argument(name + " '" + text + "' is not a finite number");
  }
  return value;
}

void expectOnlyParams(const std::map<std::string, std::string>& params,
                      const std::vector<std::string>& names, const std::string& command) {
  for (const auto& [name, value] : params) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      throw std::invalid_argument(command + " takes no parameter '" + name + "'");
    }
  }
}

robot::Pose2D dropPoseParam(const world::LabMap& map,
                            const std::map<std::string, std::string>& params) {
  expectOnlyParams(params, {"x", "y", "heading"}, "drop");
  const robot::Pose2D pose{numberParam(params, "x"), numberParam(params, "y"),
                           robot::wrapDeg(numberParam(params, "heading"))};
  if (!world::robotFitsAt(map, pose, 0.0)) {
    throw std::invalid_argument(fmt::format(
        "drop: the robot does not fit at ({:.0f} mm, {:.0f} mm, {:.0f} deg) (a wall, an obstacle "
        "or outside the map)",
        pose.x_mm, pose.y_mm, pose.heading_deg));
  }
  return pose;
}

}  // namespace speedy::engine
