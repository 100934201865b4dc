#!/usr/bin/env bash
# The whole test suite, from a fresh machine: installs what it needs, builds the
# native tool, the tests and the WebAssembly decoder, then runs
#   0. style: clang-format and JavaScript syntax (scripts/lint.sh),
#   1. the Catch2 tests, built with warnings as errors under ctest (codec stages, round trips, hostile input, readers),
#   2. the same Catch2 suite built with ASan + UBSan,
#   3. a bounded libFuzzer run on the decoder (FUZZ_SECONDS, default 60) and its regressions,
#   4. the Node and headless-Chromium tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
echo "== style (clang-format, JavaScript syntax)"
bash scripts/lint.sh
# Warnings are errors here, so that a new one fails CI instead of scrolling past.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPTZ_BUILD_TESTS=ON -DPTZ_WERROR=ON >/dev/null
cmake --build build -j"$(nproc)"

echo "== native tests (ctest)"
# Tests whose reference data (PTZ_SHARED_DIR, by default ../shared) is absent are
# skipped, not passed: ctest lists them; say how many.
(cd build && ctest --output-on-failure --no-tests=error -j"$(nproc)") | tee build/ctest.log
echo "ctest: $(grep -c '(Skipped)$' build/ctest.log || true) tests skipped (listed above; ctest -V -R NAME prints why)"

echo "== the native suite again under AddressSanitizer + UndefinedBehaviorSanitizer"
bash scripts/sanitize.sh

echo "== fuzzing the decoder for ${FUZZ_SECONDS:-60} s, the readers and the encoder round trip for half that each, then replaying every past crash"
bash scripts/fuzz.sh

echo "== WebAssembly, viewer and loader tests (node --test)"
PTZ=build/ptz sh tools/test-web.sh
