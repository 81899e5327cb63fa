#!/usr/bin/env bash
# Without a calibration's extrinsics: the camera placed from the keypoints
# (`track` and `lift` do it wherever the camera's place in the world is
# unknown) against the calibrated camera and against the camera left at
# the origin (no ground, the generic body: what they did before). On the
# bundled real footage (Pose2Sim cameras 1 and 2, the OpenPose keypoints,
# every second frame at half size, 2000 particles, the default cues, each
# limb's depth signs weighed by the built-in detector's 3D, CPU path):
# with the full calibration, with its intrinsics alone, with no
# calibration at all (the focal length assumed, 1.25 × the width), and
# with neither a calibration nor keypoints (the bare video);
# PA-MPJPE against the imported triangulation (the mean of seeds 1–3 and
# the worst), and the lifting's. Then the suite's 12 rendered sequences
# (from `assets/suite.sh`'s renders in cache/suite/) and the tuning set's
# 15 (`assets/tuning-set.sh`'s in cache/tuning/: run both first) lifted
# with their cameras' intrinsics alone, placed and not. About 9 minutes
# on 2 cores. Needs python3 (to write the intrinsics' JSON).
#   usage: bash assets/camera-figures.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
r="$root/assets/real/pose2sim"
c="$root/cache/camera-figures"
s="$root/cache/suite"
mkdir -p "$c"
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
names=(walk-front walk-side dance-30 dance-60 jump-15 jump-75 kick-45 kick-90 punch-0 punch-60 spin-30 spin-80)
for n in "${names[@]}"; do
  [[ -f $s/$n/truth.json && -f $s/$n/keypoints.json ]] || { echo "camera-figures.sh: no $s/$n: run bash assets/suite.sh first" >&2; exit 1; }
done
tu="$root/cache/tuning"
for n in $(seq 1 15); do
  [[ -f $tu/t$n/truth.json && -f $tu/parts-t$n.json ]] || { echo "camera-figures.sh: no $tu/t$n: run bash assets/tuning-set.sh first" >&2; exit 1; }
