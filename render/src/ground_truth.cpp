#include "speedy/render/ground_truth.hpp"

namespace speedy::render {

nlohmann::json toJson(const GroundTruth& truth) {
  return {
      {"green",
       {{"x", truth.green.x},
        {"y", truth.green.y},
        {"pixels", truth.green.pixels},
        {"visible_fraction", truth.green.visible_fraction}}},
      {"yellow", {{"x", truth.yellow.x}, {"y", truth.yellow.y}, {"pixels", truth.yellow.pixels}}},
      {"distractor_pixels", truth.distractor_pixels},
  };
}

}  // namespace speedy::render
