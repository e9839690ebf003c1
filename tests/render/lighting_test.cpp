#include "speedy/render/lighting.hpp"

#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace speedy::render {
namespace {

using ::testing::HasSubstr;

// The message of the std::invalid_argument `call` throws, or "" when it throws nothing.
template <typename Call>
std::string errorOf(Call&& call) {
  try {
    call();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(Lighting, DefaultsAreThePlainRoomLight) {
  const Lighting lighting;
  EXPECT_EQ(lighting.brightness, 1.0);
  EXPECT_EQ(lighting.spot_intensity, 0.0);
  EXPECT_EQ(lighting.shadow_count, 0);
  EXPECT_EQ(lighting.temperature_shift, 0.0);
  EXPECT_EQ(lighting.noise_sigma, 0.0);
  EXPECT_EQ(lighting.blur_sigma_px, 0.0);
  EXPECT_NO_THROW(validate(lighting));
  EXPECT_EQ(describe(lighting), "nominal");
}

TEST(Lighting, ParsesKeyValueLists) {
  const Lighting lighting = parseLighting(
      "brightness=1.5, spot_intensity=0.8,shadow_count=3,temperature_shift=-0.4,noise_sigma=4,"
      "blur_sigma_px=0.7,seed=42");
  EXPECT_DOUBLE_EQ(lighting.brightness, 1.5);
  EXPECT_DOUBLE_EQ(lighting.spot_intensity, 0.8);
  EXPECT_EQ(lighting.shadow_count, 3);
  EXPECT_DOUBLE_EQ(lighting.temperature_shift, -0.4);
  EXPECT_DOUBLE_EQ(lighting.noise_sigma, 4.0);
  EXPECT_DOUBLE_EQ(lighting.blur_sigma_px, 0.7);
  EXPECT_EQ(lighting.seed, 42u);
}

TEST(Lighting, NominalAndRandomKeywords) {
  EXPECT_EQ(parseLighting("nominal", 9), (Lighting{.seed = 9}));
  EXPECT_EQ(parseLighting("random", 9), randomLighting(9, 0));
  EXPECT_EQ(parseLighting("random:17", 9), randomLighting(9, 17));
  EXPECT_EQ(parseLighting("", 3).seed, 3u);
}

TEST(Lighting, BadSpecsNameWhatIsWrong) {
  EXPECT_THAT(errorOf([] { parseLighting("brightnes=1.2"); }),
              HasSubstr("unknown lighting key 'brightnes'"));
  EXPECT_THAT(errorOf([] { parseLighting("brightness=bright"); }), HasSubstr("brightness"));
  EXPECT_THAT(errorOf([] { parseLighting("brightness=5"); }),
              HasSubstr("brightness = 5 is outside 0.3..2"));
  EXPECT_THAT(errorOf([] { parseLighting("shadow_count=2.5"); }), HasSubstr("shadow_count"));
  EXPECT_THAT(errorOf([] { parseLighting("noise_sigma"); }), HasSubstr("expected key=value"));
  EXPECT_THAT(errorOf([] { parseLighting("random:x"); }), HasSubstr("random:x"));
  EXPECT_THAT(errorOf([] { validate(Lighting{.spot_intensity = -1.0}); }),
              HasSubstr("spot_intensity"));
}

TEST(Lighting, JsonRoundTripsEveryField) {
  const Lighting lighting = randomLighting(5, 3);
  const nlohmann::json json = toJson(lighting);
  for (const char* key :
       {"brightness", "spot_intensity", "spot_cone_deg", "shadow_count", "shadow_darkness",
        "shadow_size_mm", "temperature_shift", "noise_sigma", "blur_sigma_px", "seed"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  EXPECT_EQ(json.size(), 10u);
  EXPECT_EQ(lightingFromJson(json), lighting);
  EXPECT_THAT(errorOf([] { lightingFromJson(nlohmann::json{{"glare", 1}}); }), HasSubstr("glare"));
  EXPECT_THAT(errorOf([] {
                lightingFromJson(nlohmann::json{{"shadow_count", 1.5}});
              }),
              HasSubstr("integer"));
}

TEST(Lighting, RandomLightingIsSeededAndInRange) {
  EXPECT_EQ(randomLighting(1, 2), randomLighting(1, 2));
  EXPECT_NE(randomLighting(1, 2), randomLighting(1, 3));
  EXPECT_NE(randomLighting(1, 2), randomLighting(2, 2));
  int with_spot = 0;
  int with_shadows = 0;
  int with_noise = 0;
  int with_blur = 0;
  constexpr int kDraws = 400;
  for (int i = 0; i < kDraws; ++i) {
    const Lighting lighting = randomLighting(11, i);
    EXPECT_NO_THROW(validate(lighting));
    EXPECT_GE(lighting.brightness, 0.4);
    EXPECT_LE(lighting.brightness, 1.6);
    EXPECT_LE(std::abs(lighting.temperature_shift), 0.6);
    with_spot += lighting.spot_intensity > 0.0;
    with_shadows += lighting.shadow_count > 0;
    with_noise += lighting.noise_sigma > 0.0;
    with_blur += lighting.blur_sigma_px > 0.0;
  }
  // Each effect on in roughly its share of draws (1/2, 1/2, 4/5, 3/10).
  EXPECT_NEAR(with_spot / double(kDraws), 0.5, 0.1);
  EXPECT_NEAR(with_shadows / double(kDraws), 0.5, 0.1);
  EXPECT_NEAR(with_noise / double(kDraws), 0.8, 0.1);
  EXPECT_NEAR(with_blur / double(kDraws), 0.3, 0.1);
}

}  // namespace
}  // namespace speedy::render
