#!/usr/bin/env bash
# Fuzzes the Pioneer codec and status decoder for a bounded time, then exits: 0 when nothing was
# found, 1 with the crashing input's path when something was. CI runs it for ~30 s; run it longer on
# demand. Seeds come from tests/hw/data/fuzz/ (also the regression inputs every test run replays);
# a crashing input found here belongs there, next to a fix.
# Usage: fuzz/run.sh SECONDS [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:?usage: fuzz/run.sh SECONDS [BUILD_DIR]}"
out="${2:-$root/build-fuzz}"
fuzzer="$("$root/fuzz/build.sh" "$out" | tail -n 1)"
corpus="$out/corpus"
artifacts="$out/artifacts/"
mkdir -p "$corpus" "$artifacts"
set +e
"$fuzzer" -max_total_time="$seconds" -max_len=1024 -timeout=10 -print_final_stats=1 \
  -artifact_prefix="$artifacts" "$corpus" "$root/tests/hw/data/fuzz" 2>"$out/fuzz.log"
status=$?
set -e
grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|#[0-9]+ +DONE)" "$out/fuzz.log" || true
if [[ $status -ne 0 ]]; then
  tail -n 40 "$out/fuzz.log" >&2
  echo "fuzz/run.sh: crash found; inputs in $artifacts - copy them to tests/hw/data/fuzz/" >&2
  exit 1
fi
echo "fuzz/run.sh: ${seconds} s, no crash"
