#!/usr/bin/env bash
# Installs the dependencies, builds speedy and runs the main job: one headless docking trial on the
# default map (extra arguments go to `speedy dock`).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j"$(nproc)"
exec build/speedy dock "$@"
