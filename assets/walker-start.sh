#!/usr/bin/env bash
# The real walker's test (assets/real-walker.sh) on rendered walks with a
# 3D truth: each prior started from the first frame's keypoints, then the
# image alone, on renders of the DeepMimic walk, which no model sillywalk
# tracks with was trained on (the suite's walk-front and walk-side, as
# assets/suite.sh renders them: 0° at 4 m and 90° at 6 m with a panning
# camera, 30 fps, 38 frames). The keypoint file keeps its first frame only
# (synth's noisy keypoints: σ = 3 px, 5% missed, 2% of the left–right
# pairs swapped); the camera is the render's; 2000 particles, CPU path,
# seeds 1–4. The walking prior by default spreads its root's place on
# the frames the image alone steers; it runs again without that spread
# (--place-spread 0, as before 2026-12-25), and with --start-boost 2 over
# the first second (--start-frames 30), the setting assets/real-walker.sh
# measures on the real walkers. Then the walking and smooth priors (the
# boost and no spread too) without the camera, as the
# real walkers are tracked (the default camera: the root-aligned error then
# includes the camera's wrong focal length, the 2D error does not). Root-aligned MPJPE (mm) and the 2D error
# against the true joints (px), the mean over the seeds. About 7 minutes
# on 2 cores.
#   usage: bash assets/walker-start.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
m="$root/assets/mocap/deepmimic"
c="$root/cache/walker-start"
mkdir -p "$c"
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
# name view distance background seed extra (the suite's)
sequences=(
  "walk-front 0 4 coffee 201"
  "walk-side 90 6 brick 202 --moving-camera"
)
echo "| sequence | camera | prior (from the first frame's keypoints, then the image alone) | root-aligned mm: mean (seeds 1–4) | 2D px |"
echo "| --- | --- | --- | ---: | ---: |"
for s in "${sequences[@]}"; do
  read -r name view dist bg seed extra <<<"$s"
  d="$c/$name"
  "$bin" synth --quiet --motion "$m/humanoid3d_walk.txt" --fps 30 --view-deg "$view" --distance "$dist" \
    --background "$bg" --seed "$seed" ${extra:+"$extra"} --out "$d" >/dev/null
  python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
d["frames"] = d["frames"][:1]
json.dump(d, open(sys.argv[2], "w"))' "$d/keypoints.json" "$d/first.json"
  row() {
    local cam=$1 label=$2 run=$3
    shift 3
    local at=()
    [[ $cam == given ]] && at=(--camera "$d/truth.json")
    local s e rel=() px=()
    for s in 1 2 3 4; do
      "$bin" track --quiet --frames "$d/frames" --keypoints "$d/first.json" "${at[@]}" --no-depth-hints \
        --backend cpu --seed "$s" "$@" --out "$d/$cam-$run-$s" >/dev/null 2>"$d/$cam-$run-$s.err"
      e=$("$bin" eval --quiet --truth "$d/truth.json" --poses "$d/$cam-$run-$s/poses.json")
      rel+=("$(get "$e" rel_mpjpe_mm)")
      px+=("$(get "$e" err2d_px)")
    done
    printf '| %s | %s | %s | %s (%s) | %s |\n' "$name" "$cam" "$label" \
      "$(printf '%s\n' "${rel[@]}" | awk '{s+=$1} END{printf "%.1f", s/NR}')" "$(IFS=,; echo "${rel[*]}" | sed 's/,/, /g')" \
      "$(printf '%s\n' "${px[@]}" | awk '{s+=$1} END{printf "%.1f", s/NR}')"
  }
  row given "walking" walking --prior walking
  row given "smooth" smooth --prior smooth
  row given "textural" textural --prior textural
  row given "walking, --start-boost 2 over the first second" walking-boost --prior walking --start-boost 2 --start-frames 30
  row given "walking, --place-spread 0 (the root's place not spread)" walking-nospread --prior walking --place-spread 0
  row none "walking" walking --prior walking
  row none "smooth" smooth --prior smooth
  row none "walking, --start-boost 2 over the first second" walking-boost --prior walking --start-boost 2 --start-frames 30
  row none "walking, --place-spread 0 (the root's place not spread)" walking-nospread --prior walking --place-spread 0
done
