#include "speedy/render/dataset_label.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace speedy::render {

namespace {

const nlohmann::json& member(const nlohmann::json& object, const char* key, const char* where) {
  if (!object.is_object() || !object.contains(key)) {
    throw std::invalid_argument(fmt::format("label: missing \"{}\" in {}", key, where));
  }
  return object.at(key);
}

int intMember(const nlohmann::json& object, const char* key, const char* where) {
  const nlohmann::json& value = member(object, key, where);
  if (!value.is_number_integer()) {
    throw std::invalid_argument(fmt::format("label: {}.{} must be an integer", where, key));
  }
  return value.get<int>();
}

double numberMember(const nlohmann::json& object, const char* key, const char* where) {
  const nlohmann::json& value = member(object, key, where);
  if (!value.is_number()) {
    throw std::invalid_argument(fmt::format("label: {}.{} must be a number", where, key));
  }
  return value.get<double>();
}

}  // namespace

nlohmann::json toJson(const DatasetLabel& label) {
  nlohmann::json json = {
      {"file", label.file},
      {"index", label.index},
      {"pose",
       {{"x_mm", label.pose.x_mm},
        {"y_mm", label.pose.y_mm},
        {"heading_deg", label.pose.heading_deg}}},
      {"lighting", toJson(label.lighting)},
      {"truth", toJson(label.truth)},
  };
  if (!label.config_hash.empty()) json["config_hash"] = label.config_hash;
  if (!label.realism.is_null()) json["realism"] = label.realism;
  return json;
}

DatasetLabel datasetLabelFromJson(const nlohmann::json& json) {
  DatasetLabel label;
  const nlohmann::json& file = member(json, "file", "the label");
  if (!file.is_string()) {
    throw std::invalid_argument("label: \"file\" must be a string");
  }
  label.file = file.get<std::string>();
  const nlohmann::json& index = member(json, "index", "the label");
  if (!index.is_number_unsigned()) {
    throw std::invalid_argument("label: \"index\" must be a non-negative integer");
  }
  label.index = index.get<std::uint64_t>();
  const nlohmann::json& pose = member(json, "pose", "the label");
  label.pose = {numberMember(pose, "x_mm", "pose"), numberMember(pose, "y_mm", "pose"),
                numberMember(pose, "heading_deg", "pose")};
  label.lighting = lightingFromJson(member(json, "lighting", "the label"));
  const nlohmann::json& truth = member(json, "truth", "the label");
  const nlohmann::json& green = member(truth, "green", "truth");
  label.truth.green = {intMember(green, "x", "truth.green"), intMember(green, "y", "truth.green"),
                       intMember(green, "pixels", "truth.green"),
                       numberMember(green, "visible_fraction", "truth.green")};
  const nlohmann::json& yellow = member(truth, "yellow", "truth");
  label.truth.yellow = {intMember(yellow, "x", "truth.yellow"),
                        intMember(yellow, "y", "truth.yellow"),
                        intMember(yellow, "pixels", "truth.yellow")};
  label.truth.distractor_pixels = intMember(truth, "distractor_pixels", "truth");
  if (json.contains("config_hash")) {
    if (!json["config_hash"].is_string()) {
      throw std::invalid_argument("label: \"config_hash\" must be a string");
    }
    label.config_hash = json["config_hash"].get<std::string>();
  }
  if (json.contains("realism")) {
    if (!json["realism"].is_object() || !json["realism"].contains("group") ||
        !json["realism"]["group"].is_string()) {
      throw std::invalid_argument("label: \"realism\" must be an object with a \"group\" string");
    }
    label.realism = json["realism"];
  }
  return label;
}

}  // namespace speedy::render
