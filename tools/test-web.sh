#!/bin/sh
# Builds everything the web tests need, from the same sources, then runs them:
# native CLI (build/), WASM decoder (build-wasm/ -> web/lib/), models (models/out/), tests.
#   sh tools/test-web.sh          (PTZ=path/to/ptz to use another native CLI)
set -eu
cd "$(dirname "$0")/.."
[ -f node_modules/three/package.json ] && [ -f node_modules/playwright-core/package.json ] || npm ci --no-audit --no-fund
if [ -z "${PTZ:-}" ]; then
  [ -f build/CMakeCache.txt ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
  cmake --build build -j2 --target ptz
fi
sh wasm/build.sh
sh models/build.sh
node --test tests/web/
