#!/usr/bin/env bash
# Builds the native tool and tests (build/) and the WebAssembly decoder (web/lib/).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPTZ_BUILD_TESTS=ON >/dev/null
cmake --build build -j"$jobs"
bash wasm/build.sh
