// libFuzzer entry point for the Pioneer codec and status decoder (see codec_fuzz_harness.hpp).
// Build and run with fuzz/run.sh.

#include <cstddef>
#include <cstdint>

#include "codec_fuzz_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  speedy::hw::fuzz::fuzzCodecOnce(data, size);
  return 0;
}
