#!/usr/bin/env bash
# The robot-only build (SPEEDY_WITH_SIM=OFF): CMake never looked for Box2D or OSMesa, no command
# of the build names them and no binary holds their code; `speedy` has the robot's commands only,
# prints the full build's default configuration, and refuses the simulated backend by name.
# Usage: robot_only_build_test.sh SPEEDY BUILD_DIR SOURCE_DIR
set -u
speedy=$1
build=$2
source=$3
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# find_package(box2d) leaves box2d_DIR in the cache, pkg_check_modules(OSMESA) OSMESA_* entries.
grep -qiE '^(box2d_DIR|OSMESA_)' "$build/CMakeCache.txt" && fail "CMake looked for Box2D or OSMesa"
# Every compile and link command of the build (Ninja's file, or the Makefiles' flags and links).
commands=$(cat "$build/build.ninja" 2>/dev/null ||
  find "$build" \( -name flags.make -o -name link.txt \) -exec cat {} +)
grep -qiE 'box2d|osmesa' <<<"$commands" && fail "a build command names Box2D or OSMesa"
[[ -x $build/tests/speedy_engine_tests ]] || fail "no engine test program in $build/tests"
for binary in "$speedy" "$build"/tests/speedy_*_tests; do
  [[ -x $binary ]] || { fail "$binary is missing"; continue; }
  symbols=$(nm -C "$binary") || { fail "nm cannot read $binary"; continue; }
  libraries=$(ldd "$binary") || { fail "ldd cannot read $binary"; continue; }
  grep -qE ' b2World::| OSMesa' <<<"$symbols" && fail "$binary holds Box2D or OSMesa code"
  grep -qiE 'box2d|osmesa' <<<"$libraries" && fail "$binary loads Box2D or OSMesa"
done

help=$("$speedy" --help 2>&1)
for command in dock vision-server config map-check calibrate vision-eval; do
  grep -qE "^  $command( |$)" <<<"$help" || fail "speedy has no '$command' command"
done
for command in batch compare merge report dataset drive emulate render bench; do
  grep -qE "^  $command( |$)" <<<"$help" && fail "the robot-only speedy has '$command'"
done

"$speedy" config --print-defaults | cmp -s - "$source/config/speedy.toml" ||
  fail "config --print-defaults differs from config/speedy.toml"

output=$("$speedy" dock --map "$source/maps/lab.map" --max-time 1 2>&1)
status=$?
[[ $status -eq 1 ]] || fail "dock --robot sim exited $status (want 1)"
grep -qF "this speedy is the robot-only build (SPEEDY_WITH_SIM=OFF)" <<<"$output" ||
  fail "dock --robot sim: $output"

[[ $failures -eq 0 ]] && echo "PASSED: robot-only build"
exit $((failures > 0))
