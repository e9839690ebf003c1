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

double numberKey(const nlohmann::json& json, const std::string& key, const std::string& what) {
  if (!json.is_object()) throw std::invalid_argument(what + " is not a JSON object");
  const auto found = json.find(key);
  if (found == json.end()) throw std::invalid_argument(what + ": key \"" + key + "\" is missing");
  if (!found->is_number()) {
    throw std::invalid_argument(what + ": key \"" + key + "\" is not a number");
  }
  return found->get<double>();
}

const nlohmann::json& arrayKey(const nlohmann::json& json, const std::string& key,
                               const std::string& what) {
  const auto found = json.find(key);
  if (found == json.end() || !found->is_array()) {
    throw std::invalid_argument(what + ": key \"" + key + "\" is missing or not an array");
  }
  return *found;
}

std::string stringKey(const nlohmann::json& json, const std::string& key, const std::string& what) {
  const auto found = json.find(key);
  if (found == json.end() || !found->is_string()) {
    throw std::invalid_argument(what + ": key \"" + key + "\" is missing or not a string");
  }
  return found->get<std::string>();
}

}  // namespace

nlohmann::json toJson(const world::KidnapEvent& event) {
  return {{"at_s", event.at_s},
          {"pose",
           {{"x_mm", event.pose.x_mm},
            {"y_mm", event.pose.y_mm},
            {"heading_deg", event.pose.heading_deg}}}};
}

world::KidnapEvent kidnapEventFromJson(const nlohmann::json& json) {
  const std::string what = "trial record: \"kidnap\"";
  world::KidnapEvent event;
  event.at_s = numberKey(json, "at_s", what);
  if (!json.contains("pose")) throw std::invalid_argument(what + ": key \"pose\" is missing");
  const nlohmann::json& pose = json["pose"];
  event.pose = {numberKey(pose, "x_mm", what + " pose"), numberKey(pose, "y_mm", what + " pose"),
                numberKey(pose, "heading_deg", what + " pose")};
  return event;
}

nlohmann::json toJson(const world::MapMismatch& mismatch) {
  nlohmann::json moved = nlohmann::json::array();
  for (const world::MovedFurniture& piece : mismatch.moved) {
    moved.push_back(
        {{"kind", piece.kind == world::MovedFurniture::Kind::kObstacle ? "obstacle" : "distractor"},
         {"index", piece.index},
         {"label", piece.label},
         {"dx_mm", piece.dx_mm},
         {"dy_mm", piece.dy_mm}});
  }
  nlohmann::json boxes = nlohmann::json::array();
  for (const world::BoxObstacle& box : mismatch.added_boxes) {
    boxes.push_back({{"label", box.label},
                     {"x_mm", box.footprint.center.x_mm},
                     {"y_mm", box.footprint.center.y_mm},
                     {"heading_deg", box.footprint.heading_deg},
                     {"length_mm", box.footprint.length_mm},
                     {"width_mm", box.footprint.width_mm},
                     {"height_mm", box.height_mm}});
  }
  nlohmann::json door(nullptr);
  if (mismatch.closed_door) {
    door = {{"ax_mm", mismatch.closed_door->a.x_mm},
            {"ay_mm", mismatch.closed_door->a.y_mm},
            {"bx_mm", mismatch.closed_door->b.x_mm},
            {"by_mm", mismatch.closed_door->b.y_mm}};
  }
  return {{"moved", moved}, {"added_boxes", boxes}, {"closed_door", door}};
}

world::MapMismatch mapMismatchFromJson(const nlohmann::json& json) {
  const std::string what = "trial record: \"map_mismatch\"";
  if (!json.is_object()) throw std::invalid_argument(what + " is not a JSON object");
  world::MapMismatch mismatch;
  for (const nlohmann::json& entry : arrayKey(json, "moved", what)) {
    world::MovedFurniture piece;
    const std::string kind = stringKey(entry, "kind", what + " moved");
    if (kind != "obstacle" && kind != "distractor") {
      throw std::invalid_argument(what + ": moved kind \"" + kind +
                                  "\" is neither obstacle nor distractor");
    }
    piece.kind = kind == "obstacle" ? world::MovedFurniture::Kind::kObstacle
                                    : world::MovedFurniture::Kind::kDistractor;
    if (!entry.contains("index") || !entry["index"].is_number_unsigned()) {
      throw std::invalid_argument(what + ": moved index is missing or not a non-negative integer");
    }
    piece.index = entry["index"].get<std::size_t>();
    piece.label = stringKey(entry, "label", what + " moved");
    piece.dx_mm = numberKey(entry, "dx_mm", what + " moved");
    piece.dy_mm = numberKey(entry, "dy_mm", what + " moved");
    mismatch.moved.push_back(piece);
  }
  for (const nlohmann::json& entry : arrayKey(json, "added_boxes", what)) {
    const std::string box_what = what + " added_boxes";
    world::BoxObstacle box;
    box.label = stringKey(entry, "label", box_what);
    box.footprint.center = {numberKey(entry, "x_mm", box_what), numberKey(entry, "y_mm", box_what)};
    box.footprint.heading_deg = numberKey(entry, "heading_deg", box_what);
    box.footprint.length_mm = numberKey(entry, "length_mm", box_what);
    box.footprint.width_mm = numberKey(entry, "width_mm", box_what);
    box.height_mm = numberKey(entry, "height_mm", box_what);
    box.color = world::kUnmappedBoxColor;
    mismatch.added_boxes.push_back(box);
  }
  const auto door = json.find("closed_door");
  if (door == json.end()) throw std::invalid_argument(what + ": key \"closed_door\" is missing");
  if (!door->is_null()) {
    const std::string door_what = what + " closed_door";
    mismatch.closed_door = world::Segment{
        {numberKey(*door, "ax_mm", door_what), numberKey(*door, "ay_mm", door_what)},
        {numberKey(*door, "bx_mm", door_what), numberKey(*door, "by_mm", door_what)}};
  }
  return mismatch;
}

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
  if (record.kidnap) json["kidnap"] = toJson(*record.kidnap);
  if (record.map_mismatch) json["map_mismatch"] = toJson(*record.map_mismatch);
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
  if (const auto kidnap = json.find("kidnap"); kidnap != json.end()) {
    record.kidnap = kidnapEventFromJson(*kidnap);
    caller_keys.emplace_back("kidnap");
  }
  if (const auto mismatch = json.find("map_mismatch"); mismatch != json.end()) {
    record.map_mismatch = mapMismatchFromJson(*mismatch);
    caller_keys.emplace_back("map_mismatch");
  }
  record.result = trialResultFromJson(json, caller_keys);
  return record;
}

TrialRecord withoutWallClock(TrialRecord record) {
  record.result.wall_time_s = 0.0;
  return record;
}

}  // namespace speedy::engine
