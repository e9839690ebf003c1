#include "speedy/render/lighting.hpp"

#include <charconv>
#include <cmath>
#include <random>
#include <stdexcept>
#include <variant>

#include <fmt/format.h>

#include "speedy/robot/random_stream.hpp"

namespace speedy::render {

namespace {

// One table drives validation, JSON and the --light parser, so the three cannot disagree.
struct Field {
  const char* name;
  std::variant<double Lighting::*, int Lighting::*, std::uint64_t Lighting::*> member;
  double min_value;
  double max_value;
};

const Field kFields[] = {
    {"brightness", &Lighting::brightness, kMinBrightness, kMaxBrightness},
    {"spot_intensity", &Lighting::spot_intensity, 0.0, 1.0},
    {"spot_cone_deg", &Lighting::spot_cone_deg, 5.0, 80.0},
    {"shadow_count", &Lighting::shadow_count, 0.0, 16.0},
    {"shadow_darkness", &Lighting::shadow_darkness, 0.0, 0.9},
    {"shadow_size_mm", &Lighting::shadow_size_mm, 100.0, 3000.0},
    {"temperature_shift", &Lighting::temperature_shift, -1.0, 1.0},
    {"noise_sigma", &Lighting::noise_sigma, 0.0, 40.0},
    {"blur_sigma_px", &Lighting::blur_sigma_px, 0.0, 3.0},
    {"seed", &Lighting::seed, 0.0, 0.0},  // any 64-bit value
};

std::string fieldNames() {
  std::string names;
  for (const Field& field : kFields) {
    names += names.empty() ? "" : ", ";
    names += field.name;
  }
  return names;
}

const Field& findField(std::string_view name) {
  for (const Field& field : kFields) {
    if (name == field.name) {
      return field;
    }
  }
  throw std::invalid_argument(
      fmt::format("unknown lighting key '{}' (expected one of: {})", name, fieldNames()));
}

double numericValue(const Lighting& lighting, const Field& field) {
  return std::visit([&](auto member) { return static_cast<double>(lighting.*member); },
                    field.member);
}

void checkRange(const Field& field, double value) {
  if (std::holds_alternative<std::uint64_t Lighting::*>(field.member)) {
    return;
  }
  if (!std::isfinite(value) || value < field.min_value || value > field.max_value) {
    throw std::invalid_argument(fmt::format("lighting {} = {} is outside {}..{}", field.name, value,
                                            field.min_value, field.max_value));
  }
}

// Sets one field from its text form; throws naming the key on a bad value.
void setFromText(Lighting& lighting, const Field& field, std::string_view text) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  std::visit(
      [&](auto member) {
        using Value = std::remove_reference_t<decltype(lighting.*member)>;
        Value value{};
        const auto [ptr, error] = std::from_chars(begin, end, value);
        if (error != std::errc() || ptr != end || text.empty()) {
          throw std::invalid_argument(
              fmt::format("lighting {}: '{}' is not a valid number", field.name, text));
        }
        checkRange(field, static_cast<double>(value));
        lighting.*member = value;
      },
      field.member);
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) {
    text.remove_prefix(1);
  }
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) {
    text.remove_suffix(1);
  }
  return text;
}

}  // namespace

void validate(const Lighting& lighting) {
  for (const Field& field : kFields) {
    checkRange(field, numericValue(lighting, field));
  }
}

