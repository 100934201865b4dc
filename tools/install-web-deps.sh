#!/bin/sh
# Installs what the web side needs on Debian 12: Chromium (browser tests), Emscripten
# (the WASM decoder), Draco (the .drc comparison files), libcgal-demo (sample scans),
# then the npm packages pinned in package-lock.json.  Safe to re-run.
#   sh tools/install-web-deps.sh
set -eu
cd "$(dirname "$0")/.."
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
missing=""
command -v chromium >/dev/null 2>&1 || missing="$missing chromium"
command -v em++ >/dev/null 2>&1 || missing="$missing emscripten"
command -v draco_encoder >/dev/null 2>&1 || missing="$missing draco"
[ -f /usr/share/doc/libcgal-dev/data.tar.gz ] || missing="$missing libcgal-demo"
if [ -n "$missing" ]; then
  $SUDO apt-get -o DPkg::Lock::Timeout=600 update
  # shellcheck disable=SC2086
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y --no-install-recommends $missing
fi
npm ci --no-audit --no-fund
