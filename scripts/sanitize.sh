#!/usr/bin/env bash
# Builds the library, the CLI and the Catch2 tests with AddressSanitizer and
# UndefinedBehaviorSanitizer (option PTZ_SANITIZE) in build-asan/ and runs ctest.
#
#   scripts/sanitize.sh                   # clang++ (falls back to g++ if clang cannot build it)
#   SANITIZE_CXX=g++ scripts/sanitize.sh  # choose the compiler
#
# Any sanitizer report fails the test that triggered it: UBSan halts on the first
# error (the build also uses -fno-sanitize-recover=undefined) and LeakSanitizer
# reports leaks at exit.  The build directory is reconfigured from scratch when
# the compiler changes.
set -uo pipefail
cd "$(dirname "$0")/.." || exit 2
dir=build-asan
cxx=${SANITIZE_CXX:-clang++}

configure_and_build() {  # $1 = compiler
  local want cached
  want=$(command -v "$1") || { echo "sanitize.sh: $1 not found" >&2; return 1; }
  cached=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$dir/CMakeCache.txt" 2>/dev/null)
  if [ -n "$cached" ] && [ "$(readlink -f "$cached")" != "$(readlink -f "$want")" ]; then
    echo "== $dir was configured with $cached: starting it afresh for $1"
    rm -rf "$dir"
  fi
  mkdir -p "$dir"
  echo "== configuring $dir with $1"
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPTZ_SANITIZE=ON -DPTZ_BUILD_TESTS=ON \
    -DCMAKE_CXX_COMPILER="$1" >"$dir/sanitize-configure.log" 2>&1 \
    || { tail -20 "$dir/sanitize-configure.log"; return 1; }
  echo "== building (-j2)"
  cmake --build "$dir" -j2 >"$dir/sanitize-build.log" 2>&1 \
    || { grep -E -B2 -A8 'error|Error' "$dir/sanitize-build.log" | head -60; return 1; }
}

compiler=$cxx
if ! configure_and_build "$cxx"; then
  if [ -z "${SANITIZE_CXX:-}" ] && [ "$cxx" = clang++ ]; then
    echo "!! the build with clang++ failed (the errors are above); falling back to g++, which also supports" \
         "-fsanitize=address,undefined"
    compiler=g++
    rm -rf "$dir"
    configure_and_build g++ || { echo "sanitize.sh: the build with g++ failed too" >&2; exit 2; }
  else
    exit 2
  fi
fi
echo "== ctest ($compiler, ASan + UBSan)"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
start=$(date +%s.%N)
(cd "$dir" && ctest --output-on-failure --no-tests=error) | tee "$dir/ctest.log"
rc=${PIPESTATUS[0]}
end=$(date +%s.%N)
verdict=FAILED; [ $rc -eq 0 ] && verdict=passed
echo "sanitize.sh: ctest with $compiler $verdict in $(awk "BEGIN { printf \"%.1f\", $end - $start }") s;" \
     "$(grep -c '(Skipped)$' "$dir/ctest.log" || true) tests skipped (listed above)"
exit $rc
