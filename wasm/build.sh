#!/bin/sh
# Builds the WebAssembly decoder with Debian's emscripten alone (no native build:
# the warm-up streams are committed in wasm/warmup/) and copies it to web/lib/.
#   sh wasm/build.sh            (from anywhere; BUILD_DIR overrides build-wasm)
set -eu
cd "$(dirname "$0")/.."
export NODE_PATH=/usr/share/nodejs   # Debian's emscripten needs it to find acorn (web-recipe.md section 2)
BUILD_DIR=${BUILD_DIR:-build-wasm}
out="$BUILD_DIR/wasm"
# A failed link can leave a stale .wasm behind: remove the old outputs first.
rm -f "$out/ptz_decoder.js" "$out/ptz_decoder.wasm"
emcmake cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j2 --target ptz_wasm
mkdir -p web/lib
cp "$out/ptz_decoder.js" "$out/ptz_decoder.wasm" web/lib/
# The glue is a classic script; the project's package.json says "type": "module", so tell
# Node that this folder is CommonJS (require() in the Node tests).  Browsers ignore it.
printf '{ "type": "commonjs" }\n' > web/lib/package.json
for f in web/lib/ptz_decoder.js web/lib/ptz_decoder.wasm; do
  printf '%s: %s bytes, %s gzipped\n' "$f" "$(wc -c <"$f")" "$(gzip -9c "$f" | wc -c)"
done
