#!/usr/bin/env bash
# Measures the tracking figures in the README: the demo's sequence tracked
# with the full likelihood and with --no-likelihood, with 500, 2000 and
# 8000 particles, without and with annealing (3 layers), from the truth's
# first pose; the demo itself (from the first frame's 2D joints); and the
# CMU clip. Writes a Markdown table to stdout. All on the CPU path so the
# numbers repeat for a seed.
#   usage: bash assets/track-figures.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
c="$root/cache/figures"
mkdir -p "$c"
"$bin" synth --quiet --motion "$root/assets/mocap/deepmimic/humanoid3d_walk.txt" --out "$c/walk" --frames 60 --seed 1 >/dev/null
"$bin" synth --quiet --motion "$root/assets/mocap/cmu/01_01.amc" --out "$c/cmu" --start 600 --frames 60 --fps 30 --view-deg 30 --seed 2 >/dev/null
row() {
  local name=$1 seq=$2; shift 2
  local t
  t=$("$bin" track --quiet --frames "$c/$seq/frames" --truth "$c/$seq/truth.json" --backend cpu --out "$c/out" "$@")
  local e
  e=$("$bin" eval --truth "$c/$seq/truth.json" --poses "$c/out/poses.json")
  local fps
  fps=$(sed -n 's/.*frames_per_s=\([0-9.]*\).*/\1/p' <<<"$t")
  printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$name" \
    "$(sed -n 's/.*rel_mpjpe_mm=\([0-9.]*\).*/\1/p' <<<"$e")" \
    "$(sed -n 's/.*pa_mpjpe_mm=\([0-9.]*\).*/\1/p' <<<"$e")" \
    "$(sed -n 's/.* mpjpe_mm=\([0-9.]*\).*/\1/p' <<<"$e")" \
    "$(sed -n 's/.*err2d_px=\([0-9.]*\).*/\1/p' <<<"$e")" \
    "$(sed -n 's/.*pck150=\([0-9.]*\).*/\1/p' <<<"$e")" "$fps"
}
echo "| run | rel. MPJPE mm | PA-MPJPE mm | MPJPE mm | 2D px | PCK@150 | frames/s |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"
row "walk, prior alone (--no-likelihood), 2000" walk --no-likelihood --particles 2000
for n in 500 2000 8000; do
  row "walk, $n particles" walk --particles "$n"
  row "walk, $n particles, 3 layers" walk --particles "$n" --layers 3
done
row "CMU 01_01 (jumps) from frame 600, 2000 particles" cmu --particles 2000
"$bin" demo --quiet --cpu --out "$c/demo" | sed 's/^/demo (from 2D joints, --cpu): /'
