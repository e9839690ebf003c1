#pragma once
// The parameters of the viewer's controls (POST /control/COMMAND?NAME=VALUE...), read with errors
// that name what was wrong; the page's answer is then a 400 with that sentence.

#include <map>
#include <string>
#include <vector>

#include "speedy/robot/robot_status.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::engine {

// A control's parameter `name`; throws std::invalid_argument when it is missing.
const std::string& requiredParam(const std::map<std::string, std::string>& params,
                                 const std::string& name);
// The parameter as a finite number; throws std::invalid_argument naming it otherwise.
double numberParam(const std::map<std::string, std::string>& params, const std::string& name);
// Throws std::invalid_argument naming the first parameter of `params` that is not in `names`.
void expectOnlyParams(const std::map<std::string, std::string>& params,
                      const std::vector<std::string>& names, const std::string& command);

// "drop": the pose x, y (mm) and heading (deg) where the robot fits in `map`; throws
// std::invalid_argument naming the parameter, or the pose when the robot does not fit there.
robot::Pose2D dropPoseParam(const world::LabMap& map,
                            const std::map<std::string, std::string>& params);

}  // namespace speedy::engine
