#!/usr/bin/env bash
# Trains the bundled likelihood model, assets/models/likelihood.json:
# renders training sequences into the git-ignored cache/train/ (their own
# motions, seeds, views and backgrounds: never the demo's walk on the
# motorcycle_left background, which evaluation uses) and learns from them.
#   usage: bash assets/train-likelihood.sh [path/to/sillywalk [OUT.json [more learn arguments…]]]
# (assets/real-likelihood.sh uses the last two to learn from the renders and
# a real video together without touching the bundled model.)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
out=${2:-"$root/assets/models/likelihood.json"}
shift $(($# < 2 ? $# : 2))
[ -x "$bin" ] || (cd "$root" && cargo build --release --quiet)
m="$root/assets/mocap"
t="$root/cache/train"
mkdir -p "$t"
"$bin" synth --quiet --motion "$m/deepmimic/walker/0walk_forward.txt" --out "$t/walker" --frames 30 --view-deg 20 --background coffee --seed 101
"$bin" synth --quiet --motion "$m/deepmimic/walker/turn_left0.txt" --out "$t/turn" --frames 30 --view-deg 120 --background rocket --seed 102 --moving-camera
"$bin" synth --quiet --motion "$m/deepmimic/humanoid3d_run.txt" --out "$t/run" --frames 24 --view-deg 70 --background chelsea --seed 103 --blur
"$bin" synth --quiet --motion "$m/cmu/01_01.amc" --out "$t/cmu" --start 300 --frames 30 --fps 30 --view-deg 160 --background astronaut --seed 104
"$bin" synth --quiet --motion "$m/deepmimic/walker/turn_right1.txt" --out "$t/turn2" --frames 30 --view-deg 300 --background brick --seed 105 --noise 8
mkdir -p "$(dirname "$out")"
"$bin" learn likelihood --train "$t/walker" "$t/turn" "$t/run" "$t/cmu" "$t/turn2" "$@" --out "$out"
