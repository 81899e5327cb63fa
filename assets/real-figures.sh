#!/usr/bin/env bash
# Measures the README's figures on the bundled real footage (the Pose2Sim
# demo, cameras 1 and 2, every second frame at half size, 50 frames): the
# baselines (a flat skeleton of the OpenPose keypoints, MediaPipe's 3D world
# landmarks), the keypoints lifted (sillywalk lift: orthographic, on rays,
# and the sequence fitted in the calibrated camera) and sillywalk's tracks
# from the keypoints (the defaults: every cue, keypoint proposals, the own
# body), every prior, with and without the likelihood, PA-MPJPE against the
# imported triangulation. Mean over seeds 1–3 (and the worst seed), CPU
# path. Writes Markdown to stdout (about 7 minutes on 2 cores).
#   usage: bash assets/real-figures.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
r="$root/assets/real/pose2sim"
c="$root/cache/real-figures"
mkdir -p "$c"
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
echo "| camera | estimate | PA-MPJPE mm (mean over seeds 1–3) | worst seed | root-aligned mm | 2D px |"
echo "| --- | --- | ---: | ---: | ---: | ---: |"
for cam in 01 02; do
  calib=(--calib "$r/calibration/Calib.toml" --cam "cam_$cam")
  "$bin" import pose2sim --quiet "${calib[@]}" --trc "$r/Balancing_for_IK.trc" --video "$r/videos/cam$cam.mp4" \
    --scale 0.5 --out "$c/truth$cam.json" >/dev/null
  "$bin" import pose2sim --quiet "${calib[@]}" --trc "$r/Balancing_for_IK.trc" --video "$r/videos/cam$cam.mp4" \
    --out "$c/truth${cam}_full.json" >/dev/null
  b=$("$bin" baseline --quiet --truth "$c/truth${cam}_full.json" --keypoints "$r/pose/cam$cam" "${calib[@]}" \
    --mediapipe "$r/mediapipe/cam$cam.json" --every 2)
  echo "| cam $cam | flat skeleton (the keypoints, no depth; $(get "$b" flat_frames) frames) | $(get "$b" flat_pa_mpjpe_mm) | – | – | – |"
  echo "| cam $cam | MediaPipe BlazePose 3D world landmarks | $(get "$b" mediapipe_pa_mpjpe_mm) | – | – | – |"
  "$bin" lift --quiet --keypoints "$r/pose/cam$cam" "${calib[@]}" --fps 60 --method lao --out "$c/lift.json" >/dev/null
  e=$("$bin" eval --quiet --truth "$c/truth${cam}_full.json" --poses "$c/lift.json")
  echo "| cam $cam | sillywalk lift --method lao (the keypoints lifted, scaled orthographic; all 100 frames) | $(get "$e" pa_mpjpe_mm) | – | – | – |"
  "$bin" lift --quiet --keypoints "$r/pose/cam$cam" "${calib[@]}" --fps 60 --method rays --out "$c/lift.json" >/dev/null
  e=$("$bin" eval --quiet --truth "$c/truth${cam}_full.json" --poses "$c/lift.json")
  echo "| cam $cam | sillywalk lift --method rays (each joint on its ray in the calibrated camera; all 100 frames) | $(get "$e" pa_mpjpe_mm) | – | – | – |"
  for body in own generic; do
    g=()
    [ "$body" = generic ] && g=(--generic-body)
    "$bin" lift --quiet --keypoints "$r/pose/cam$cam" "${calib[@]}" --fps 60 "${g[@]}" --out "$c/lift.json" >/dev/null
    e=$("$bin" eval --quiet --truth "$c/truth${cam}_full.json" --poses "$c/lift.json")
    echo "| cam $cam | sillywalk lift (the default with a calibration: the sequence fitted in the camera, $body body; all 100 frames) | $(get "$e" pa_mpjpe_mm) | – | – | – |"
  done
  for prior in smooth walking textural; do
    for lk in "" "--no-likelihood"; do
      acc=""
      for seed in 1 2 3; do
        "$bin" track --quiet --video "$r/videos/cam$cam.mp4" "${calib[@]}" --keypoints "$r/pose/cam$cam" \
          --every 2 --scale 0.5 --prior "$prior" $lk --backend cpu --seed "$seed" --out "$c/out" >/dev/null
        e=$("$bin" eval --quiet --truth "$c/truth$cam.json" --poses "$c/out/poses.json")
        acc+="$(get "$e" pa_mpjpe_mm) $(get "$e" rel_mpjpe_mm) $(get "$e" err2d_px)"$'\n'
      done
      name="sillywalk track, $prior prior${lk:+, no likelihood (the keypoint proposals and the prior)}"
      awk -v cam="$cam" -v name="$name" 'NF==3 { p+=$1; r+=$2; d+=$3; n++; if ($1>w) w=$1 }
        END { printf "| cam %s | %s | %.1f | %.1f | %.1f | %.1f |\n", cam, name, p/n, w, r/n, d/n }' <<<"$acc"
    done
  done
done
