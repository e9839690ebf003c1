#include "speedy/engine/trial_record.hpp"

#include <stdexcept>

namespace speedy::engine {

namespace {

std::uint64_t unsignedKey(const nlohmann::json& json, const std::string& key) {
  const auto found = json.find(key);
  if (found == json.end()) {
    throw std::invalid_argument("trial record: key \"" + key + "\" is missing");
  }
  if (!found->is_number_unsigned()) {
    throw std::invalid_argument("trial record: key \"" + key + "\" is not a non-negative integer");
  }
  return found->get<std::uint64_t>();
}

}  // namespace

TrialRecord failedTrialRecord(std::uint64_t index, std::string why) {
  TrialRecord record;
  record.index = index;
  record.error = std::move(why);
  record.result.outcome = Outcome::kError;
  return record;
}

nlohmann::json toJson(const TrialRecord& record) {
  if (record.failed()) {
    return {
        {"index", record.index}, {"outcome", toString(Outcome::kError)}, {"error", *record.error}};
  }
  nlohmann::json json = toJson(record.result);
  json["index"] = record.index;
  json["trial_seed"] = record.trial_seed;
  if (record.realism) json["realism"] = toJson(*record.realism);
  return json;
}

TrialRecord trialRecordFromJson(const nlohmann::json& json) {
  if (!json.is_object()) throw std::invalid_argument("trial record: not a JSON object");
  const std::uint64_t index = unsignedKey(json, "index");
  if (json.contains("error")) {
    if (json.size() != 3 || !json["error"].is_string() || json.value("outcome", "") != "ERROR") {
      throw std::invalid_argument(
          "trial record: a failed trial holds exactly \"index\", \"outcome\": \"ERROR\" and "
          "\"error\" (a string)");
    }
    return failedTrialRecord(index, json["error"].get<std::string>());
  }
  TrialRecord record;
  record.index = index;
  record.trial_seed = unsignedKey(json, "trial_seed");
  std::vector<std::string> caller_keys{"index", "trial_seed"};
  if (const auto realism = json.find("realism"); realism != json.end()) {
    try {
      record.realism = trialRealismFromJson(*realism);
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument(std::string("trial record: ") + error.what());
    }
    caller_keys.emplace_back("realism");
  }
  record.result = trialResultFromJson(json, caller_keys);
  return record;
}

TrialRecord withoutWallClock(TrialRecord record) {
  record.result.wall_time_s = 0.0;
  return record;
}

}  // namespace speedy::engine
