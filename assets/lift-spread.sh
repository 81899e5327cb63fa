#!/usr/bin/env bash
# How far the lifting's figures on the real footage move when the
# keypoints do not (in effect): the Pose2Sim cameras 1 and 2's OpenPose
# keypoints moved by a uniform ±0.001 px (the size of a keypoint file's
# rounding) and by ±0.5 px (less than a detector's own jitter), five draws
# each, every one lifted as the README's lifting figure is (`sillywalk
# lift`, the calibration, own body, 60 fps, all 100 frames) and measured
# (PA-MPJPE mm against the imported triangulation): the unmoved figure,
# then the draws' mean, least and most. Then the same for the suite's
# twelve renders (their noisy keypoints.json moved by ±0.001 px, lifted as
# assets/suite.sh lifts them, root-aligned MPJPE), the suite's mean per
# draw, where assets/suite.sh has left them in cache/suite/. Needs python3
# (the standard library) for the moving. About 6 minutes on 2 cores.
#   usage: bash assets/lift-spread.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
r="$root/assets/real/pose2sim"
c="$root/cache/lift-spread"
mkdir -p "$c"
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
lift_pa() { # keypoints camera → PA-MPJPE mm
  "$bin" lift --quiet --keypoints "$1" --calib "$r/calibration/Calib.toml" --cam "cam_$2" --fps 60 \
    --out "$c/lift.json" >/dev/null
  get "$("$bin" eval --quiet --truth "$c/truth$2.json" --poses "$c/lift.json")" pa_mpjpe_mm
}
# move SRC DST AMP DRAW: every seen keypoint of an OpenPose folder or of a
# joints2d.json moved by a uniform ±AMP px (the draw's own random numbers).
move() {
  python3 - "$@" <<'PY'
import glob, json, os, random, sys
src, dst, amp, draw = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
random.seed(draw)
shift = lambda: random.uniform(-amp, amp)
if os.path.isdir(src):
    for f in sorted(glob.glob(os.path.join(src, "*.json"))):
        frame = json.load(open(f))
        for person in frame["people"]:
            k = person["pose_keypoints_2d"]
            for i in range(0, len(k), 3):
                if k[i + 2] > 0:
                    k[i] += shift()
                    k[i + 1] += shift()
        json.dump(frame, open(os.path.join(dst, os.path.basename(f)), "w"))
else:
    seq = json.load(open(src))
    for frame in seq["frames"]:
        for pts, conf in ((frame["joints2d_px"], frame["confidence"]), (frame.get("face_feet_px", []), frame.get("face_feet_confidence", []))):
            for p, c in zip(pts, conf):
                if c > 0:
                    p[0] += shift()
                    p[1] += shift()
    json.dump(seq, open(dst, "w"))
PY
}
echo "| camera | keypoints | PA-MPJPE mm | over 5 draws: mean | least | most |"
echo "| --- | --- | ---: | ---: | ---: | ---: |"
for cam in 01 02; do
  "$bin" import pose2sim --quiet --calib "$r/calibration/Calib.toml" --cam "cam_$cam" --trc "$r/Balancing_for_IK.trc" \
    --video "$r/videos/cam$cam.mp4" --out "$c/truth$cam.json" >/dev/null
  echo "| cam $cam | as found | $(lift_pa "$r/pose/cam$cam" "$cam") | – | – | – |"
  for amp in 0.001 0.5; do
    acc=""
    for draw in 1 2 3 4 5; do
      rm -rf "$c/moved" && mkdir -p "$c/moved"
      move "$r/pose/cam$cam" "$c/moved" "$amp" "$draw"
      acc+="$(lift_pa "$c/moved" "$cam")"$'\n'
    done
    awk -v cam="$cam" -v amp="$amp" 'NF==1 { s+=$1; n++; if (n==1 || $1<lo) lo=$1; if (n==1 || $1>hi) hi=$1 }
      END { printf "| cam %s | moved ±%s px | – | %.1f | %.1f | %.1f |\n", cam, amp, s/n, lo, hi }' <<<"$acc"
  done
done
[[ -d $root/cache/suite ]] || { echo; echo "(no cache/suite: run bash assets/suite.sh for the suite's rows)"; exit 0; }
# The suite's sequences and their clips, as suite.sh defines them (read as suite-seeds.sh reads them).
names=() clips=()
while read -r name clip _; do names+=("$name") clips+=("$clip"); done < <(
  sed -n '/^sequences=(/,/^)/p' "$root/assets/suite.sh" | sed '1d;$d' | sed 's/^ *"//; s/"$//')
echo
echo "| the suite, lifted from its keypoints | mean root-aligned mm | worst sequence |"
echo "| --- | ---: | ---: |"
for draw in 0 1 2 3 4 5; do
  acc=""
  for i in "${!names[@]}"; do
    d="$root/cache/suite/${names[$i]}"
    k="$d/keypoints.json"
    if [[ $draw -gt 0 ]]; then move "$k" "$c/keypoints.json" 0.001 "$draw"; k="$c/keypoints.json"; fi
    "$bin" lift --quiet --keypoints "$k" --camera "$d/truth.json" --fps 30 \
      --pose-parts "$root/cache/suite/parts-${clips[$i]}.json" --out "$c/lift.json" >/dev/null
    acc+="$(get "$("$bin" eval --quiet --truth "$d/truth.json" --poses "$c/lift.json")" rel_mpjpe_mm)"$'\n'
  done
  what="as rendered"
  [[ $draw -gt 0 ]] && what="moved ±0.001 px, draw $draw"
  awk -v w="$what" 'NF==1 { s+=$1; n++; if ($1>hi) hi=$1 } END { printf "| %s | %.1f | %.1f |\n", w, s/n, hi }' <<<"$acc"
done
