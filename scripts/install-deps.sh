#!/usr/bin/env bash
# Installs every Debian 12 package speedy needs to build, test and run. Idempotent: packages already
# present are left alone, and apt-get is skipped entirely when nothing is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libbox2d-dev libopencv-dev libosmesa6-dev libeigen3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libtomlplusplus-dev  # engine/src/config.cpp: the configuration file
  slurmctld slurmd slurm-client munge
  clang libclang-rt-14-dev  # fuzz/build.sh: libFuzzer with ASan/UBSan
  clang-format-14  # scripts/format.sh: the style check
  libcpp-httplib-dev  # engine/view: the live viewer's HTTP server
  chromium  # tests/browser: `speedy report` and `speedy view` pages in a headless browser
  faketime  # engine/sim/src/client_process.cpp: an external client's clock at the emulator's speed
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

if [[ $(id -u) -ne 0 ]]; then
  sudo_cmd=(sudo)
else
  sudo_cmd=()
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
