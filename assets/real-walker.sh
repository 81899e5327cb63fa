#!/usr/bin/env bash
# A real walker seen from the side (issue 16, item 5): the walking prior
# against the smooth and textural priors on real footage, started from the
# first frame's keypoints and then left to the image alone.
#
# The footage: OpenCV's sample video vtest.avi (768×576, 10 frames/s, an
# outdoor scene from a raised camera, several people), as Debian ships it
# in its opencv-doc package (Apache-2.0 AND BSD-3-Clause by Debian's
# copyright file; the scene appears to be from the PETS 2009 benchmark). It
# is fetched into the git-ignored cache/ and never committed. Five walkers
# (below): the man who walks to the right across the lawn in profile, on
# whom the walking prior's faults were found and mended, and the woman who
# walks away across it, measured after (not looked at while mending; since
# then both have been looked at: the walker's sideways persistence where
# the camera is not placed was chosen on the two); then two men on the
# path, added on 2026-12-24 and held out from every choice kept: one who turns
# round and walks away to the left, one who walks left across the path in
# profile past the lamp post among other people; then, on 2026-12-24 (later),
# a fifth who comes towards the camera, on whom the walker was found to
# stay level in the camera's axes where the ground it walks on slopes in
# them (the walker's ground slope was built for it); then, on 2026-12-25,
# two more men on the path, held out and measured before any change: one
# who walks away to the left up it (past the lamp post, which hides him
# from the detector for four frames), one who walks right down it (each
# clip starts where the detector first finds him among the people near
# the lamp post); then, later that day, a woman who walks left across the
# path in profile (from just past the lamp post, before which the
# detector misses her), held out and measured before any change. Each is cropped to the
# 480×360 around the path, the woman to 320×240: before the built-in
# detector came to look about the --person-at pixel, at full frame the man
# was too small for it (found in none of his 40 frames) and the woman in
# red at 480×360 was found in 0 to 43 of her 51 by the crop; since, each
# is found at full frame too (assets/detect-about.sh). The crops are kept
# because the figures were measured on them.
#
# Steps: the built-in detector on the clip (`detect --person-at`, every
# frame: the reference, since the footage has no 3D truth); a keypoint file
# with its first frame only; `track` with each prior from it (no
# calibration: the default camera; 2000 particles, the image cues after
# the first frame), seeds 1–6 (or the seeds in $SEEDS, e.g.
# SEEDS="7 8 9 10 11 12"); `eval --keypoints` of each track against
# the detector's keypoints of every frame (mean 2D distance, pixels). The
# walking prior once more with the bundled priors file itself, learned at
# 30 frames/s, as `track` used it before it learned the priors at the
# video's rate. The walking prior with --start-boost 2 too (its noise
# ×3 at the start, fading over the first second: `assets/walker-start.sh`
# measures the same on rendered walks). The walking prior without the
# spread of its root's place that it runs with by default on the frames
# the image alone steers (--place-spread 0, as it ran before 2026-12-25),
# and the smooth prior with that spread (--place-spread 0.5). WALKERS="leaver
# strider" tracks those walkers only; ROWS="walking smooth" those rows only
# (by their runs' names below); WHOLE=1 each walker at the whole 768×576
# frame instead of the crop (--person-at moved by the crop's offset). Needs apt-get (Debian) for the download, ffmpeg and
# python3. About 12 minutes on 2 cores.
#   usage: bash assets/real-walker.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
c="$root/cache/real-walker"
mkdir -p "$c"
v="$c/vtest.avi"
sha=45cddc9490be69345cbdab64ca583be65987e864ca408038e648db99e10516cf
if [[ ! -s $v ]]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  (cd "$tmp" && apt-get download opencv-doc >/dev/null 2>&1) ||
    { echo "real-walker.sh: could not download Debian's opencv-doc (apt-get download opencv-doc)" >&2; exit 1; }
  dpkg-deb -x "$tmp"/opencv-doc_*.deb "$tmp/x"
  cp "$tmp/x/usr/share/doc/opencv-doc/examples/data/vtest.avi" "$v.tmp"
  mv "$v.tmp" "$v"
fi
echo "$sha  $v" | sha256sum -c --quiet - ||
  { echo "real-walker.sh: $v is not the vtest.avi these figures were measured on" >&2; exit 1; }
