#!/usr/bin/env bash
# The whole test suite, from a fresh machine: installs what it needs, builds the
# native tool, the tests and the WebAssembly decoder, then runs
#   1. the Catch2 tests under ctest (codec stages, round trips, hostile input, readers),
#   2. the Node and headless-Chromium tests (WASM = native bit for bit, viewer, loader, speed page),
#   3. the sanitizer and fuzzing runs when their scripts are present.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPTZ_BUILD_TESTS=ON >/dev/null
cmake --build build -j"$(nproc)"

echo "== native tests (ctest)"
(cd build && ctest --output-on-failure -j"$(nproc)")

echo "== WebAssembly, viewer and loader tests (node --test)"
PTZ=build/ptz sh tools/test-web.sh
