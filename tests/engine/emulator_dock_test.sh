#!/usr/bin/env bash
# End to end through the protocol: `speedy dock` drives `speedy emulate` over TCP and over the
# pseudo-terminal (the serial code path), with the vision server in between, from a fixed start; it
# must dock, as the in-process run from the same start does.
# usage: emulator_dock_test.sh SPEEDY_BINARY
set -euo pipefail
speedy=$1
work=$(mktemp -d /tmp/speedy-e2e.XXXXXX)
emulator=""
cleanup() {
  [[ -n $emulator ]] && kill "$emulator" 2>/dev/null || true
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
start=2000,3270,90

"$speedy" dock --start "$start" --json >"$work/inproc.json" || true
grep -q '"outcome":"DOCKED"' "$work/inproc.json" || { echo "FAILED: in-process run did not dock"; cat "$work/inproc.json"; exit 1; }

for path in tcp pty; do
  port=$((30000 + RANDOM % 20000))
  vision_port=$((port + 1))
  "$speedy" emulate --port "$port" --pty "$work/pty" --vision-port "$vision_port" --start "$start" \
    --speed 2 --duration 120 --quiet &
  emulator=$!
  for _ in $(seq 50); do [[ -e $work/pty ]] && break; sleep 0.1; done
  sleep 0.5
  robot=tcp:127.0.0.1:$port
  [[ $path == pty ]] && robot=serial:$work/pty
  if ! "$speedy" dock --robot "$robot" --vision "tcp:127.0.0.1:$vision_port" --max-time 60 --json \
      >"$work/$path.json"; then
    echo "FAILED: over $path the trial did not dock"; cat "$work/$path.json"; exit 1
  fi
  kill "$emulator" 2>/dev/null || true
  wait "$emulator" 2>/dev/null || true
  emulator=""
  rm -f "$work/pty"
done
echo "PASSED: docked in-process, over TCP and over the pseudo-terminal"
