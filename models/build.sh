#!/bin/sh
# Builds the demo/test models: models/src/* (Debian scans + synthetic) and every scan in
# ../shared/models (when present) -> models/out/NAME.ptz, NAME.drc (Draco, for the speed
# comparison) and models/out/index.json.
#
#   sh models/build.sh          needs the native CLI (build/ptz, or $PTZ):
#                               cmake -S . -B build && cmake --build build -j2
# Environment: PTZ=path/to/ptz, PTZ_BITS=12 (passed as -b when set), NO_DRACO=1 to skip .drc.
set -eu
cd "$(dirname "$0")/.."
PTZ=${PTZ:-build/ptz}
if [ ! -x "$PTZ" ]; then
  echo "models/build.sh: $PTZ not found; build the CLI first: cmake -S . -B build && cmake --build build -j2" >&2
  exit 1
fi

# Sources: fetch the Debian scans and generate the synthetic ones when missing.
[ -f models/src/bunny-scan00.off ] || sh models/fetch-debian.sh
[ -f models/src/synth-wavy-sheet.ply ] || node models/generate.mjs

# One input per name; ../shared/models comes first (its bunny-scan00.off is the same scan).
inputs=""
seen=" "
for f in ../shared/models/* models/src/*; do
  [ -f "$f" ] || continue
  case "$f" in
    *.ply|*.pcd|*.xyz|*.pts|*.obj|*.off) ;;
    *) continue ;;
  esac
  base=$(basename "$f"); stem=${base%.*}
  case "$seen" in *" $stem "*) continue ;; esac
  seen="$seen$stem "
  inputs="$inputs $f"
done

rm -rf models/out
mkdir -p models/out
bits_opt=""
[ -n "${PTZ_BITS:-}" ] && bits_opt="-b $PTZ_BITS"
status=0
# shellcheck disable=SC2086
"$PTZ" encode $inputs $bits_opt -d models/out -f || status=$?
if [ "$status" -ne 0 ]; then
  echo "models/build.sh: ptz encode exited with $status (some inputs failed; see above)" >&2
fi
ls models/out/*.ptz >/dev/null 2>&1 || { echo "models/build.sh: no .ptz produced" >&2; exit 1; }

# Draco point clouds of the same (quantised) points for the speed page: decode to PLY,
# make it float32 (draco_encoder reads no doubles), re-encode.
if [ -z "${NO_DRACO:-}" ] && command -v draco_encoder >/dev/null 2>&1; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  for p in models/out/*.ptz; do
    name=$(basename "$p" .ptz)
    if "$PTZ" decode "$p" -o "$tmp/$name.ply" -f -q >/dev/null 2>&1 &&
       node tools/ply-float.mjs "$tmp/$name.ply" "$tmp/$name.f32.ply" &&
       draco_encoder -point_cloud -i "$tmp/$name.f32.ply" -o "models/out/$name.drc" -qp 12 -cl 7 >/dev/null 2>&1; then
      :
    else
      echo "models/build.sh: no Draco file for $name" >&2
      rm -f "models/out/$name.drc"
    fi
    rm -f "$tmp/$name.ply" "$tmp/$name.f32.ply"
  done
else
  echo "models/build.sh: draco_encoder not found (apt-get install draco) or NO_DRACO set: no .drc files" >&2
fi

PTZ="$PTZ" node tools/make-index.mjs
