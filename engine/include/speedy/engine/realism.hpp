#pragma once
// `--realism nominal|randomized`: the ways the real lab departs from the model, drawn per trial.
// Nominal is the exact lab (every factor off, the simulator and renderer as without realism).
// Randomized draws each selected factor from the configuration's [realism.*] ranges, seeded by the
// trial, so a trial's draw never depends on which worker ran it; the draw is recorded with the
// trial (trials.jsonl, labels.jsonl).
//
// Factors are named one by one across their groups (docs/realism.md lists them with their ranges
// and sources): the simulated robot and sonar (world/sim_realism.hpp), the webcam's mount, lens and
// sensor (render/camera_realism.hpp), the floor and the tape (render/scene_realism.hpp). `--realism-factors a,b`
// selects some of them; a batch with `--ablation` spreads its trials over "all" (every selected
// factor together) and each selected factor alone, and its summary gives each group's success
// rate and median time.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "speedy/render/camera_realism.hpp"
#include "speedy/render/scene_realism.hpp"
#include "speedy/world/sim_realism.hpp"

namespace speedy::engine {

enum class RealismMode { kNominal, kRandomized };
// "nominal" | "randomized"; throws std::invalid_argument naming the text.
RealismMode parseRealismMode(const std::string& text);
std::string toString(RealismMode mode);

// What the [realism.*] sections of the configuration file set: the ranges each factor draws from.
struct RealismRanges {
  world::SimRealismRanges sim;
  render::CameraRealismRanges camera;
  render::SceneRealismRanges scene;
};

// A set of factors, one mask per group.
struct RealismFactorSet {
  world::SimRealismFactors sim = world::kNoSimRealismFactors;
  render::CameraRealismFactors camera = render::kNoCameraRealismFactors;
  render::SceneRealismFactors scene = render::kNoSceneRealismFactors;

  bool empty() const {
    return sim == world::kNoSimRealismFactors && camera == render::kNoCameraRealismFactors &&
           scene == render::kNoSceneRealismFactors;
  }
  bool operator==(const RealismFactorSet&) const = default;
};
RealismFactorSet allRealismFactors();

// Every factor's name in table order ("wheel_diameter", ..., "soft_obstacles").
std::vector<std::string> realismFactorNames();
// "all", or a comma-separated list of factor names. Throws std::invalid_argument naming an
// unknown or repeated factor (and listing the known ones).
RealismFactorSet parseRealismFactors(std::string_view text);
// The names of the factors in `factors`, in table order.
std::vector<std::string> factorNames(const RealismFactorSet& factors);

// How a command draws realism: the mode, the factors it may draw, and for batches the ablation.
struct RealismPlan {
  RealismMode mode = RealismMode::kNominal;
  RealismFactorSet factors = allRealismFactors();
  bool ablation = false;  // batches only: cycle trials through "all" and each factor alone

  bool nominal() const { return mode == RealismMode::kNominal; }
};
// Checks the combination (an ablation or an empty factor set needs randomized). Throws
// std::invalid_argument saying what is wrong.
void validate(const RealismPlan& plan);

// One trial's draw. `group` is "all" (every factor of the plan), a factor's name (that factor alone,
// in an ablation), or "nominal".
struct TrialRealism {
  std::string group = "nominal";
  world::SimRealism sim;
  // The webcam as it really is (render::trueCamera of the believed one) and its sensor effects;
  // the detector keeps believing the configured camera.
  render::CameraRealism camera;
  // The floor and the tape as they really are (the detector knows only the map).
  render::SceneRealism scene;

  bool operator==(const TrialRealism&) const = default;
};

// The draw of the trial with `trial_seed`, number `index` of its batch: nominal for a nominal
// plan; otherwise the plan's factors (with an ablation: trial index % (1 + F) picks "all" or the
// F-th factor alone, in table order) from `ranges`.
TrialRealism drawTrialRealism(const RealismPlan& plan, const RealismRanges& ranges,
                              std::uint64_t trial_seed, std::uint64_t index = 0);

// The groups an ablation of `plan` spreads its trials over, in trial order ("all" first).
std::vector<std::string> ablationGroups(const RealismPlan& plan);

// {"group": ..., "sim": {"left_wheel_diameter_error": ..., ...}, "camera": {...}, "scene": {...}}: every
// value by name.
nlohmann::json toJson(const TrialRealism& realism);
// The inverse of toJson. Throws std::invalid_argument naming the key that is missing, unknown or
// of the wrong type.
TrialRealism trialRealismFromJson(const nlohmann::json& json);

// The plan as recorded in a batch's identity and a dock's result: mode, factors, ablation.
nlohmann::json toJson(const RealismPlan& plan);

}  // namespace speedy::engine
