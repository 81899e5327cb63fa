#!/usr/bin/env bash
# Measures the motion-prior figures in the README: one-step-ahead
# prediction error (mean joint error of the predicted next frame, mm) of
# the smooth, walking and textural priors on walker clips they were not
# trained on. Five folds: each trains on four of the five DeepMimic walker
# clips (the walking model) plus the CMU jumps (smooth and textural), and
# is tested on the fifth and on the DeepMimic walk (never trained on).
# With LaFAN1 in the cache (bash assets/fetch-lafan1.sh) a sixth row adds
# its walking cycles to the training. Writes a Markdown table to stdout.
#   usage: bash assets/prior-figures.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
w="$root/assets/mocap/deepmimic/walker"
walk="$root/assets/mocap/deepmimic/humanoid3d_walk.txt"
cmu="$root/assets/mocap/cmu/01_01.amc"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
clips=(0walk_forward turn_left0 turn_left1 turn_right0 turn_right1)
echo "| trained on | held out | smooth mm | walking mm | textural mm |"
echo "| --- | --- | ---: | ---: | ---: |"
fold() {
  local held=$1; shift
  local train=() c
  for c in "${clips[@]}"; do [ "$c" = "$held" ] || train+=("$w/$c.txt"); done
  # The holdout table's rows: | clip | frames | smooth mm | walking mm | textural mm |
  "$bin" learn prior --motion "${train[@]}" "$cmu" "$@" --walking "${train[@]}" "$@" \
    --holdout "$w/$held.txt" "$walk" --out "$tmp/p.json" 2>/dev/null | grep '^| /' |
    awk -F' *[|] *' -v held="$held" -v extra="${*:+ + LaFAN1}" '{
      n = split($2, p, "/"); name = p[n]; sub(/\.txt$/, "", name)
      printf "| 4 walker clips%s (not %s) | %s | %s | %s | %s |\n", extra, held, name, $4, $5, $6
    }'
}
for held in "${clips[@]}"; do fold "$held"; done
lafan="$root/cache/lafan1/walk.bvh"
if [ -s "$lafan" ]; then fold turn_right1 "$lafan"; fi