seeds=${SEEDS:-1 2 3 4 5 6}
read -r -a seed_list <<<"$seeds"
nseeds=${#seed_list[@]}
seed_label="${seed_list[0]}–${seed_list[nseeds - 1]}"
[[ $nseeds == 1 ]] && seed_label=${seed_list[0]}
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
# name, first and last video frame, crop (w:h:x:y), the subject's pixel in the crop's first frame, who
walkers=(
  "man 580 619 480:360:140:170 115,230 the man in the red and black jacket, walking right across the lawn in profile (4 s)"
  "woman 652 715 480:360:0:150 343,249 the woman in the black coat, walking away to the left across the lawn (6.4 s)"
  "turner 212 259 480:360:288:150 381,200 the man in jeans and a black jacket, turning round on the path and walking away to the left (4.8 s; held out)"
  "passer 262 311 480:360:160:120 372,171 the man in the black coat carrying papers, walking left across the path in profile past the lamp post (5 s; held out)"
  "comer 766 794 480:360:100:150 185,108 the man in the red jacket, coming off the path towards the camera and turning right across the lawn (2.9 s; found after the other four)"
  "leaver 665 699 480:360:250:100 387,238 the man in the blue jacket, walking away to the left up the path (3.5 s; held out, added 2026-12-25)"
  "strider 368 400 480:360:260:100 246,204 the man in the dark jacket and jeans, walking right down the path (3.3 s; held out, added 2026-12-25)"
  "crosser 495 545 320:240:100:110 251,124 the woman in the red jacket, walking left across the path in profile (5.1 s, from just past the lamp post; held out, added 2026-12-25 later; cropped to 320×240, where the detector found her in every frame before it came to look about the pixel given: at 480×360 it then found her in 0 to 43 of them by the crop, see assets/detect-about.sh)"
)
for w in "${walkers[@]}"; do
  read -r name from to crop at what <<<"$w"
  [[ -n ${WALKERS:-} && " $WALKERS " != *" $name "* ]] && continue
  d="$c/$name"
  vf="select='between(n\,$from\,$to)',setpts=N/10/TB"
  if [[ ${WHOLE:-} != 1 ]]; then
    vf="$vf,crop=$crop"
  else
    # The whole 768×576 frame: the pixel moved by the crop's offset.
    d="$c/whole-$name"
    IFS=: read -r _ _ cx cy <<<"$crop"
    IFS=, read -r ax ay <<<"$at"
    at="$((ax + cx)),$((ay + cy))"
  fi
  mkdir -p "$d"
  ffmpeg -nostdin -v error -y -i "$v" -vf "$vf" -r 10 -c:v ffv1 "$d/clip.mkv"
  "$bin" detect --quiet --video "$d/clip.mkv" --person-at "$at" --out "$d/keypoints.json" >"$d/detect.txt"
  python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
d["frames"] = [f if i == 0 else None for i, f in enumerate(d["frames"])]
json.dump(d, open(sys.argv[2], "w"))' "$d/keypoints.json" "$d/first.json"
  det=$(cat "$d/detect.txt")
  if ! python3 -c 'import json, sys; f = json.load(open(sys.argv[1]))["frames"][0]; sys.exit(0 if f and f["landmarks_px"] else 1)' "$d/first.json"; then
    echo "**$name**: the detector did not find the subject in the clip's first frame (found in $(get "$det" found) of $(get "$det" frames)): nothing to start from."
    echo
    continue
  fi
  where=""
  [[ ${WHOLE:-} == 1 ]] && where=" — at the whole 768×576 frame, --person-at $at"
  echo "**$name**$where (video frames $from–$to, $what; the detector found the subject in $(get "$det" found) of $(get "$det" frames) frames):"
  echo
  echo "| prior (from the first frame's keypoints, then the image alone) | 2D px from the detector's keypoints: mean (seeds $seed_label) | first third | last third | worst frame |"
  echo "| --- | ---: | ---: | ---: | ---: |"
  row() {
    local label=$1 run=$2
    shift 2
    [[ -n ${ROWS:-} && " $ROWS " != *" $run "* ]] && return 0
    local s e all=() first=0 last=0 worst=0
    for s in $seeds; do
      "$bin" track --quiet --video "$d/clip.mkv" --keypoints "$d/first.json" --backend cpu --seed "$s" "$@" \
        --out "$d/$run-$s" >/dev/null 2>"$d/$run-$s.err"
      e=$("$bin" eval --quiet --poses "$d/$run-$s/poses.json" --keypoints "$d/keypoints.json")
      all+=("$(get "$e" err2d_px)")
      first=$(awk -v n="$nseeds" -v a="$first" -v b="$(get "$e" first_third_px)" 'BEGIN{print a+b/n}')
      last=$(awk -v n="$nseeds" -v a="$last" -v b="$(get "$e" last_third_px)" 'BEGIN{print a+b/n}')
      worst=$(awk -v a="$worst" -v b="$(get "$e" worst_px)" 'BEGIN{print (b>a)?b:a}')
    done
    mean=$(printf '%s\n' "${all[@]}" | awk '{s+=$1} END{printf "%.1f", s/NR}')
    printf '| %s | %s (%s) | %.1f | %.1f | %.1f |\n' "$label" "$mean" "$(IFS=,; echo "${all[*]}" | sed 's/,/, /g')" \
      "$first" "$last" "$worst"
  }
  row "walking (its root's place spread on the frames the image alone steers, the default)" walking --prior walking
  row "walking, --place-spread 0 (the walking prior before 2026-12-25)" walking-nospread --prior walking \
    --place-spread 0
  row "smooth" smooth --prior smooth
  row "smooth, --place-spread 0.5 (the walking prior's spread)" smooth-spread --prior smooth --place-spread 0.5
  row "textural" textural --prior textural
  row "walking, --start-boost 2 (its noise ×3 at the start, fading over the first second)" walking-boost --prior walking \
    --start-boost 2 --start-frames 10
  row "walking, the bundled priors as learned (30 frames/s)" walking30 --prior walking \
    --prior-model "$root/assets/models/motion_priors.json"
  echo
done
