#!/usr/bin/env bash
# The main job, from a fresh machine: install, build the native tool and the
# WebAssembly decoder, encode the demo models, and serve the viewer on 127.0.0.1.
#   bash scripts/run.sh            (PORT=8080 by default)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
sh models/build.sh
port=${PORT:-8080}
echo "viewer:     http://127.0.0.1:$port/web/index.html"
echo "speed test: http://127.0.0.1:$port/web/speed.html"
echo "embedding:  http://127.0.0.1:$port/web/embed.html  (the smallest PTZLoader page, a template)"
exec node tools/serve.mjs --port "$port"
