#!/usr/bin/env bash
# The likelihood learned from real frames (issue 16, item 7): for each of the
# bundled Pose2Sim cameras 1 and 2 (every second frame at half size, the
# imported triangulation as the truth), the probe (how often the truth
# outscores poses moved off it) with the bundled model learned from renders,
# with a model learned from the other camera's real frames, with one learned
# from the renders and the other camera together, and — not a held-out
# figure — with one learned on the very frames probed; then the tracks from
# the keypoints with every cue on every frame (--cues all; 2000 particles,
# CPU path, seeds 1–3) with each held-out model. Never a model learned on
# the camera it is measured on, except the marked row. About 8 minutes on 2 cores.
#   usage: bash assets/real-likelihood.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
r="$root/assets/real/pose2sim"
c="$root/cache/real-likelihood"
mkdir -p "$c"
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
other() { [ "$1" = 01 ] && echo 02 || echo 01; }
for cam in 01 02; do
  "$bin" import pose2sim --quiet --calib "$r/calibration/Calib.toml" --cam "cam_$cam" --trc "$r/Balancing_for_IK.trc" \
    --video "$r/videos/cam$cam.mp4" --scale 0.5 --out "$c/truth$cam.json" >/dev/null
done
real=(--every 2 --scale 0.5 --frames-per-seq 49)
for cam in 01 02; do
  "$bin" learn likelihood --quiet --video "$r/videos/cam$cam.mp4" --truth "$c/truth$cam.json" "${real[@]}" \
    --out "$c/real$cam.json" >/dev/null
  bash "$root/assets/train-likelihood.sh" "$bin" "$c/mixed$cam.json" --video "$r/videos/cam$cam.mp4" \
    --truth "$c/truth$cam.json" "${real[@]:0:4}" >/dev/null 2>&1
done
# The model of each row (empty: the bundled one) and its label, for a camera.
choose() {
  local o
  o=$(other "$1")
  case $2 in
    bundled) m=""; label="the bundled model (learned from renders)" ;;
    other) m="$c/real$o.json"; label="learned from camera $o's real frames" ;;
    mixed) m="$c/mixed$o.json"; label="learned from the renders and camera $o's real frames" ;;
    own) m="$c/real$1.json"; label="learned on these very frames (not held out)" ;;
  esac
}
echo "| camera | likelihood model | probe: truth wins | one joint moved | median peak offset ° | track, every cue: PA-MPJPE mm (mean, seeds 1–3) | worst seed | root-aligned mm |"
echo "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"
for cam in 01 02; do
  for kind in bundled other mixed own; do
    choose "$cam" "$kind"
    mm=()
    [ -n "$m" ] && mm=(--model "$m")
    pr=$("$bin" probe --quiet --video "$r/videos/cam$cam.mp4" --every 2 --scale 0.5 --truth "$c/truth$cam.json" \
      --cues all "${mm[@]}")
    tr_cols="– | – | –"
    if [ "$kind" != own ]; then
      acc=""
      for seed in 1 2 3; do
        "$bin" track --quiet --video "$r/videos/cam$cam.mp4" --calib "$r/calibration/Calib.toml" --cam "cam_$cam" \
          --keypoints "$r/pose/cam$cam" --every 2 --scale 0.5 --cues all --backend cpu --seed "$seed" "${mm[@]}" \
          --out "$c/out" >/dev/null
        e=$("$bin" eval --quiet --truth "$c/truth$cam.json" --poses "$c/out/poses.json")
        acc+="$(get "$e" pa_mpjpe_mm) $(get "$e" rel_mpjpe_mm)"$'\n'
      done
      tr_cols=$(awk 'NF==2 { p+=$1; r+=$2; n++; if ($1>w) w=$1 } END { printf "%.1f | %.1f | %.1f", p/n, w, r/n }' <<<"$acc")
    fi
    echo "| cam $cam | $label | $(get "$pr" true_wins) | $(get "$pr" true_wins_per_joint) | $(get "$pr" peak_offset_deg_median) | $tr_cols |"
  done
done
