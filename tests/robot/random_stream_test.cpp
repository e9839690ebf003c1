#include "speedy/robot/random_stream.hpp"

#include <gtest/gtest.h>

namespace speedy::robot {
namespace {

TEST(RandomStream, SameSeedPurposeAndIndexGiveTheSameStream) {
  auto first = makeRandomStream(42, "sonar", 3);
  auto second = makeRandomStream(42, "sonar", 3);
  for (int draw = 0; draw < 100; ++draw) EXPECT_EQ(first(), second());
}

TEST(RandomStream, PurposeSeedAndIndexEachChangeTheStream) {
  const std::uint64_t base = deriveSeed(42, "sonar", 3);
  EXPECT_NE(base, deriveSeed(43, "sonar", 3));
  EXPECT_NE(base, deriveSeed(42, "odometry", 3));
  EXPECT_NE(base, deriveSeed(42, "sonar", 4));
}

}  // namespace
}  // namespace speedy::robot
