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
# One row: the mean over seeds 1, 2 and 3 (and the range of the
# root-aligned error), since a particle filter's track moves with its seed.
row() {
  local name=$1 seq=$2; shift 2
  local acc=""
  for seed in 1 2 3; do
    local t e
    t=$("$bin" track --quiet --frames "$c/$seq/frames" --truth "$c/$seq/truth.json" --backend cpu --seed "$seed" --out "$c/out" "$@")
    e=$("$bin" eval --truth "$c/$seq/truth.json" --poses "$c/out/poses.json")
    local vals fps
    vals=$(tr ' ' '\n' <<<"$e" | awk -F= '$1=="rel_mpjpe_mm"{r=$2} $1=="pa_mpjpe_mm"{p=$2} $1=="mpjpe_mm"{m=$2} $1=="err2d_px"{d=$2} $1=="pck150"{k=$2} END{print r, p, m, d, k}')
    fps=$(tr ' ' '\n' <<<"$t" | awk -F= '$1=="frames_per_s"{print $2}')
    acc+="$vals $fps"$'\n'
  done
  awk -v name="$name" 'NF==6 { r+=$1; p+=$2; m+=$3; d+=$4; k+=$5; f+=$6; n++; if (lo==""||$1<lo) lo=$1; if ($1>hi) hi=$1 }
    END { printf "| %s | %.1f (%.1f–%.1f) | %.1f | %.1f | %.1f | %.3f | %.1f |\n", name, r/n, lo, hi, p/n, m/n, d/n, k/n, f/n }' <<<"$acc"
}
echo "| run (mean of seeds 1–3) | rel. MPJPE mm (range) | PA-MPJPE mm | MPJPE mm | 2D px | PCK@150 | frames/s |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"
row "walk, prior alone (--no-likelihood), 2000" walk --no-likelihood --particles 2000
for n in 500 2000 8000; do
  row "walk, $n particles" walk --particles "$n"
  row "walk, $n particles, 3 layers" walk --particles "$n" --layers 3
done
row "CMU 01_01 (jumps) from frame 600, 2000 particles" cmu --particles 2000
"$bin" demo --quiet --cpu --out "$c/demo" | sed 's/^/demo (from 2D joints, --cpu): /'
