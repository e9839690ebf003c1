#!/usr/bin/env bash
# Builds the libFuzzer target for the Pioneer codec with Debian's clang (packages clang and
# libclang-rt-14-dev, see scripts/install-deps.sh), with AddressSanitizer and UBSan.
# Usage: fuzz/build.sh [BUILD_DIR]   (default build-fuzz/ at the repository root)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/build-fuzz}"
mkdir -p "$out"
compiler="${CXX_FUZZ:-clang++}"
if ! command -v "$compiler" >/dev/null; then
  echo "fuzz/build.sh: $compiler not found (apt-get install clang libclang-rt-14-dev)" >&2
  exit 2
fi
sources=(
  "$root/fuzz/codec_fuzzer.cpp"
  "$root/hw/src/packet_codec.cpp"
  "$root/hw/src/pioneer_protocol.cpp"
  "$root/hw/src/sip.cpp"
  "$root/hw/src/sim_stat.cpp"
  "$root/robot/src/motion_command.cpp"
  "$root/robot/src/firmware_motion_model.cpp"
  "$root/robot/src/pioneer1.cpp"
)
"$compiler" -std=c++20 -g -O1 -fno-omit-frame-pointer \
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I "$root/hw/include" -I "$root/robot/include" \
  "${sources[@]}" -o "$out/codec_fuzzer"
echo "$out/codec_fuzzer"
