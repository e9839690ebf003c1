#pragma once
// The table behind the configuration file: for each section, its keys, each with the member it
// sets, its unit, its range and the comment printed above it. config_sections.cpp declares it;
// reading, printing and hashing (config.cpp) only walk it, so each fact has one home.
//
// Adding a section is a few declarative lines in config_sections.cpp:
//
//   const ConfigKey<robot::CameraParams> kCameraKeys[] = {
//       {"height_mm", &robot::CameraParams::height_mm, {100.0, 2000.0}, "mm", "Lens above floor."},
//       ...
//   };
//   sections.push_back(makeSection("camera", "The webcam.", kCameraKeys,
//                                  [](auto& config) -> auto& { return config.camera; }));

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "speedy/engine/config.hpp"

namespace speedy::engine {

inline constexpr double kConfigInfinity = std::numeric_limits<double>::infinity();

// kColour: a colour as a map's Color= writes it, the TOML string "0xRRGGBB"; kColourOrMap: that or
// "map" (unset: the map's own colour is kept).
enum class ConfigValueKind { kReal, kInteger, kBoolean, kColour, kColourOrMap };

inline constexpr std::string_view kMapColourText = "map";

struct ConfigColour {
  std::optional<world::RgbColor> color;  // empty: "map"

  friend bool operator==(const ConfigColour& a, const ConfigColour& b) {
    if (a.color.has_value() != b.color.has_value()) return false;
    return !a.color ||
           (a.color->r == b.color->r && a.color->g == b.color->g && a.color->b == b.color->b);
  }
};

using ConfigValue = std::variant<double, std::int64_t, bool, ConfigColour>;

// Inclusive bounds. Integers are compared as doubles; a colour's bounds hold for each of its
// channels; booleans have none.
struct ConfigRange {
  double min_value = -kConfigInfinity;
  double max_value = kConfigInfinity;
};

// One key, type-erased: what config.cpp walks.
struct ConfigField {
  std::string key;
  ConfigValueKind kind = ConfigValueKind::kReal;
  ConfigRange range;
  std::string unit;  // "mm", "deg/s", ...; empty for a pure number, a count or a switch
  std::string doc;
  std::function<ConfigValue(const Config&)> get;
  // `value` is of `kind` and within `range` (the reader checks both first).
  std::function<void(Config&, const ConfigValue&)> set;
};

// Two keys of a section where the first must not exceed the second (a min and its max).
struct ConfigOrder {
  std::string lower_key;
  std::string upper_key;
};

struct ConfigSection {
  std::string name;  // dotted for a sub-table: "controller.stall_recover"
  std::string doc;
  std::vector<ConfigField> fields;
  std::vector<ConfigOrder> orders;

  const ConfigField* find(std::string_view key) const;
};

// Every section in file order.
const std::vector<ConfigSection>& configSections();

// A value as the file writes it: reals in the shortest form that reads back exactly, always with a
// point or an exponent (220.0, 0.0033333333333333335, inf), integers, true / false, colours
// "0x7e7a72" or "map".
std::string configValueText(const ConfigValue& value);

// --- Declaring a section ---

// An optional count stored as -1 for "unbounded" (TOML has no null).
template <class Params>
using OptionalIntMember = std::optional<int> Params::*;

// One key of `Params`, as written in the tables of config_sections.cpp.
template <class Params>
struct ConfigKey {
  std::string_view key;
  std::variant<double Params::*, int Params::*, std::size_t Params::*, bool Params::*,
               OptionalIntMember<Params>, world::RgbColor Params::*,
               std::optional<world::RgbColor> Params::*>
      member;
  ConfigRange range;
  std::string_view unit;
  std::string_view doc;
};

// The section `name` whose keys live in the Params that `part(config)` returns; `part` is a
// generic lambda ([](auto& config) -> auto& { return config.robot; }) so that it serves both the
// reader and the printer.
template <class Params, std::size_t N, class Part>
ConfigSection makeSection(std::string name, std::string doc, const ConfigKey<Params> (&keys)[N],
                          Part part, std::vector<ConfigOrder> orders = {}) {
  ConfigSection section{std::move(name), std::move(doc), {}, std::move(orders)};
  for (const ConfigKey<Params>& key : keys) {
    ConfigField field;
    field.key = key.key;
    field.range = key.range;
    field.unit = key.unit;
    field.doc = key.doc;
    std::visit(
        [&](auto member) {
          using Member = decltype(member);
          if constexpr (std::is_same_v<Member, double Params::*>) {
            field.kind = ConfigValueKind::kReal;
            field.get = [part, member](const Config& config) -> ConfigValue {
              return part(config).*member;
            };
            field.set = [part, member](Config& config, const ConfigValue& value) {
              part(config).*member = std::get<double>(value);
            };
          } else if constexpr (std::is_same_v<Member, int Params::*>) {
            field.kind = ConfigValueKind::kInteger;
            field.get = [part, member](const Config& config) -> ConfigValue {
              return std::int64_t{part(config).*member};
            };
            field.set = [part, member](Config& config, const ConfigValue& value) {
              part(config).*member = static_cast<int>(std::get<std::int64_t>(value));
            };
          } else if constexpr (std::is_same_v<Member, std::size_t Params::*>) {
            // A count: the range's minimum must not be negative.
            field.kind = ConfigValueKind::kInteger;
            field.get = [part, member](const Config& config) -> ConfigValue {
              return static_cast<std::int64_t>(part(config).*member);
            };
            field.set = [part, member](Config& config, const ConfigValue& value) {
              part(config).*member = static_cast<std::size_t>(std::get<std::int64_t>(value));
            };
          } else if constexpr (std::is_same_v<Member, bool Params::*>) {
            field.kind = ConfigValueKind::kBoolean;
            field.get = [part, member](const Config& config) -> ConfigValue {
              return part(config).*member;
            };
            field.set = [part, member](Config& config, const ConfigValue& value) {
              part(config).*member = std::get<bool>(value);
            };
          } else if constexpr (std::is_same_v<Member, world::RgbColor Params::*>) {
            field.kind = ConfigValueKind::kColour;
            field.get = [part, member](const Config& config) -> ConfigValue {
              return ConfigColour{part(config).*member};
            };
            field.set = [part, member](Config& config, const ConfigValue& value) {
              part(config).*member = *std::get<ConfigColour>(value).color;
            };
          } else if constexpr (std::is_same_v<Member, std::optional<world::RgbColor> Params::*>) {
            field.kind = ConfigValueKind::kColourOrMap;
            field.get = [part, member](const Config& config) -> ConfigValue {
              return ConfigColour{part(config).*member};
            };
            field.set = [part, member](Config& config, const ConfigValue& value) {
              part(config).*member = std::get<ConfigColour>(value).color;
            };
          } else {
            field.kind = ConfigValueKind::kInteger;
            field.get = [part, member](const Config& config) -> ConfigValue {
              return std::int64_t{(part(config).*member).value_or(-1)};
            };
            field.set = [part, member](Config& config, const ConfigValue& value) {
              const auto count = std::get<std::int64_t>(value);
              part(config).*member =
                  count < 0 ? std::nullopt : std::optional<int>(static_cast<int>(count));
            };
          }
        },
        key.member);
    section.fields.push_back(std::move(field));
  }
  return section;
}

}  // namespace speedy::engine
