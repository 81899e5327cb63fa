#!/usr/bin/env bash
# Which scales the edge cue reads (issue 17: only the scales a limb
# needs, measured by the probe to lose nothing): the likelihood learned
# again from the training renders (assets/train-likelihood.sh) with its
# edges at σ = 2 and 4 (the bundled model), 2 alone, 1, and 1 and 2, each
# probed (how often the truth outscores a pose moved off it, every image
# cue) on
#   - the training renders themselves (8 frames each, seed 1: the set the
#     choice is made on),
#   - the suite's 12 renders, which no model was trained on (as
#     assets/suite.sh probes them; run that first),
#   - the demo's walk (the README's probe command),
#   - the real Pose2Sim cameras 1 and 2 (every second frame at half size,
#     the imported triangulation as the truth);
# then the real walkers of assets/real-walker.sh (run that first) tracked
# as it tracks them — from the first frame's keypoints, then the image
# alone, seeds 1–6 — with each prior and the models of σ = 2 and 4 and of
# σ = 2 alone: the 2D error from the detector's keypoints. Never changes
# the bundled model. About 12 minutes on 2 cores.
#   usage: bash assets/edge-scales.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
r="$root/assets/real/pose2sim"
c="$root/cache/edge-scales"
s="$root/cache/suite"
names=(walk-front walk-side dance-30 dance-60 jump-15 jump-75 kick-45 kick-90 punch-0 punch-60 spin-30 spin-80)
for n in "${names[@]}"; do
  [[ -f $s/$n/truth.json && -d $s/$n/frames ]] || { echo "edge-scales.sh: no $s/$n: run bash assets/suite.sh first" >&2; exit 1; }
done
w="$root/cache/real-walker"
for n in man woman; do
  [[ -f $w/$n/clip.mkv && -f $w/$n/first.json && -f $w/$n/keypoints.json ]] ||
    { echo "edge-scales.sh: no $w/$n: run bash assets/real-walker.sh first" >&2; exit 1; }
done
mkdir -p "$c"
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
for cam in 01 02; do
  "$bin" import pose2sim --quiet --calib "$r/calibration/Calib.toml" --cam "cam_$cam" --trc "$r/Balancing_for_IK.trc" \
    --video "$r/videos/cam$cam.mp4" --scale 0.5 --out "$c/truth$cam.json" >/dev/null
done
"$bin" synth --quiet --motion "$root/assets/mocap/deepmimic/humanoid3d_walk.txt" --out "$c/walk" --frames 60 --seed 1 \
  >/dev/null
# mean, worst and how many under 0.95 of the numbers on stdin
stats() { awk '{ s+=$1; if (n==0 || $1<lo) lo=$1; if ($1<0.95) u++; n++ } END { printf "%.3f | %.3f | %d", s/n, lo, u }'; }
echo "| edges at σ (px) | training renders: mean / worst / under 0.95 (of 5) | suite: mean / worst / under 0.95 (of 12) | the demo's walk | real camera 1 | real camera 2 |"
echo "| --- | ---: | ---: | ---: | ---: | ---: |"
for sigmas in 2,4 2 1 1,2; do
  m="$c/model-${sigmas/,/-}.json"
  bash "$root/assets/train-likelihood.sh" "$bin" "$m" --edge-sigmas "$sigmas" >/dev/null 2>&1
  probe() { get "$("$bin" probe --quiet --model "$m" --cues all "$@")" true_wins; }
  train=$(for t in walker turn run cmu turn2; do
    probe --frames "$root/cache/train/$t/frames" --truth "$root/cache/train/$t/truth.json" --probe-frames 8 --seed 1
  done | stats)
  suite=$(for n in "${names[@]}"; do
    probe --frames "$s/$n/frames" --truth "$s/$n/truth.json" --probe-frames 8 --seed 1
  done | stats)
  walk=$(probe --frames "$c/walk/frames" --truth "$c/walk/truth.json")
  real=()
  for cam in 01 02; do
    real+=("$(probe --video "$r/videos/cam$cam.mp4" --every 2 --scale 0.5 --truth "$c/truth$cam.json")")
  done
  echo "| ${sigmas/,/ and } | ${train//|//} | ${suite//|//} | $walk | ${real[0]} | ${real[1]} |"
done
echo
echo "| walker | prior | edges at σ = 2 and 4: 2D px, mean (seeds 1–6) | edges at σ = 2 alone |"
echo "| --- | --- | ---: | ---: |"
for n in man woman; do
  for prior in walking smooth textural; do
    cells=()
    for sigmas in 2,4 2; do
      m="$c/model-${sigmas/,/-}.json"
      all=()
      for seed in 1 2 3 4 5 6; do
        "$bin" track --quiet --video "$w/$n/clip.mkv" --keypoints "$w/$n/first.json" --backend cpu --seed "$seed" \
          --prior "$prior" --model "$m" --out "$c/track" >/dev/null 2>"$c/track.err"
        all+=("$(get "$("$bin" eval --quiet --poses "$c/track/poses.json" --keypoints "$w/$n/keypoints.json")" err2d_px)")
      done
      mean=$(printf '%s\n' "${all[@]}" | awk '{s+=$1} END{printf "%.1f", s/NR}')
      cells+=("$mean ($(IFS=,; echo "${all[*]}" | sed 's/,/, /g'))")
    done
    echo "| $n | $prior | ${cells[0]} | ${cells[1]} |"
  done
done
