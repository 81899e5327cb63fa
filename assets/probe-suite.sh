#!/usr/bin/env bash
# The likelihood probe on the suite, cue by cue and joint by joint: how
# often the truth outscores a perturbed pose (`sillywalk probe`, the
# suite's settings: 8 frames, seed 1) with each image cue alone, the edges
# and ridges together, every image cue, every image cue with the keypoint
# term beside them (the sequence's own noisy keypoints: the likelihood
# `track --cues all` weighs), and the keypoint term alone (what the
# default cues weigh where a frame has keypoints enough), on each of the
# suite's 12 rendered sequences; then the one-joint pairs (a joint's
# angles moved 10°) joint by joint, summed over the suite; then the same
# three last columns on the real Pose2Sim cameras 1 and 2 (every second
# frame at half size, the imported triangulation as the truth, OpenPose's
# keypoints undistorted through the calibration). Reads the renders
# `assets/suite.sh` leaves in cache/suite/ (run that first; its list of
# sequences is read from it). About 3 minutes on 2 cores.
#   usage: bash assets/probe-suite.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
c="$root/cache/suite"
r="$root/assets/real/pose2sim"
mapfile -t names < <(sed -n '/^sequences=(/,/^)/p' "$root/assets/suite.sh" | sed '1d;$d' | sed 's/^ *"//; s/"$//' | cut -d' ' -f1)
for n in "${names[@]}"; do
  [[ -f $c/$n/truth.json && -f $c/$n/keypoints.json && -d $c/$n/frames ]] ||
    { echo "probe-suite.sh: no $c/$n: run bash assets/suite.sh first" >&2; exit 1; }
done
# Each column: its --cues, and whether the keypoints are scored ("kp").
cols=("edge -" "ridge -" "motion -" "edge,ridge -" "all -" "all kp" "keypoints kp")
ncol=${#cols[@]}
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
echo "| sequence | edges alone | ridges alone | motion alone | edges and ridges | every image cue | every image cue and the keypoints | the keypoints alone |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
acc=""
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
joints="$tmp/joints"
for n in "${names[@]}"; do
  row=()
  for k in "${!cols[@]}"; do
    read -r cue kp <<<"${cols[$k]}"
    extra=()
    [[ $kp == kp ]] && extra=(--keypoints "$c/$n/keypoints.json")
    out=$("$bin" probe --frames "$c/$n/frames" --truth "$c/$n/truth.json" --probe-frames 8 --seed 1 --cues "$cue" "${extra[@]}")
    row+=("$(get "$(grep '^probe:' <<<"$out")" true_wins)")
    # "one joint moved, NAME: the truth wins W of P (U move no joint a pixel)" → column NAME W P U
    sed -n 's/^one joint moved, \(.*\): the truth wins \([0-9]*\) of \([0-9]*\) (\([0-9]*\) move.*$/'"$k"' \1 \2 \3 \4/p' \
      <<<"$out" >>"$joints"
  done
  echo "| $n | $(IFS='|'; sed 's/|/ | /g' <<<"${row[*]}") |"
  acc+="${row[*]}"$'\n'
done
awk -v nc="$ncol" 'NF==nc { for (i=1;i<=nc;i++) { s[i]+=$i; if (n==0 || $i<lo[i]) lo[i]=$i; if ($i<0.95) u[i]++ } n++ }
  END {
    printf "| **mean** |"; for (i=1;i<=nc;i++) printf " %.3f |", s[i]/n; printf "\n"
    printf "| **worst** |"; for (i=1;i<=nc;i++) printf " %.3f |", lo[i]; printf "\n"
    printf "| **under 0.95** |"; for (i=1;i<=nc;i++) printf " %d |", u[i]; printf "\n"
  }' <<<"$acc"
echo
echo "| joint moved 10° (one-joint pairs, the 12 sequences) | pairs | of them moving no joint a pixel | edges alone | ridges alone | motion alone | edges and ridges | every image cue | every image cue and the keypoints | the keypoints alone |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
awk -v nc="$ncol" '{ w[$2" "$1]+=$3; p[$2" "$1]+=$4; u[$2" "$1]+=$5; if (!($2 in seen)) { seen[$2]=1; order[++k]=$2 } }
  END {
    for (j=1;j<=k;j++) {
      all=order[j]" 4"
      printf "| %s | %d | %d |", order[j], p[all], u[all]
      for (c=0;c<nc;c++) { key=order[j]" "c; printf " %.3f |", w[key]/p[key] }
      printf "\n"
    }
  }' "$joints"
echo
echo "| real camera (every second frame, half size) | every image cue | every image cue and the keypoints | the keypoints alone |"
echo "| --- | ---: | ---: | ---: |"
for cam in 01 02; do
  "$bin" import pose2sim --quiet --calib "$r/calibration/Calib.toml" --cam "cam_$cam" --trc "$r/Balancing_for_IK.trc" \
    --video "$r/videos/cam$cam.mp4" --scale 0.5 --out "$tmp/truth$cam.json" >/dev/null
  row=()
  for k in 4 5 6; do
    read -r cue kp <<<"${cols[$k]}"
    extra=()
    [[ $kp == kp ]] && extra=(--keypoints "$r/pose/cam$cam" --calib "$r/calibration/Calib.toml" --cam "cam_$cam")
    out=$("$bin" probe --quiet --video "$r/videos/cam$cam.mp4" --every 2 --scale 0.5 --truth "$tmp/truth$cam.json" \
      --cues "$cue" "${extra[@]}")
    row+=("$(get "$out" true_wins)")
  done
  echo "| cam $cam | ${row[0]} | ${row[1]} | ${row[2]} |"
done
