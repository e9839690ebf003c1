// Replays every input in tests/hw/data/fuzz/ (the fuzzer's seeds and any input that once crashed it)
// through the fuzz harness, so they stay fixed without a fuzzing toolchain.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "../../fuzz/codec_fuzz_harness.hpp"

namespace speedy::hw {
namespace {

TEST(FuzzRegressionTest, EveryStoredInputPasses) {
  const std::filesystem::path folder = std::filesystem::path(SPEEDY_TEST_DATA_DIR) / "fuzz";
  ASSERT_TRUE(std::filesystem::is_directory(folder)) << folder;
  int inputs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream file(entry.path(), std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)),
                                          std::istreambuf_iterator<char>());
    SCOPED_TRACE(entry.path().filename().string());
    fuzz::fuzzCodecOnce(bytes.data(), bytes.size());  // aborts on a broken invariant
    ++inputs;
  }
  EXPECT_GE(inputs, 5);
}

}  // namespace
}  // namespace speedy::hw
