#include "speedy/engine/config.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <variant>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "speedy/engine/config_schema.hpp"
#include "speedy/world/map_loader.hpp"
#include "support/test_files.hpp"

namespace speedy::engine {
namespace {

using test::readFile;

const std::string kCommittedFile = std::string(SPEEDY_SOURCE_DIR) + "/config/speedy.toml";

bool isLowerOfAnOrder(const ConfigSection& section, const std::string& key) {
  for (const ConfigOrder& order : section.orders) {
    if (order.lower_key == key) return true;
  }
  return false;
}

// Of a number or a switch (orders hold only numbers).
double numberOf(const ConfigValue& value) {
  if (const auto* integer = std::get_if<std::int64_t>(&value)) return static_cast<double>(*integer);
  if (const auto* boolean = std::get_if<bool>(&value)) return *boolean ? 1.0 : 0.0;
  return std::get<double>(value);
}

// The field's range, narrowed for a key of an order by its partner's default: a min may rise no
// higher than its max's default, a max fall no lower than its min's.
ConfigRange rangeBesideItsPartner(const ConfigSection& section, const ConfigField& field) {
  auto defaultOf = [&section](const std::string& key) {
    for (const ConfigField& other : section.fields) {
      if (other.key == key) return numberOf(other.get(Config{}));
    }
    ADD_FAILURE() << "order names an unknown key " << key;
    return 0.0;
  };
  ConfigRange range = field.range;
  for (const ConfigOrder& order : section.orders) {
    if (order.lower_key == field.key) {
      range.max_value = std::min(range.max_value, defaultOf(order.upper_key));
    }
    if (order.upper_key == field.key) {
      range.min_value = std::max(range.min_value, defaultOf(order.lower_key));
    }
  }
  return range;
}

// A valid value other than the default, moving a min down and anything else up (the other way at
// the end of its range), so that a file setting only this key still keeps every min at or below
// its max.
ConfigValue otherValue(const ConfigSection& section, const ConfigField& field,
                       const ConfigValue& default_value) {
  const ConfigRange range = rangeBesideItsPartner(section, field);
  const bool down = isLowerOfAnOrder(section, field.key);
  switch (field.kind) {
    case ConfigValueKind::kBoolean: return !std::get<bool>(default_value);
    case ConfigValueKind::kInteger: {
      const auto value = std::get<std::int64_t>(default_value);
      const auto min = static_cast<std::int64_t>(range.min_value);
      const auto max = static_cast<std::int64_t>(range.max_value);
      if ((down && value > min) || value == max) return value - (value - min + 1) / 2;
      return value + (max - value + 1) / 2;
    }
    case ConfigValueKind::kReal: {
      const double value = std::get<double>(default_value);
      if ((down && value > range.min_value) || value == range.max_value) {
        return (value + range.min_value) / 2.0;
      }
      return std::isinf(range.max_value) ? value + 1.0 : (value + range.max_value) / 2.0;
    }
    case ConfigValueKind::kColour:
    case ConfigValueKind::kColourOrMap: {
      // Each channel one level away from the default's (towards the range's middle); "map"
      // becomes the range's lowest grey.
      const auto& color = std::get<ConfigColour>(default_value).color;
      const auto min = static_cast<int>(range.min_value);
      if (!color) {
        const auto level = static_cast<std::uint8_t>(min);
        return ConfigColour{world::RgbColor{level, level, level}};
      }
      const auto away = [&](std::uint8_t level) {
        return static_cast<std::uint8_t>(level == range.max_value ? level - 1 : level + 1);
      };
      return ConfigColour{world::RgbColor{away(color->r), away(color->g), away(color->b)}};
    }
  }
  return default_value;
}

TEST(Config, DefaultFileReadsBackAsTheDefaultsWithTheSameHash) {
  const Config read = parseConfig(defaultConfigText(), "defaults.toml");
  EXPECT_EQ(canonicalText(read), canonicalText(Config{}));
  EXPECT_EQ(configHash(read), configHash(Config{}));
  EXPECT_EQ(configHash(read).size(), 16u);
}

TEST(Config, AnEmptyFileAndAnEmptyPathGiveTheDefaults) {
  EXPECT_EQ(configHash(parseConfig("", "empty.toml")), configHash(Config{}));
  EXPECT_EQ(configHash(loadConfigOrDefaults("")), configHash(Config{}));
}

TEST(Config, TheCommittedFileEqualsPrintDefaults) {
  // On a failure: regenerate it with `build/speedy config --print-defaults > config/speedy.toml`
  // and review the diff.
  EXPECT_EQ(readFile(kCommittedFile), defaultConfigText())
      << "config/speedy.toml is stale: regenerate it with "
         "`build/speedy config --print-defaults > config/speedy.toml`";
  EXPECT_EQ(configHash(loadConfig(kCommittedFile)), configHash(Config{}));
}

TEST(Config, EveryDefaultLiesInItsRangeAndEveryKeyHasAUniqueName) {
  const Config defaults;
  std::set<std::string> names;
  for (const ConfigSection& section : configSections()) {
    for (const ConfigField& field : section.fields) {
      const std::string name = section.name + "." + field.key;
      EXPECT_TRUE(names.insert(name).second) << name << " twice";
      EXPECT_LE(field.range.min_value, field.range.max_value) << name;
      const ConfigValue value = field.get(defaults);
      double number = 0.0;
      if (const auto* real = std::get_if<double>(&value)) number = *real;
      if (const auto* integer = std::get_if<std::int64_t>(&value)) number = *integer;
      if (const auto* colour = std::get_if<ConfigColour>(&value)) {
        EXPECT_EQ(colour->color.has_value(), field.kind == ConfigValueKind::kColour) << name;
        if (colour->color) {
          for (const int level : {colour->color->r, colour->color->g, colour->color->b}) {
            EXPECT_GE(level, field.range.min_value) << name;
            EXPECT_LE(level, field.range.max_value) << name;
          }
        }
      } else if (field.kind != ConfigValueKind::kBoolean) {
        EXPECT_GE(number, field.range.min_value) << name;
        EXPECT_LE(number, field.range.max_value) << name;
      }
    }
    for (const ConfigOrder& order : section.orders) {
      EXPECT_NE(section.find(order.lower_key), nullptr) << section.name << "." << order.lower_key;
      EXPECT_NE(section.find(order.upper_key), nullptr) << section.name << "." << order.upper_key;
    }
  }
}

// Each key alone in a file reaches its own member, and changes the hash.
TEST(Config, EveryKeyAloneReachesItsMemberAndChangesTheHash) {
  const Config defaults;
  const std::string default_hash = configHash(defaults);
  std::set<std::string> hashes;
  for (const ConfigSection& section : configSections()) {
    for (const ConfigField& field : section.fields) {
      const ConfigValue value = otherValue(section, field, field.get(defaults));
      const std::string text =
          "[" + section.name + "]\n" + field.key + " = " + configValueText(value) + "\n";
      SCOPED_TRACE(text);
      const Config read = parseConfig(text, "one_key.toml");
      EXPECT_EQ(field.get(read), value);
      EXPECT_NE(configHash(read), default_hash);
      EXPECT_TRUE(hashes.insert(configHash(read)).second) << "two keys gave the same hash";
    }
  }
}

// The `index`-th of many distinct values in the field's range (booleans aside).
ConfigValue distinctValue(const ConfigField& field, int index) {
  const ConfigRange& range = field.range;
  switch (field.kind) {
    case ConfigValueKind::kBoolean: return false;  // not used: booleans are toggled
    case ConfigValueKind::kInteger: {
      const auto span = static_cast<std::int64_t>(range.max_value - range.min_value) + 1;
      return static_cast<std::int64_t>(range.min_value) + index % span;
    }
    case ConfigValueKind::kReal:
      if (std::isinf(range.max_value) || std::isinf(range.min_value)) {
        return std::max(range.min_value, 0.0) + 1.0 + index;
      }
      return range.min_value + (range.max_value - range.min_value) * (index + 1) / 1000.0;
    case ConfigValueKind::kColour:
    case ConfigValueKind::kColourOrMap: {
      const auto span = static_cast<int>(range.max_value - range.min_value) + 1;
      const auto level = [&](int digit) {
        return static_cast<std::uint8_t>(range.min_value + digit % span);
      };
      return ConfigColour{world::RgbColor{level(index), level(index / span), level(7)}};
    }
  }
  return false;
}

// Every key set at once to its own value (every switch toggled) still reads that value: no two
// keys share a member.
TEST(Config, NoTwoKeysShareAMember) {
  Config changed;
  int index = 0;
  for (const ConfigSection& section : configSections()) {
    for (const ConfigField& field : section.fields) {
      field.set(changed, field.kind == ConfigValueKind::kBoolean
                             ? ConfigValue(!std::get<bool>(field.get(changed)))
                             : distinctValue(field, index++));
    }
  }
  const Config defaults;
  index = 0;
  for (const ConfigSection& section : configSections()) {
    for (const ConfigField& field : section.fields) {
      const ConfigValue expected = field.kind == ConfigValueKind::kBoolean
                                       ? ConfigValue(!std::get<bool>(field.get(defaults)))
                                       : distinctValue(field, index++);
      EXPECT_EQ(field.get(changed), expected) << section.name << "." << field.key;
    }
  }
}

TEST(Config, AChangedValueReachesTheSubsystemStructs) {
  const Config config = parseConfig(
      "[robot]\n"
      "radius_mm = 230\n"  // an integer is taken for a real
      "[controller]\n"
      "max_retries = -1\n"
      "vision_freshness_limit_s = inf\n"
      "[controller.avoid_front]\n"
      "turn_amount_deg = 20.0\n"
      "[sim]\n"
      "free_flight = false\n"
      "[link.robot]\n"
      "link_loss_s = 0.75\n"
      "[detector]\n"
      "green_min_area_px = 60\n",
      "changed.toml");
  EXPECT_EQ(config.robot.radius_mm, 230.0);
  EXPECT_EQ(simConfig(config).robot.radius_mm, 230.0);
  EXPECT_FALSE(simConfig(config).free_flight);
  EXPECT_EQ(pioneerClientConfig(config).params.radius_mm, 230.0);
  EXPECT_EQ(pioneerClientConfig(config).link_loss_s, 0.75);
  EXPECT_EQ(config.detector.green_min_area_px, 60);

  const auto improved = controllerConfig(config, controller::Profile::kImproved);
  EXPECT_EQ(improved.robot.radius_mm, 230.0);
  EXPECT_EQ(improved.avoid_front.turn_amount_deg, 20.0);
  EXPECT_FALSE(improved.effectiveSettings().max_retries.has_value());
  EXPECT_TRUE(std::isinf(improved.effectiveSettings().vision_freshness_limit_s));
  EXPECT_EQ(improved.effectiveSettings().search_timeout_s,
            controller::settingsFor(controller::Profile::kImproved).search_timeout_s);
  // The seed profile keeps the listing's settings; the helpers' parameters apply to both.
  const auto seed = controllerConfig(config, controller::Profile::kSeed);
  EXPECT_FALSE(seed.settings.has_value());
  EXPECT_EQ(seed.avoid_front.turn_amount_deg, 20.0);

  // Written out and read back: the same configuration.
  EXPECT_EQ(canonicalText(parseConfig(toToml(config), "written.toml")), canonicalText(config));
}

// [controller.navigate.*] reach the navigate profile's localizer, planner and path following.
TEST(Config, TheNavigateSectionsReachTheNavigator) {
  const Config config = parseConfig(
      "[controller.navigate.localizer]\n"
      "max_particles = 1234\n"
      "short_mean_free_mm = 2500.0\n"
      "[controller.navigate.planner]\n"
      "clearance_mm = 400.0\n"
      "[controller.navigate.follow_path]\n"
      "max_vel_mm_s = 250.0\n"
      "[controller.navigate]\n"
      "staging_distance_mm = 900.0\n"
      "approach_vel_mm_s = 150\n"
      "follow_vel_mm_s = 120\n",
      "navigate.toml");
  const world::LabMap map = world::loadMap(std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map");
  controller::ControllerConfig navigate = controllerConfig(config, controller::Profile::kNavigate);
  EXPECT_EQ(navigate.navigate.planner.clearance_mm, 400.0);
  EXPECT_EQ(navigate.navigate.follow.max_vel_mm_s, 250.0);
  EXPECT_EQ(navigate.navigate.staging_distance_mm, 900.0);
  // The speeds from the staging pose on are the navigate profile's, not the improved one's.
  EXPECT_EQ(navigate.effectiveSettings().approach_vel_mm_s, 150);
  EXPECT_EQ(navigate.effectiveSettings().follow_vel_mm_s, 120);
  const auto improved = controllerConfig(config, controller::Profile::kImproved);
  EXPECT_EQ(improved.effectiveSettings().approach_vel_mm_s, controller::kGoVelocity);
  EXPECT_EQ(improved.effectiveSettings().follow_vel_mm_s, controller::kKeepVelocity);
  navigate.map = &map;
  const controller::DockingController controller(navigate);
  ASSERT_NE(controller.navigator(), nullptr);
  const controller::nav::LocalizerParams& localizer = controller.navigator()->localizer().params();
  EXPECT_EQ(localizer.max_particles, 1234u);
  EXPECT_EQ(localizer.short_mean_free_mm, 2500.0);
  // Untouched keys keep the defaults.
  EXPECT_EQ(localizer.hit_weight, controller::nav::LocalizerParams{}.hit_weight);
  EXPECT_EQ(controllerConfig(Config{}, controller::Profile::kNavigate)
                .effectiveSettings()
                .approach_vel_mm_s,
            controller::nav::NavigatorParams{}.approach_vel_mm_s);
}

TEST(Config, AStagingDistanceOutsideItsRangeIsRefused) {
  try {
    parseConfig(
        "[controller.navigate]\nstaging_min_distance_mm = 1000.0\nstaging_distance_mm = 900.0\n",
        "staging.toml");
    FAIL() << "expected a refusal";
  } catch (const std::exception& error) {
    EXPECT_NE(std::string(error.what()).find("staging_min_distance_mm"), std::string::npos)
        << error.what();
  }
}

// The one [camera] reaches everything that looks through the webcam.
TEST(Config, TheCameraReachesTheDetectorAndTheController) {
  const Config config = parseConfig(
      "[camera.mount]\ntilt_down_deg = 36.0\nheight_mm = 335.0\n[camera.intrinsics]\nfx_px = "
      "320.0\n",
      "camera.toml");
  for (const robot::CameraModel& camera :
       {cameraModel(config), detectorParams(config, world::LabMap{}).camera,
        controllerConfig(config, controller::Profile::kImproved).camera}) {
    EXPECT_EQ(camera.mount().tilt_down_deg, 36.0);
    EXPECT_EQ(camera.mount().height_mm, 335.0);
    EXPECT_EQ(camera.intrinsics().fx_px, 320.0);
  }
  // The defaults are Speedy's webcam.
  EXPECT_EQ(cameraModel(Config{}).mount().tilt_down_deg, robot::CameraParams{}.mount.tilt_down_deg);
}

// [detector]'s tape colours replace the map's Color=; "map", the map's colour stands.
TEST(Config, TheDetectorsTapeColoursReplaceTheMaps) {
  world::LabMap map;
  map.green = world::GreenTape{};
  map.green->color = {0x1e, 0xa0, 0x3c};
  map.yellow = world::YellowStrip{};
  map.yellow->color = {0xe6, 0xc8, 0x1e};
  const controller::vision::DetectorParams as_mapped = detectorParams(Config{}, map);
  EXPECT_EQ(as_mapped.green_tape_color.g, 0xa0);
  EXPECT_EQ(as_mapped.yellow_tape_color.b, 0x1e);
  const Config config = parseConfig(
      "[detector]\ngreen_tape_colour = \"0x00a651\"\nyellow_tape_colour = \"map\"\n"
      "floor_colour = \"0X808070\"\n",
      "tapes.toml");
  const controller::vision::DetectorParams told = detectorParams(config, map);
  EXPECT_EQ(told.green_tape_color.r, 0);
  EXPECT_EQ(told.green_tape_color.g, 0xa6);
  EXPECT_EQ(told.green_tape_color.b, 0x51);
  EXPECT_EQ(told.yellow_tape_color.r, 0xe6);
  EXPECT_EQ(told.yellow_tape_color.g, 0xc8);
  EXPECT_EQ(told.yellow_tape_color.b, 0x1e);
  EXPECT_EQ(told.floor_color.r, 0x80);
  EXPECT_EQ(told.floor_color.b, 0x70);
  EXPECT_FALSE(Config{}.detector_tapes.green.has_value());
  // Printed as written: the map's form, and "map" for an unset colour.
  const std::string printed = toToml(config);
  EXPECT_NE(printed.find("green_tape_colour = \"0x00a651\"\n"), std::string::npos);
  EXPECT_NE(printed.find("yellow_tape_colour = \"map\"\n"), std::string::npos);
  EXPECT_NE(printed.find("floor_colour = \"0x808070\"\n"), std::string::npos);
}

TEST(Config, TheLightingRangesReachRandomLighting) {
  const Config config = parseConfig(
      "[lighting]\nbrightness_min = 1.25\nbrightness_max = 1.25\nblur_probability = 1.0\n",
      "lighting.toml");
  for (std::uint64_t index = 0; index < 20; ++index) {
    const render::Lighting lighting = render::randomLighting(7, index, config.lighting);
    EXPECT_EQ(lighting.brightness, 1.25);
    EXPECT_GE(lighting.blur_sigma_px, 0.5);
  }
}

// [lighting]'s ranges are those render::parseLighting accepts for the field drawn: each bound is
// accepted, a step beyond it is not.
TEST(Config, TheLightingRangesAreThoseOfTheLightingFields) {
  const ConfigSection* lighting = nullptr;
  for (const ConfigSection& section : configSections()) {
    if (section.name == "lighting") lighting = &section;
  }
  ASSERT_NE(lighting, nullptr);
  int checked = 0;
  for (const ConfigField& field : lighting->fields) {
    if (field.key.ends_with("_probability")) continue;
    std::string name = field.key;  // "spot_cone_min_deg" draws "spot_cone_deg"
    for (const std::string bound : {"_min", "_max"}) {
      if (const auto at = name.find(bound); at != std::string::npos) name.erase(at, bound.size());
    }
    SCOPED_TRACE(field.key + " -> " + name);
    const bool integer = field.kind == ConfigValueKind::kInteger;
    auto text = [&](double value) {
      return integer ? std::to_string(static_cast<long long>(value)) : fmt::format("{}", value);
    };
    const double below = integer ? field.range.min_value - 1
                                 : std::nextafter(field.range.min_value, -kConfigInfinity);
    const double above = integer ? field.range.max_value + 1
                                 : std::nextafter(field.range.max_value, kConfigInfinity);
    EXPECT_NO_THROW(render::parseLighting(name + "=" + text(field.range.min_value)));
    EXPECT_NO_THROW(render::parseLighting(name + "=" + text(field.range.max_value)));
    EXPECT_THROW(render::parseLighting(name + "=" + text(below)), std::invalid_argument);
    EXPECT_THROW(render::parseLighting(name + "=" + text(above)), std::invalid_argument);
    ++checked;
  }
  EXPECT_EQ(checked, 18);
}

struct BadFile {
  const char* text;
  int line;
  const char* key;
  const char* problem;  // a part of the message
};

TEST(Config, ABadFileIsAnErrorNamingFileLineAndKey) {
  const BadFile cases[] = {
      {"[robot]\nradius_mm = 230.0\nradius = 1.0\n", 3, "robot.radius", "unknown key in [robot]"},
      {"[robot]\n\n[camera_x]\nheight_mm = 1.0\n", 3, "camera_x", "unknown section"},
      {"[controller.nothing]\nx = 1\n", 1, "controller.nothing", "unknown key in [controller]"},
      {"[link]\ntimeout_s = 1.0\n", 2, "link.timeout_s", "[link] holds only tables"},
      {"[robot]\nradius_mm = \"big\"\n", 2, "robot.radius_mm", "expected a number, got a string"},
      {"[detector]\ngreen_min_area_px = 48.5\n", 2, "detector.green_min_area_px",
       "expected an integer, got a float"},
      {"[sim]\nfree_flight = 1\n", 2, "sim.free_flight", "expected true or false, got an integer"},
      {"robot = 5\n", 1, "robot", "expected a table, got an integer"},
      {"[robot]\n# a comment\nradius_mm = 5000.0\n", 3, "robot.radius_mm",
       "5000.0 is outside the range 1..2000"},
      {"[link.vision]\npoll_period_s = nan\n", 2, "link.vision.poll_period_s", "outside"},
      {"[controller.stall_recover]\ncycles_to_move = 0\n", 2,
       "controller.stall_recover.cycles_to_move", "0 is outside the range 1..10000"},
      {"[lighting]\nbrightness_min = 1.8\n", 2, "lighting.brightness_min",
       "brightness_min (1.8) must not exceed brightness_max (1.6)"},
      {"[lighting]\nbrightness_min = 1.0\nbrightness_max = 0.5\n", 3, "lighting.brightness_max",
       "must not exceed"},
      // Each camera key in range, but together no camera: the model's check, at the table.
      {"[camera.distortion]\nk1 = -2.0\n", 1, "camera.distortion", "folds the image over"},
      {"[detector]\ngreen_tape_colour = 0x00a651\n", 2, "detector.green_tape_colour",
       "expected a colour \"0xRRGGBB\" or \"map\", got an integer"},
      {"[detector]\ngreen_tape_colour = \"#00a651\"\n", 2, "detector.green_tape_colour",
       "got \"#00a651\""},
      {"[detector]\nfloor_colour = \"map\"\n", 2, "detector.floor_colour",
       "expected a colour \"0xRRGGBB\", got \"map\""},
      {"[detector]\nfloor_colour = \"0x7e007e\"\n", 2, "detector.floor_colour",
       "0x7e007e's green level 0 is outside the range 1..255"},
      {"[controller.navigate.localizer]\nhit_weight = 1.5\n", 2,
       "controller.navigate.localizer.hit_weight", "1.5 is outside the range 0..1"},
      {"[controller.navigate.localizer]\nmin_particles = 6000\n", 2,
       "controller.navigate.localizer.min_particles",
       "min_particles (6000) must not exceed max_particles (5000)"},
      {"[controller.navigate.planner]\ncell_mm = 0.0\n", 2, "controller.navigate.planner.cell_mm",
       "0.0 is outside the range 5..1000"},
      {"[controller.navigate.follow_path]\nblocked_cycles = 0\n", 2,
       "controller.navigate.follow_path.blocked_cycles", "0 is outside the range 1..1000"},
      {"[robot]\nradius_mm = = 3\n", 2, "", ""},  // TOML syntax: toml++'s message, no key
  };
  for (const BadFile& bad : cases) {
    SCOPED_TRACE(bad.text);
    try {
      parseConfig(bad.text, "bad.toml");
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& error) {
      EXPECT_EQ(error.file(), "bad.toml");
      EXPECT_EQ(error.line(), bad.line);
      EXPECT_EQ(error.key(), bad.key);
      EXPECT_NE(error.problem().find(bad.problem), std::string::npos) << error.problem();
      std::string prefix = "bad.toml:" + std::to_string(bad.line) + ": ";
      if (*bad.key != '\0') prefix += std::string(bad.key) + ": ";
      EXPECT_EQ(std::string(error.what()).rfind(prefix, 0), 0u) << error.what();
    }
  }
}

TEST(Config, LoadConfigNamesTheFile) {
  const auto path = std::filesystem::temp_directory_path() / "speedy_config_test_bad.toml";
  {
    std::ofstream file(path);
    file << "[sim]\nphysics_dt_s = 1.0\n";
  }
  try {
    loadConfig(path.string());
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()).rfind(path.string() + ":2: sim.physics_dt_s: ", 0), 0u)
        << error.what();
  }
  std::filesystem::remove(path);
  try {
    loadConfig(path.string());
    ADD_FAILURE() << "a missing file was accepted";
  } catch (const ConfigError& error) {
    EXPECT_EQ(error.file(), path.string());
    EXPECT_EQ(error.line(), 0);
  }
}

TEST(Config, TheHashIsFnv1a64OfTheCanonicalText) {
  // Published FNV-1a 64 test vectors.
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
  char expected[17];
  std::snprintf(expected, sizeof expected, "%016llx",
                static_cast<unsigned long long>(fnv1a64(canonicalText(Config{}))));
  EXPECT_EQ(configHash(Config{}), expected);
  // The canonical text is the effective configuration: comments and key order do not enter it.
  const Config a = parseConfig("[sim]\nbattery_v = 12.0\nstall_time_s = 0.3\n", "a.toml");
  const Config b =
      parseConfig("# another layout\n[sim]\nstall_time_s = 0.30\n\nbattery_v = 12\n", "b.toml");
  EXPECT_EQ(configHash(a), configHash(b));
}

// Runs `speedy ARGS`, its stdout and stderr together.
test::CommandRun runSpeedy(const std::string& args) {
  return test::shell(std::string(SPEEDY_BINARY_DIR) + "/speedy " + args + " 2>&1");
}

TEST(ConfigCommand, PrintsTheDefaultsAndChecksAFile) {
  const auto [print_status, printed] = runSpeedy("config --print-defaults");
  EXPECT_EQ(print_status, 0);
  EXPECT_EQ(printed, defaultConfigText());

  const auto path = std::filesystem::temp_directory_path() / "speedy_config_command_test.toml";
  {
    std::ofstream file(path);
    file << "[robot]\nradius_mm = 230.0\n";
  }
  Config expected;
  expected.robot.radius_mm = 230.0;
  const auto [good_status, good] = runSpeedy("config --check " + path.string());
  EXPECT_EQ(good_status, 0);
  EXPECT_NE(good.find(configHash(expected)), std::string::npos) << good;
  EXPECT_NE(good.find("robot.radius_mm = 230.0 (default: 220.0)"), std::string::npos) << good;
  {
    std::ofstream file(path);
    file << "[robot]\nradius_mm = -1.0\n";
  }
  const auto [bad_status, bad] = runSpeedy("config --check " + path.string());
  EXPECT_EQ(bad_status, 1);
  EXPECT_NE(bad.find(path.string() + ":2: robot.radius_mm: -1.0 is outside"), std::string::npos)
      << bad;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace speedy::engine
