#include "speedy/engine/realism.hpp"

#include "speedy/engine/config.hpp"

#include <set>
#include <stdexcept>

#include "speedy/robot/random_stream.hpp"

namespace speedy::engine {

namespace {

// One factor of any group, by name.
struct FactorEntry {
  std::string_view name;
  RealismFactorSet alone;
};

const std::vector<FactorEntry>& factorTable() {
  static const std::vector<FactorEntry> table = [] {
    std::vector<FactorEntry> entries;
    for (const world::SimRealismFactorName& entry : world::kSimRealismFactorNames) {
      RealismFactorSet alone;
      alone.sim = world::factorBit(entry.factor);
      entries.push_back({entry.name, alone});
    }
    for (const render::CameraRealismFactorName& entry : render::kCameraRealismFactorNames) {
      RealismFactorSet alone;
      alone.camera = render::factorBit(entry.factor);
      entries.push_back({entry.name, alone});
    }
    for (const render::SceneRealismFactorName& entry : render::kSceneRealismFactorNames) {
      RealismFactorSet alone;
      alone.scene = render::factorBit(entry.factor);
      entries.push_back({entry.name, alone});
    }
    return entries;
  }();
  return table;
}

RealismFactorSet unite(const RealismFactorSet& a, const RealismFactorSet& b) {
  RealismFactorSet both;
  both.sim = a.sim | b.sim;
  both.camera = a.camera | b.camera;
  both.scene = a.scene | b.scene;
  return both;
}

bool contains(const RealismFactorSet& set, const RealismFactorSet& factor) {
  return (set.sim & factor.sim) == factor.sim && (set.camera & factor.camera) == factor.camera &&
         (set.scene & factor.scene) == factor.scene;
}

std::string knownFactors() {
  std::string names;
  for (const FactorEntry& entry : factorTable()) {
    if (!names.empty()) names += ", ";
    names += entry.name;
  }
  return names;
}

[[noreturn]] void badKey(const std::string& key, const std::string& problem) {
  throw std::invalid_argument("realism: key \"" + key + "\" " + problem);
}

world::SimRealism simRealismFromJson(const nlohmann::json& json) {
  if (!json.is_object()) badKey("sim", "is not an object");
  world::SimRealism realism;
  std::size_t read = 0;
  for (const world::SimRealismField& field : world::kSimRealismFields) {
    const std::string key = "sim." + std::string(field.name);
    const auto found = json.find(std::string(field.name));
    if (found == json.end()) badKey(key, "is missing");
    ++read;
    if (field.real) {
      if (!found->is_number()) badKey(key, "is not a number");
      realism.*field.real = found->get<double>();
    } else {
      if (!found->is_boolean()) badKey(key, "is not true or false");
      realism.*field.flag = found->get<bool>();
    }
  }
  if (read != json.size()) {
    for (const auto& [key, value] : json.items()) {
      bool known = false;
      for (const world::SimRealismField& field : world::kSimRealismFields) {
        known = known || field.name == key;
      }
      if (!known) badKey("sim." + key, "is not a realism value");
    }
  }
  return realism;
}

}  // namespace

RealismMode parseRealismMode(const std::string& text) {
  if (text == "nominal") return RealismMode::kNominal;
  if (text == "randomized") return RealismMode::kRandomized;
  throw std::invalid_argument("unknown realism mode '" + text +
                              "' (expected nominal or randomized)");
}

std::string toString(RealismMode mode) {
  return mode == RealismMode::kNominal ? "nominal" : "randomized";
}

RealismFactorSet allRealismFactors() {
  RealismFactorSet all;
  for (const FactorEntry& entry : factorTable()) all = unite(all, entry.alone);
  return all;
}

std::vector<std::string> realismFactorNames() { return factorNames(allRealismFactors()); }

RealismFactorSet parseRealismFactors(std::string_view text) {
  if (text == "all") return allRealismFactors();
  RealismFactorSet chosen;
  std::set<std::string, std::less<>> seen;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string_view name = text.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    const FactorEntry* match = nullptr;
    for (const FactorEntry& entry : factorTable()) {
      if (entry.name == name) match = &entry;
    }
    if (match == nullptr) {
      throw std::invalid_argument("unknown realism factor '" + std::string(name) +
                                  "' (expected all, or some of: " + knownFactors() + ")");
    }
    if (!seen.insert(std::string(name)).second) {
      throw std::invalid_argument("realism factor '" + std::string(name) + "' given twice");
    }
    chosen = unite(chosen, match->alone);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return chosen;
}

std::vector<std::string> factorNames(const RealismFactorSet& factors) {
  std::vector<std::string> names;
  for (const FactorEntry& entry : factorTable()) {
    if (contains(factors, entry.alone)) names.emplace_back(entry.name);
  }
  return names;
}

void validate(const RealismPlan& plan) {
  if (plan.nominal() && plan.ablation) {
    throw std::invalid_argument("an ablation needs --realism randomized");
  }
  if (!plan.nominal() && plan.factors.empty()) {
    throw std::invalid_argument("--realism randomized needs at least one factor");
  }
}

std::vector<std::string> ablationGroups(const RealismPlan& plan) {
  std::vector<std::string> groups{"all"};
  for (const std::string& name : factorNames(plan.factors)) groups.push_back(name);
  return groups;
}

TrialRealism drawTrialRealism(const RealismPlan& plan, const RealismRanges& ranges,
                              std::uint64_t trial_seed, std::uint64_t index) {
  validate(plan);
  TrialRealism realism;
  if (plan.nominal()) return realism;
  RealismFactorSet factors = plan.factors;
  realism.group = "all";
  if (plan.ablation) {
    const std::vector<std::string> groups = ablationGroups(plan);
    realism.group = groups[index % groups.size()];
    if (realism.group != "all") factors = parseRealismFactors(realism.group);
  }
  const std::uint64_t seed = robot::deriveSeed(trial_seed, "realism", 0);
  realism.sim = world::sampleSimRealism(ranges.sim, seed, factors.sim);
  realism.camera = render::sampleCameraRealism(ranges.camera, seed, factors.camera);
  realism.scene = render::sampleSceneRealism(ranges.scene, seed, factors.scene);
  return realism;
}

nlohmann::json toJson(const TrialRealism& realism) {
  nlohmann::json sim = nlohmann::json::object();
  for (const world::SimRealismField& field : world::kSimRealismFields) {
    if (field.real) {
      sim[std::string(field.name)] = realism.sim.*field.real;
    } else {
      sim[std::string(field.name)] = realism.sim.*field.flag;
    }
  }
  return {{"group", realism.group},
          {"sim", sim},
          {"camera", render::toJson(realism.camera)},
          {"scene", render::toJson(realism.scene)}};
}

TrialRealism trialRealismFromJson(const nlohmann::json& json) {
  if (!json.is_object()) throw std::invalid_argument("realism: not a JSON object");
  for (const auto& [key, value] : json.items()) {
    if (key != "group" && key != "sim" && key != "camera" && key != "scene") {
      badKey(key, "is not a realism key");
    }
  }
  TrialRealism realism;
  const auto group = json.find("group");
  if (group == json.end()) badKey("group", "is missing");
  if (!group->is_string()) badKey("group", "is not a string");
  realism.group = group->get<std::string>();
  const auto sim = json.find("sim");
  if (sim == json.end()) badKey("sim", "is missing");
  realism.sim = simRealismFromJson(*sim);
  const auto camera = json.find("camera");
  if (camera == json.end()) badKey("camera", "is missing");
  try {
    realism.camera = render::cameraRealismFromJson(*camera);
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(std::string("realism: camera: ") + error.what());
  }
  const auto scene = json.find("scene");
  if (scene == json.end()) badKey("scene", "is missing");
  try {
    realism.scene = render::sceneRealismFromJson(*scene);
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(std::string("realism: scene: ") + error.what());
  }
  return realism;
}

world::SimConfig simConfig(const Config& config, const world::LabMap& map,
                           const TrialRealism& realism) {
  world::SimConfig sim = simConfig(config);
  sim.realism = realism.sim;
  for (const world::BoxObstacle& box : map.obstacles) {
    if (box.fabric) sim.soft_obstacle_labels.push_back(box.label);
  }
  return sim;
}

nlohmann::json toJson(const RealismPlan& plan) {
  return {{"mode", toString(plan.mode)},
          {"factors", plan.nominal() ? std::vector<std::string>{} : factorNames(plan.factors)},
          {"ablation", plan.ablation}};
}

}  // namespace speedy::engine