Lighting randomLighting(std::uint64_t seed, std::uint64_t index,
                        const RandomLightingRanges& ranges) {
  auto stream = robot::makeRandomStream(seed, "lighting", index);
  auto uniform = [&stream](double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(stream);
  };
  auto chance = [&stream](double probability) {
    return std::bernoulli_distribution(probability)(stream);
  };
  Lighting lighting;
  // Drawn in a fixed order, every draw made whether or not its effect is on, so that one effect's
  // probability never shifts the numbers of another.
  lighting.brightness = uniform(ranges.brightness_min, ranges.brightness_max);
  lighting.temperature_shift = uniform(ranges.temperature_shift_min, ranges.temperature_shift_max);
  const bool spot_on = chance(ranges.spot_probability);
  const double spot_intensity = uniform(ranges.spot_intensity_min, ranges.spot_intensity_max);
  const double spot_cone_deg = uniform(ranges.spot_cone_min_deg, ranges.spot_cone_max_deg);
  const bool shadows_on = chance(ranges.shadow_probability);
  const int shadow_count =
      std::uniform_int_distribution<int>(ranges.shadow_count_min, ranges.shadow_count_max)(stream);
  const double shadow_darkness = uniform(ranges.shadow_darkness_min, ranges.shadow_darkness_max);
  const double shadow_size_mm = uniform(ranges.shadow_size_min_mm, ranges.shadow_size_max_mm);
  const bool noise_on = chance(ranges.noise_probability);
  const double noise_sigma = uniform(ranges.noise_sigma_min, ranges.noise_sigma_max);
  const bool blur_on = chance(ranges.blur_probability);
  const double blur_sigma_px = uniform(ranges.blur_sigma_min_px, ranges.blur_sigma_max_px);
  if (spot_on) {
    lighting.spot_intensity = spot_intensity;
    lighting.spot_cone_deg = spot_cone_deg;
  }
  if (shadows_on) {
    lighting.shadow_count = shadow_count;
    lighting.shadow_darkness = shadow_darkness;
    lighting.shadow_size_mm = shadow_size_mm;
  }
  lighting.noise_sigma = noise_on ? noise_sigma : 0.0;
  lighting.blur_sigma_px = blur_on ? blur_sigma_px : 0.0;
  lighting.seed = robot::deriveSeed(seed, "lighting-effects", index);
  return lighting;
}

nlohmann::json toJson(const Lighting& lighting) {
  nlohmann::json json = nlohmann::json::object();
  for (const Field& field : kFields) {
    std::visit([&](auto member) { json[field.name] = lighting.*member; }, field.member);
  }
  return json;
}

Lighting lightingFromJson(const nlohmann::json& json) {
  if (!json.is_object()) {
    throw std::invalid_argument("lighting: expected a JSON object");
  }
  Lighting lighting;
  for (const auto& [key, value] : json.items()) {
    const Field& field = findField(key);
    std::visit(
        [&](auto member) {
          using Value = std::remove_reference_t<decltype(lighting.*member)>;
          const bool integral = std::is_integral_v<Value>;
          if (!value.is_number() || (integral && !value.is_number_integer())) {
            throw std::invalid_argument(fmt::format("lighting {}: expected {}", field.name,
                                                    integral ? "an integer" : "a number"));
          }
          if constexpr (std::is_same_v<Value, std::uint64_t>) {
            if (!value.is_number_unsigned()) {
              throw std::invalid_argument(
                  fmt::format("lighting {}: expected an unsigned integer", field.name));
            }
          }
          const Value parsed = value.template get<Value>();
          checkRange(field, static_cast<double>(parsed));
          lighting.*member = parsed;
        },
        field.member);
  }
  return lighting;
}

Lighting parseLighting(std::string_view spec, std::uint64_t default_seed,
                       const RandomLightingRanges& ranges) {
  spec = trim(spec);
  Lighting lighting;
  lighting.seed = default_seed;
  if (spec.empty() || spec == "nominal") {
    return lighting;
  }
  if (spec == "random") {
    return randomLighting(default_seed, 0, ranges);
  }
  if (spec.starts_with("random:")) {
    const std::string_view index_text = spec.substr(7);
    std::uint64_t index = 0;
    const auto [ptr, error] =
        std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
    if (error != std::errc() || ptr != index_text.data() + index_text.size() ||
        index_text.empty()) {
      throw std::invalid_argument(fmt::format(
          "lighting 'random:{}': the index must be a non-negative integer", index_text));
    }
    return randomLighting(default_seed, index, ranges);
  }
  while (!spec.empty()) {
    const std::size_t comma = spec.find(',');
    const std::string_view item = trim(spec.substr(0, comma));
    spec = comma == std::string_view::npos ? std::string_view{} : spec.substr(comma + 1);
    const std::size_t equals = item.find('=');
    if (equals == std::string_view::npos) {
      throw std::invalid_argument(fmt::format(
          "lighting '{}': expected key=value (or 'nominal', 'random', 'random:INDEX')", item));
    }
    setFromText(lighting, findField(trim(item.substr(0, equals))), trim(item.substr(equals + 1)));
  }
  return lighting;
}

std::string describe(const Lighting& lighting) {
  const Lighting defaults;
  std::string text;
  for (const Field& field : kFields) {
    if (std::holds_alternative<std::uint64_t Lighting::*>(field.member)) {
      continue;
    }
    const double value = numericValue(lighting, field);
    if (value != numericValue(defaults, field)) {
      text += fmt::format("{}{}={:.3g}", text.empty() ? "" : " ", field.name, value);
    }
  }
  return text.empty() ? "nominal" : text;
}

}  // namespace speedy::render
