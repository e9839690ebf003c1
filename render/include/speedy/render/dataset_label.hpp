#pragma once
// One line of a labelled image set's labels.jsonl (written by `speedy dataset`, and by
// `speedy render --label`), exactly:
//   {"file":"images/000000.png","index":0,
//    "pose":{"x_mm":..,"y_mm":..,"heading_deg":..},
//    "lighting":{...every Lighting field, see toJson(Lighting)...},
//    "truth":{"green":{"x":int,"y":int,"pixels":int,"visible_fraction":float},
//             "yellow":{"x":int,"y":int,"pixels":int},"distractor_pixels":int},
//    "config_hash":"0123456789abcdef",
//    "realism":{"group":"all","sim":{...},"camera":{...}}}
// `file` is relative to the labels file's directory; `pose` is the robot's (not the camera's)
// true pose in the map frame. `config_hash` is the hash of the effective configuration the image
// was rendered under (the engine's configHash), left out when empty. `realism` is the image's draw
// of the real world's departures (`speedy dataset --realism randomized`, the engine's TrialRealism
// as JSON), left out for a nominal image.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "speedy/render/ground_truth.hpp"
#include "speedy/render/lighting.hpp"
#include "speedy/robot/robot_status.hpp"

namespace speedy::render {

struct DatasetLabel {
  std::string file;
  std::uint64_t index = 0;
  robot::Pose2D pose;
  Lighting lighting;
  GroundTruth truth;
  std::string config_hash;  // empty: not recorded
  nlohmann::json realism;   // null: a nominal image
};

nlohmann::json toJson(const DatasetLabel& label);
// Throws std::invalid_argument naming the first missing or mistyped key.
DatasetLabel datasetLabelFromJson(const nlohmann::json& json);

}  // namespace speedy::render