done
# A camera's intrinsics alone, as sillywalk's calibration JSON: from the
# Pose2Sim TOML's camera (python3's tomllib), or from a truth.json's first camera.
intrinsics() {
  python3 - "$@" <<'PY'
import json, sys
src, out = sys.argv[1], sys.argv[-1]
if src.endswith(".toml"):
    import tomllib
    c = tomllib.load(open(src, "rb"))[sys.argv[2]]
    k, (w, h) = c["matrix"], c["size"]
    j = {"fx": k[0][0], "fy": k[1][1], "cx": k[0][2], "cy": k[1][2], "width": int(w), "height": int(h)}
else:
    c = json.load(open(src))["camera"]
    j = {x: c[x] for x in ("fx", "fy", "cx", "cy", "width", "height")}
json.dump(j, open(out, "w"))
PY
}
echo "| camera | calibration given | the camera's place | placed: height m / tilt ° (the calibration's) | track: PA-MPJPE mm (mean, seeds 1–3) | worst seed | lift: PA-MPJPE mm |"
echo "| --- | --- | --- | ---: | ---: | ---: | ---: |"
for cam in 01 02; do
  full=(--calib "$r/calibration/Calib.toml" --cam "cam_$cam")
  "$bin" import pose2sim --quiet "${full[@]}" --trc "$r/Balancing_for_IK.trc" --video "$r/videos/cam$cam.mp4" \
    --scale 0.5 --out "$c/truth$cam.json" >/dev/null
  "$bin" import pose2sim --quiet "${full[@]}" --trc "$r/Balancing_for_IK.trc" --video "$r/videos/cam$cam.mp4" \
    --out "$c/truth${cam}_full.json" >/dev/null
  intrinsics "$r/calibration/Calib.toml" "cam_$cam" "$c/intrinsics$cam.json"
  # The calibration's own height and tilt, for comparison: the camera of the imported truth.
  truth_place=$(python3 -c "
import json, math
c = json.load(open('$c/truth${cam}_full.json'))['camera']
print('%.2f / %.1f' % (c['center'][1], math.degrees(math.asin(-c['rotation'][2][1]))))")
  # The depth hints the default track runs the built-in detector for, once.
  "$bin" detect --quiet --mode image --video "$r/videos/cam$cam.mp4" --out "$c/hints$cam.json" >/dev/null
  for given in full intrinsics none bare; do
    # The OpenPose keypoints and the detector's depth hints; or (bare) the
    # video alone, the built-in detector finding the keypoints as `track`
    # does without --keypoints (video mode, its own 3D the depth hints).
    source=(--keypoints "$r/pose/cam$cam" --depth-hints "$c/hints$cam.json")
    case $given in
      full) calib=("${full[@]}") label="the full calibration" ;;
      intrinsics) calib=(--calib "$c/intrinsics$cam.json") label="its intrinsics alone" ;;
      none) calib=() label="none (the focal length assumed)" ;;
      bare) calib=() source=() label="none, and no keypoints (the bare video: the built-in detector's)" ;;
    esac
    for place in default origin; do
      opts=()
      [ "$place" = origin ] && opts=(--no-ground --generic-body)
      acc="" t=""
      for seed in 1 2 3; do
        t=$("$bin" track --quiet --video "$r/videos/cam$cam.mp4" "${calib[@]}" "${source[@]}" \
          --every 2 --scale 0.5 "${opts[@]}" --backend cpu --seed "$seed" --out "$c/out")
        e=$("$bin" eval --quiet --truth "$c/truth$cam.json" --poses "$c/out/poses.json")
        acc+="$(get "$e" pa_mpjpe_mm)"$'\n'
      done
      where=$(get "$t" camera)
      [ "$place" = origin ] && where="$where, without the ground and the own body (--no-ground --generic-body)"
      placed="–"
      [ "$(get "$t" camera)" = placed ] && placed="$(get "$t" camera_height_m) / $(get "$t" camera_tilt_deg) ($truth_place)"
      lift="–"
      if [ ${#calib[@]} -gt 0 ]; then
        "$bin" lift --quiet --keypoints "$r/pose/cam$cam" "${calib[@]}" --depth-hints "$c/hints$cam.json" --fps 60 \
          "${opts[@]}" --out "$c/lift.json" >/dev/null
        lift=$(get "$("$bin" eval --quiet --truth "$c/truth${cam}_full.json" --poses "$c/lift.json")" pa_mpjpe_mm)
      fi
      awk -v cam="$cam" -v given="$label" -v where="$where" -v placed="$placed" -v lift="$lift" \
        'NF==1 { p+=$1; n++; if ($1>x) x=$1 } END { printf "| cam %s | %s | %s | %s | %.1f | %.1f | %s |\n", cam, given, where, placed, p/n, x, lift }' <<<"$acc"
    done
  done
done
# Rendered sequences lifted with their cameras' intrinsics alone, placed
# and not: NAME DIR PARTS-FILE per line on stdin.
lifted() {
  echo
  echo "| $1 | lifted, placed: PA-MPJPE mm | placed: height m / tilt ° (the camera's) | lifted at the origin (no ground, the generic body): PA-MPJPE mm |"
  echo "| --- | ---: | ---: | ---: |"
  local acc="" n d parts place row o opts
  while read -r n d parts; do
    intrinsics "$d/truth.json" "$c/intrinsics-$n.json"
    place=$(python3 -c "
import json, math
c = json.load(open('$d/truth.json'))['camera']
print('%.2f / %.1f' % (c['center'][1], math.degrees(math.asin(-c['rotation'][2][1]))))" </dev/null)
    row=()
    for opts in "" "--no-ground --generic-body"; do
      # shellcheck disable=SC2086
      o=$("$bin" lift --quiet --keypoints "$d/keypoints.json" --calib "$c/intrinsics-$n.json" --fps 30 \
        --pose-parts "$parts" $opts --out "$c/lift.json" </dev/null)
      row+=("$(get "$("$bin" eval --quiet --truth "$d/truth.json" --poses "$c/lift.json" </dev/null)" pa_mpjpe_mm)")
      [ -z "$opts" ] && row+=("$(get "$o" camera_height_m) / $(get "$o" camera_tilt_deg) ($place)")
    done
    echo "| $n | ${row[0]} | ${row[1]} | ${row[2]} |"
    acc+="${row[0]} ${row[2]}"$'\n'
  done
  awk 'NF==2 { a+=$1; b+=$2; n++; if ($1>xa) xa=$1; if ($2>xb) xb=$2; if ($1<$2) w++ }
    END { printf "| **mean** (placed nearer on %d of %d) | %.1f | | %.1f |\n| **worst** | %.1f | | %.1f |\n", w, n, a/n, b/n, xa, xb }' <<<"$acc"
}
declare -A clip=([walk-front]=walk [walk-side]=walk [dance-30]=dance_a [dance-60]=dance_a [jump-15]=jump [jump-75]=jump
  [kick-45]=kick [kick-90]=kick [punch-0]=punch [punch-60]=punch [spin-30]=spin [spin-80]=spin)
for n in "${names[@]}"; do echo "$n $s/$n $s/parts-humanoid3d_${clip[$n]}.json"; done | lifted "suite sequence"
# The tuning set (assets/tuning-set.sh: the walker's walks and turns, the run, the CMU clip).
for n in $(seq 1 15); do echo "t$n $tu/t$n $tu/parts-t$n.json"; done | lifted "tuning-set sequence"
