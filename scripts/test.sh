#!/usr/bin/env bash
# Installs the dependencies, builds everything and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j"$(nproc)"
# A bounded fuzzing run of the Pioneer codec and status decoder (libFuzzer), before the suite so
# that CTest's summary stays the last thing printed.
bash fuzz/run.sh 30 build/fuzz
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900
