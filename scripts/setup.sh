#!/usr/bin/env bash
# Installs everything ptz needs on a fresh Debian bookworm machine: compilers and
# libraries from Debian, JavaScript packages from the committed npm lock file.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config        # native build
  libnanoflann-dev libcli11-dev liblzf-dev catch2   # codec, CLI, PCD, tests
  clang libclang-rt-14-dev                # fuzzing and sanitizers
  clang-format                            # style check (scripts/lint.sh)
  emscripten                              # WebAssembly decoder
  chromium                                # browser end-to-end tests
  draco libcgal-demo                      # Draco side-by-side, demo scans
  brotli gzip time                        # baselines and peak memory in the benchmarks
  strace                                  # a test that stops the tool mid-write (signal injection)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get -o DPkg::Lock::Timeout=600 update -qq
  apt-get -o DPkg::Lock::Timeout=600 install -y -qq "${missing[@]}" >/dev/null
fi

if [ ! -d node_modules ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  npm ci --no-audit --no-fund --loglevel=error
fi
