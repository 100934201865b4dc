#!/bin/sh
# Copies real scans shipped in Debian's libcgal-demo package into models/src/ (gitignored):
#   bunny-scan00.off  one raw Stanford bunny range scan (regular scan grid), 37706 points
#   kitten.xyz        laser-scanned kitten, xyz + normals, 5210 points
#   building.ply      dense urban LiDAR-like point set (ascii PLY, xyz + normals + segment), 100000 points
#   radar.xyz         dense sampling of a radar dome, 20950 points
# Usage: sh models/fetch-debian.sh   (installs libcgal-demo with apt-get when the data is missing)
set -eu
cd "$(dirname "$0")"
TARBALL=/usr/share/doc/libcgal-dev/data.tar.gz
if [ ! -f "$TARBALL" ]; then
  echo "fetch-debian: $TARBALL missing, installing libcgal-demo" >&2
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y --no-install-recommends libcgal-demo ||
    { $SUDO apt-get -o DPkg::Lock::Timeout=600 update && \
      $SUDO env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y --no-install-recommends libcgal-demo; }
fi
mkdir -p src
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tar -xzf "$TARBALL" -C "$tmp" \
  data/meshes/bunny00.off data/points_3/kitten.xyz data/points_3/building.ply data/points_3/radar.xyz
cp "$tmp/data/meshes/bunny00.off" src/bunny-scan00.off
cp "$tmp/data/points_3/kitten.xyz" src/kitten.xyz
cp "$tmp/data/points_3/building.ply" src/building.ply
cp "$tmp/data/points_3/radar.xyz" src/radar.xyz
echo "fetch-debian: wrote $(ls src/bunny-scan00.off src/kitten.xyz src/building.ply src/radar.xyz | tr '\n' ' ')"
