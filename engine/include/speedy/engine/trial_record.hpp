#pragma once
// One line of a batch's trials.jsonl as a typed record, with its one JSON mapping both ways.
//
// A trial that ran to a verdict:  the keys of toJson(TrialResult) plus "index" and "trial_seed",
//                                  and "realism" (toJson(TrialRealism)) when it drew any,
//                                  "kidnap" and "map_mismatch" when the batch had them.
// A trial that did not (it threw, its worker died or passed its deadline):
//   {"index": i, "outcome": "ERROR", "error": why}.

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "speedy/engine/realism.hpp"
#include "speedy/engine/trial.hpp"
#include "speedy/world/kidnap.hpp"
#include "speedy/world/map_mismatch.hpp"

namespace speedy::engine {

struct TrialRecord {
  std::uint64_t index = 0;
  // Set: the trial did not run to a verdict, and this says why; result and trial_seed then hold
  // nothing but result.outcome == kError.
  std::optional<std::string> error;
  std::uint64_t trial_seed = 0;
  // The trial's realism draw; empty for a nominal trial (its record is as before realism existed).
  std::optional<TrialRealism> realism;
  // --kidnap-at and --map-mismatch: what the trial drew; empty without them.
  std::optional<world::KidnapEvent> kidnap;
  std::optional<world::MapMismatch> map_mismatch;
  TrialResult result;

  bool failed() const { return error.has_value(); }
};

TrialRecord failedTrialRecord(std::uint64_t index, std::string why);

nlohmann::json toJson(const TrialRecord& record);
// Throws std::invalid_argument naming the key that is missing, unknown or of the wrong type.
TrialRecord trialRecordFromJson(const nlohmann::json& json);

// {"at_s", "pose": {"x_mm", "y_mm", "heading_deg"}}.
nlohmann::json toJson(const world::KidnapEvent& event);
// {"moved": [{"kind": "obstacle"|"distractor", "index", "label", "dx_mm", "dy_mm"}],
//  "added_boxes": [{"label", "x_mm", "y_mm", "heading_deg", "length_mm", "width_mm", "height_mm"}],
//  "closed_door": null | {"ax_mm", "ay_mm", "bx_mm", "by_mm"}}.
nlohmann::json toJson(const world::MapMismatch& mismatch);
// The inverses; throw std::invalid_argument naming what is missing or of the wrong type.
world::KidnapEvent kidnapEventFromJson(const nlohmann::json& json);
world::MapMismatch mapMismatchFromJson(const nlohmann::json& json);

// `record` with its wall-clock fields zeroed, for comparing runs.
TrialRecord withoutWallClock(TrialRecord record);

}  // namespace speedy::engine
