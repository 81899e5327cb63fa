#!/usr/bin/env bash
# Measures the keypoint term on the bundled real footage (Pose2Sim cameras 1
# and 2, every second frame at half size, 2000 particles, CPU path): the
# keypoints alone, and with the image cues at weights 1–30, with the
# generic body and with the subject's own (--own-body), PA-MPJPE and
# root-aligned MPJPE against the imported triangulation, mean over seeds 1–3
# and the worst seed, the depth-sign flips and the frames per second
# (540×960 frames, all cues, 2000 particles). The weight is chosen on one camera and read on the
# other (README, "Real footage"). About 8 minutes on 2 cores.
#   usage: bash assets/keypoint-figures.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
r="$root/assets/real/pose2sim"
c="$root/cache/keypoint-figures"
mkdir -p "$c"
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
echo "| camera | cues | keypoint weight | body | PA-MPJPE mm (mean, seeds 1–3) | worst seed | root-aligned mm | sign flips | frames/s |"
echo "| --- | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: |"
for cam in 01 02; do
  calib=(--calib "$r/calibration/Calib.toml" --cam "cam_$cam")
  "$bin" import pose2sim --quiet "${calib[@]}" --trc "$r/Balancing_for_IK.trc" --video "$r/videos/cam$cam.mp4" \
    --scale 0.5 --out "$c/truth$cam.json" >/dev/null
  for setting in "keypoints 1 generic" "all 1 generic" "all 3 generic" "all 10 generic" "all 30 generic" \
    "keypoints 1 own" "all 30 own"; do
    read -r cues w body <<<"$setting"
    own=()
    [ "$body" = own ] && own=(--own-body)
    acc=""
    for seed in 1 2 3; do
      t=$("$bin" track --quiet --video "$r/videos/cam$cam.mp4" "${calib[@]}" --keypoints "$r/pose/cam$cam" \
        --every 2 --scale 0.5 --cues "$cues" --keypoint-weight "$w" "${own[@]}" --backend cpu --seed "$seed" --out "$c/out")
      e=$("$bin" eval --quiet --truth "$c/truth$cam.json" --poses "$c/out/poses.json")
      acc+="$(get "$e" pa_mpjpe_mm) $(get "$e" rel_mpjpe_mm) $(get "$t" sign_flips) $(get "$t" frames_per_s)"$'\n'
    done
    awk -v cam="$cam" -v cues="$cues" -v w="$w" -v body="$body" 'NF==4 { p+=$1; r+=$2; f+=$3; s+=$4; n++; if ($1>x) x=$1 }
      END { printf "| cam %s | %s | %s | %s | %.1f | %.1f | %.1f | %.1f | %.1f |\n", cam, cues, w, body, p/n, x, r/n, f/n, s/n }' <<<"$acc"
  done
done
