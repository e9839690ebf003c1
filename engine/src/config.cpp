// Reading, printing and hashing the configuration file, all by walking configSections().

#include "speedy/engine/config.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "speedy/engine/config_schema.hpp"
#include "speedy/world/color_text.hpp"

namespace speedy::engine {

namespace {

constexpr std::size_t kCommentColumns = 100;

std::string errorMessage(const std::string& file, int line, const std::string& key,
                         const std::string& problem) {
  std::string message = file;
  if (line > 0) message += fmt::format(":{}", line);
  message += ": ";
  if (!key.empty()) message += key + ": ";
  return message + problem;
}

// The shortest text that reads back as exactly `value` (fmt's shortest round-trip form), as a
// TOML float: with a point or an exponent.
std::string realText(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (std::isnan(value)) return "nan";
  std::string text = fmt::format("{}", value);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

// A range bound as a reader would write it: 1, 0.5, inf.
std::string boundText(double bound) {
  std::string text = realText(bound);
  if (text.ends_with(".0")) text.resize(text.size() - 2);
  return text;
}

const char* kindName(ConfigValueKind kind) {
  switch (kind) {
    case ConfigValueKind::kReal: return "a number";
    case ConfigValueKind::kInteger: return "an integer";
    case ConfigValueKind::kBoolean: return "true or false";
    case ConfigValueKind::kColour: return "a colour \"0xRRGGBB\"";
    case ConfigValueKind::kColourOrMap: return "a colour \"0xRRGGBB\" or \"map\"";
  }
  return "?";
}

const char* tomlTypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time: return "a date or time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

int lineOf(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

const ConfigSection* findSection(std::string_view name) {
  for (const ConfigSection& section : configSections()) {
    if (section.name == name) return &section;
  }
  return nullptr;
}

// A table name that leads to sections ("link" for [link.robot]) without being one.
bool isSectionPrefix(std::string_view name) {
  for (const ConfigSection& section : configSections()) {
    if (section.name.size() > name.size() && section.name.starts_with(name) &&
        section.name[name.size()] == '.') {
      return true;
    }
  }
  return false;
}

std::string sectionNames() {
  std::string names;
  for (const ConfigSection& section : configSections()) {
    names += fmt::format("{}[{}]", names.empty() ? "" : ", ", section.name);
  }
  return names;
}

std::string keyNames(const ConfigSection& section) {
  std::string names;
  for (const ConfigField& field : section.fields) {
    names += (names.empty() ? "" : ", ") + field.key;
  }
  return names;
}

class Reader {
 public:
  Reader(std::string file, Config& config) : file_(std::move(file)), config_(config) {}

  // Reads the table at dotted `path` ("" for the root); `section` is null for the root and for
  // the prefixes of sub-tables.
  void readTable(const toml::table& table, const std::string& path, const ConfigSection* section) {
    for (const auto& [toml_key, node] : table) {
      const std::string key(toml_key.str());
      const std::string full = path.empty() ? key : path + "." + key;
      const ConfigSection* child = findSection(full);
      if (child != nullptr || isSectionPrefix(full)) {
        const toml::table* child_table = node.as_table();
        if (child_table == nullptr) {
          fail(lineOf(node), full, fmt::format("expected a table, got {}", tomlTypeName(node)));
        }
        readTable(*child_table, full, child);
        if (child != nullptr) checkOrders(*child, *child_table, full, lineOf(node));
        continue;
      }
      const ConfigField* field = section != nullptr ? section->find(key) : nullptr;
      if (field == nullptr) {
        if (section == nullptr && path.empty()) {
          fail(lineOf(node), full,
               fmt::format("unknown section (expected one of: {})", sectionNames()));
        }
        if (section == nullptr) {
          fail(lineOf(node), full,
               fmt::format("unknown key: [{}] holds only tables (expected one of: {})", path,
                           sectionNames()));
        }
        fail(lineOf(node), full,
             fmt::format("unknown key in [{}] (expected one of: {})", section->name,
                         keyNames(*section)));
      }
      field->set(config_, valueOf(*field, node, full));
    }
  }

 private:
  [[noreturn]] void fail(int line, const std::string& key, const std::string& problem) const {
    throw ConfigError(file_, line, key, problem);
  }

  [[noreturn]] void wrongType(const ConfigField& field, const toml::node& node,
                              const std::string& key) const {
    fail(lineOf(node), key,
         fmt::format("expected {}, got {}", kindName(field.kind), tomlTypeName(node)));
  }

  ConfigValue valueOf(const ConfigField& field, const toml::node& node,
                      const std::string& key) const {
    const int line = lineOf(node);
    auto checkRange = [&](double value, const std::string& text) {
      if (std::isnan(value) || value < field.range.min_value || value > field.range.max_value) {
        fail(line, key,
             fmt::format("{} is outside the range {}..{}", text, boundText(field.range.min_value),
                         boundText(field.range.max_value)));
      }
    };
    switch (field.kind) {
      case ConfigValueKind::kReal: {
        double value = 0.0;
        if (const auto* real = node.as_floating_point()) {
          value = real->get();
        } else if (const auto* integer = node.as_integer()) {
          value = static_cast<double>(integer->get());
        } else {
          wrongType(field, node, key);
        }
        checkRange(value, realText(value));
        return value;
      }
      case ConfigValueKind::kInteger: {
        const auto* integer = node.as_integer();
        if (integer == nullptr) wrongType(field, node, key);
        checkRange(static_cast<double>(integer->get()), std::to_string(integer->get()));
        return integer->get();
      }
      case ConfigValueKind::kBoolean: {
        const auto* boolean = node.as_boolean();
        if (boolean == nullptr) wrongType(field, node, key);
        return boolean->get();
      }
      case ConfigValueKind::kColour:
      case ConfigValueKind::kColourOrMap: {
        const auto* text = node.as_string();
        if (text == nullptr) wrongType(field, node, key);
        const std::string& value = text->get();
        if (field.kind == ConfigValueKind::kColourOrMap && value == kMapColourText) {
          return ConfigColour{};
        }
        const std::optional<world::RgbColor> color = world::map_text::parseColor(value);
        if (!color) {
          fail(line, key, fmt::format("expected {}, got \"{}\"", kindName(field.kind), value));
        }
        for (const auto& [channel, level] :
             {std::pair{"red", int{color->r}}, std::pair{"green", int{color->g}},
              std::pair{"blue", int{color->b}}}) {
          if (level < field.range.min_value || level > field.range.max_value) {
            fail(line, key,
                 fmt::format("{}'s {} level {} is outside the range {}..{}", value, channel, level,
                             boundText(field.range.min_value), boundText(field.range.max_value)));
          }
        }
        return ConfigColour{color};
      }
    }
    wrongType(field, node, key);
  }

  // A min above its max: the error names the one of the two given in this table (the max when
  // both are), at its line; with neither given, the defaults are in order already.
  void checkOrders(const ConfigSection& section, const toml::table& table, const std::string& path,
                   int table_line) const {
    for (const ConfigOrder& order : section.orders) {
      const double lower = numeric(section.find(order.lower_key)->get(config_));
      const double upper = numeric(section.find(order.upper_key)->get(config_));
      if (lower <= upper) continue;
      const toml::node* node = table.get(order.upper_key);
      const std::string& named = node != nullptr ? order.upper_key : order.lower_key;
      if (node == nullptr) node = table.get(order.lower_key);
      fail(node != nullptr ? lineOf(*node) : table_line, path + "." + named,
           fmt::format("{} ({}) must not exceed {} ({})", order.lower_key, boundText(lower),
                       order.upper_key, boundText(upper)));
    }
  }

  static double numeric(const ConfigValue& value) {
    if (const auto* integer = std::get_if<std::int64_t>(&value)) {
      return static_cast<double>(*integer);
    }
    return std::get<double>(value);
  }

  std::string file_;
  Config& config_;
};

// `text` as "# ..." lines of at most kCommentColumns columns.
std::string commentLines(const std::string& text) {
  std::string lines;
  std::string line = "#";
  std::istringstream words(text);
  std::string word;
  while (words >> word) {
    if (line.size() > 1 && line.size() + 1 + word.size() > kCommentColumns) {
      lines += line + "\n";
      line = "#";
    }
    line += " " + word;
  }
  return lines + line + "\n";
}

std::string fieldComment(const ConfigField& field) {
  std::string text = field.doc;
  if (!field.unit.empty()) text += (text.empty() ? "" : " ") + ("Unit: " + field.unit + ".");
  if (field.kind == ConfigValueKind::kReal || field.kind == ConfigValueKind::kInteger) {
    text += fmt::format("{}Range: {}..{}.", text.empty() ? "" : " ",
                        boundText(field.range.min_value), boundText(field.range.max_value));
  } else if (field.kind != ConfigValueKind::kBoolean) {
    text += fmt::format("{}Form: \"0xRRGGBB\", each channel {}..{}{}.", text.empty() ? "" : " ",
                        boundText(field.range.min_value), boundText(field.range.max_value),
                        field.kind == ConfigValueKind::kColourOrMap ? ", or \"map\"" : "");
  }
  return commentLines(text);
}

constexpr const char* kFileHeader =
    "speedy's configuration: every key with its default value, as `speedy config "
    "--print-defaults` prints it (regenerate config/speedy.toml with `build/speedy config "
    "--print-defaults > config/speedy.toml`). Commands read a file given by --config FILE; a file "
    "needs only the keys it changes, the others keep these defaults. An unknown section or key, "
    "a value of the wrong type or one outside its range is an error naming the file, line and "
    "key. Each key's unit is in its name and in its comment; inf means unbounded.";

}  // namespace

std::string configValueText(const ConfigValue& value) {
  if (const auto* real = std::get_if<double>(&value)) return realText(*real);
  if (const auto* integer = std::get_if<std::int64_t>(&value)) return std::to_string(*integer);
  if (const auto* colour = std::get_if<ConfigColour>(&value)) {
    return fmt::format("\"{}\"", colour->color ? world::map_text::formatColor(*colour->color)
                                               : std::string(kMapColourText));
  }
  return std::get<bool>(value) ? "true" : "false";
}

ConfigError::ConfigError(std::string file, int line, std::string key, std::string problem)
    : std::runtime_error(errorMessage(file, line, key, problem)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      problem_(std::move(problem)) {}

Config parseConfig(std::string_view toml_text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& error) {
    throw ConfigError(source_name, static_cast<int>(error.source().begin.line), "",
                      std::string(error.description()));
  }
  Config config;
  Reader(source_name, config).readTable(root, "", nullptr);
  // The camera's keys are each in range; whether together they make a camera (a lens that does
  // not fold the image over, say) only the model can tell. Its message names the key.
  try {
    robot::CameraModel model(config.camera);
  } catch (const std::invalid_argument& error) {
    const std::string what = error.what();
    const std::string key = what.substr(0, what.find(' '));
    const toml::node_view<toml::node> node = root.at_path(key);
    throw ConfigError(source_name, node ? lineOf(*node.node()) : 0, key,
                      what.size() > key.size() ? what.substr(key.size() + 1) : what);
  }
  return config;
}

Config loadConfig(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw ConfigError(path, 0, "", "cannot open the configuration file");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw ConfigError(path, 0, "", "cannot read the configuration file");
  return parseConfig(text.str(), path);
}

Config loadConfigOrDefaults(const std::string& path) {
  return path.empty() ? Config{} : loadConfig(path);
}

std::string toToml(const Config& config) {
  std::string text = commentLines(kFileHeader);
  for (const ConfigSection& section : configSections()) {
    text += "\n" + commentLines(section.doc) + "[" + section.name + "]\n";
    for (const ConfigField& field : section.fields) {
      text += fieldComment(field) + field.key + " = " + configValueText(field.get(config)) + "\n";
    }
  }
  return text;
}

std::string defaultConfigText() { return toToml(Config{}); }

std::string canonicalText(const Config& config) {
  std::string text;
  for (const ConfigSection& section : configSections()) {
    for (const ConfigField& field : section.fields) {
      text += section.name + "." + field.key + " = " + configValueText(field.get(config)) + "\n";
    }
  }
  return text;
}

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;  // the offset basis
  for (const char byte : bytes) {
    hash ^= static_cast<unsigned char>(byte);
    hash *= 0x100000001b3ULL;  // the 64-bit FNV prime
  }
  return hash;
}

std::string configHash(const Config& config) {
  return fmt::format("{:016x}", fnv1a64(canonicalText(config)));
}

world::SimConfig simConfig(const Config& config) {
  world::SimConfig sim = config.sim;
  sim.robot = config.robot;
  return sim;
}

hw::PioneerClientConfig pioneerClientConfig(const Config& config) {
  hw::PioneerClientConfig client = config.link.robot;
  client.params = config.robot;
  return client;
}

robot::CameraModel cameraModel(const Config& config) { return robot::CameraModel(config.camera); }

controller::vision::DetectorParams detectorParams(const Config& config, const world::LabMap& map) {
  controller::vision::DetectorParams detector =
      controller::vision::useMapLandmarks(config.detector, map);
  detector.green_tape_color = config.detector_tapes.green.value_or(detector.green_tape_color);
  detector.yellow_tape_color = config.detector_tapes.yellow.value_or(detector.yellow_tape_color);
  detector.camera = cameraModel(config);
  return detector;
}

std::unique_ptr<controller::vision::Detector> makeDetector(const Config& config,
                                                           controller::vision::DetectorKind kind,
                                                           const world::LabMap& map) {
  return controller::vision::makeDetector(kind, detectorParams(config, map), config.seed_detector);
}

controller::ControllerConfig controllerConfig(const Config& config, controller::Profile profile) {
  controller::ControllerConfig controller_config;
  controller_config.profile = profile;
  controller_config.camera = cameraModel(config);
  controller_config.robot = config.robot;
  controller_config.stall_recover = config.controller.stall_recover;
  controller_config.avoid_front = config.controller.avoid_front;
  if (profile == controller::Profile::kImproved) {
    controller_config.settings = config.controller.improved;
  } else if (profile == controller::Profile::kNavigate) {
    controller_config.settings = config.controller.improved;
    controller_config.settings->map_navigation = true;
    controller_config.navigate = config.controller.navigate;
  }
  return controller_config;
}

}  // namespace speedy::engine
