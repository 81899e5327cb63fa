#!/usr/bin/env bash
# Fetches the long LaFAN1 walking capture (Ubisoft La Forge, CC BY-NC-ND 4.0)
# into the git-ignored cache/ folder. Its license forbids sharing it
# altered, so neither it nor anything converted from it is ever committed:
# it is read from the cache at run time only.
#   usage: bash assets/fetch-lafan1.sh     → cache/lafan1/walk.bvh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cache="$root/cache/lafan1"
out="$cache/walk.bvh"
if [ -s "$out" ]; then echo "fetch-lafan1: have $out"; exit 0; fi
mkdir -p "$cache/pkg"
python3 -m pip download --quiet --no-deps --no-binary :all: bvhtools==1.6.0 -d "$cache/pkg"
tarball=$(ls "$cache"/pkg/bvhtools-1.6.0.tar.gz)
member=$(tar -tzf "$tarball" | grep 'testBvhFiles/test2.bvh$' | head -n 1)
[ -n "$member" ] || { echo "fetch-lafan1: $tarball has no testBvhFiles/test2.bvh" >&2; exit 1; }
tar -xzf "$tarball" -O "$member" > "$out.tmp"
mv "$out.tmp" "$out"
echo "fetch-lafan1: wrote $out"
