#!/usr/bin/env bash
# The built-in detector on a subject small in the frame, pointed at with
# `detect --person-at`: the crosser of assets/real-walker.sh (the woman in
# the red jacket walking left across the path, vtest.avi frames 495–545)
# cut from the video at 320×240 (real-walker.sh's crop, the reference
# here), at five 480×360 crops about her and at the whole 768×576 frame.
# For each: the frames the detector finds someone in, and how far the hips
# of what it found lie from the 320×240 detection's (in the video's
# pixels, the greatest over the frames both have): a large distance is
# somebody else. Then the walkers of real-walker.sh at their crops: a
# short hash of each one's detection, to compare between builds (the
# detector looks about the pixel only where the whole frame gives no pose
# near it, so where it found the subject before, its detection is the same
# to the byte); and each at the whole frame, pointed at the same pixel.
# Last, whom it follows among people close together: the man in jeans
# walking away up the path past two others and behind the lamp post's
# sign (frames 505–574), at the whole frame, by detect and by track on
# the bare cut.
# Fetches the video as real-walker.sh does (WALKERS=none), needs ffmpeg
# and python3. About 2 minutes on 2 cores (the track runs a few seconds more).
#   usage: bash assets/detect-about.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
WALKERS=none bash "$root/assets/real-walker.sh" "$bin" >/dev/null
c="$root/cache/real-walker"
v="$c/vtest.avi"
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
# The crosser, as real-walker.sh cuts her: video frames, and her pixel in the video's first frame.
from=495
to=545
at_x=351
at_y=234
hips() {
  python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
dx, dy = float(sys.argv[2]), float(sys.argv[3])
for f in d["frames"]:
    l = f and f["landmarks_px"]
    if l:
        print(0.5 * (l[23][0] + l[24][0]) + dx, 0.5 * (l[23][1] + l[24][1]) + dy)
    else:
        print("-")' "$@"
}
# Cuts video frames FROM–TO at CROP (w:h:x:y, or "full"), runs the detector
# pointed at X,Y (the video's pixels; moved by the crop's offset) and
# writes $d/NAME.json, .txt (its summary) and .hips (in the video's pixels).
detect() { # name from to crop x,y
  local name=$1 crop=$4 x=0 y=0 ax ay vf="select='between(n\,$2\,$3)',setpts=N/10/TB"
  IFS=, read -r ax ay <<<"$5"
  if [[ $crop != full ]]; then
    IFS=: read -r _ _ x y <<<"$crop"
    vf="$vf,crop=$crop"
  fi
  ffmpeg -nostdin -v error -y -i "$v" -vf "$vf" -r 10 -c:v ffv1 "$d/$name.mkv"
  "$bin" detect --quiet --video "$d/$name.mkv" --person-at "$((ax - x)),$((ay - y))" \
    --out "$d/$name.json" >"$d/$name.txt"
  hips "$d/$name.json" "$x" "$y" >"$d/$name.hips"
}
found() { echo "$(get "$d/$1.txt" found) of $(get "$d/$1.txt" frames)"; }
# Two files of hips (one line a frame, "-" where nobody was found): the
# greatest distance over the frames both found someone in, the number of
# those within 20 px (the same person; a figure here is some 25 px across
# the hips), and the number of those frames.
compare() {
  paste -d' ' "$1" "$2" | awk '
    NF == 4 { e = sqrt(($1 - $3) ^ 2 + ($2 - $4) ^ 2); if (e > m) m = e; n++; if (e <= 20) k++ }
    END { if (n) printf "%.1f %d %d\n", m, k, n; else print "– 0 0" }'
}
get() { tr ' ' '\n' <"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
# A short hash of a detection's frames (not its source path, which is a temporary one).
short() {
  python3 -c 'import json, sys; print(json.dumps(json.load(open(sys.argv[1]))["frames"], sort_keys=True))' "$1" |
    sha256sum | cut -c1-12
}
detect ref "$from" "$to" 320:240:100:110 "$at_x,$at_y"
echo "| the crosser cut at | --person-at | found | her: hips within 20 px of the 320×240 detection's, of the frames both found | hips' greatest distance from it (px) | frames' sha-256 |"
echo "| --- | --- | ---: | ---: | ---: | --- |"
for crop in 320:240:100:110 480:360:0:60 480:360:20:50 480:360:100:110 480:360:50:100 480:360:20:0 full; do
  name=${crop//:/-}
  detect "$name" "$from" "$to" "$crop" "$at_x,$at_y"
  read -r far near both <<<"$(compare "$d/ref.hips" "$d/$name.hips")"
  x=0 y=0 label="768:576 (the whole frame)"
  [[ $crop != full ]] && IFS=: read -r _ _ x y <<<"$crop" && label=$crop
  echo "| $label | $((at_x - x)),$((at_y - y)) | $(found "$name") | $near of $both | $far | $(short "$d/$name.json") |"
done
echo
echo "| walker (real-walker.sh's crop) | found | frames' sha-256 | at the whole frame: found | the walker: hips within 20 px of the crop's, of the frames both found |"
echo "| --- | ---: | --- | ---: | ---: |"
# The walkers' lines of real-walker.sh: name, first and last frame, crop, pixel in the crop.
grep -E '^  "[a-z]+ [0-9]+ [0-9]+ [0-9:]+ [0-9]+,[0-9]+ ' "$root/assets/real-walker.sh" | tr -d '"' |
  while read -r name wfrom wto crop at _; do
    IFS=: read -r _ _ x y <<<"$crop"
    IFS=, read -r ax ay <<<"$at"
    detect "w-$name" "$wfrom" "$wto" "$crop" "$((ax + x)),$((ay + y))"
    detect "f-$name" "$wfrom" "$wto" full "$((ax + x)),$((ay + y))"
    read -r _ near both <<<"$(compare "$d/w-$name.hips" "$d/f-$name.hips")"
    echo "| $name | $(found "w-$name") | $(short "$d/w-$name.json") | $(found "f-$name") | $near of $both |"
  done
echo
# The man in jeans who walks away up the path (video frames 505–574) past
# the two men walking down it near him, then behind the lamp post's sign:
# at the whole frame, pointed at his hips in the first frame. Where the
# detector followed: how many frames it found someone in, the greatest
# jump of the hips between two frames found (px per frame between them:
# a walker here moves some 5 px a frame, a jump to someone else 100 or
# more), and the hips in the last frame found against his in frame 574,
# marked by eye (334,182).
# A row of the table below from a file of hips: LABEL FILE FIRST (the video frame of its first line).
jeans_row() {
  python3 -c '
import sys
hips = [None if l.strip() == "-" else tuple(map(float, l.split())) for l in open(sys.argv[2])]
seen = [(k, h) for k, h in enumerate(hips) if h]
jump = max((((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2) ** 0.5 / (k - j) for (j, a), (k, b) in zip(seen, seen[1:])), default=0)
k, last = seen[-1] if seen else (None, None)
at = "–" if last is None else "%d,%d (frame %d), %.1f px from his" % (last[0], last[1], int(sys.argv[3]) + k, ((last[0] - 334) ** 2 + (last[1] - 182) ** 2) ** 0.5)
print("| %s | %d of %d | %.1f | %s |" % (sys.argv[1], len(seen), len(hips), jump, at))
' "$@"
}
detect jeans 505 574 full 570,290
echo "| subject | found | the hips' greatest jump between frames found (px a frame) | the hips in the last frame found |"
echo "| --- | ---: | ---: | --- |"
jeans_row "detect, frames 505–574, at 570,290" "$d/jeans.hips" 505
# track on the bare cut (its built-in detector, 500 particles): from its
# first frame, from the frame its error names, and from frame 510 pointed
# a little off (where the detector has nobody at the pixel).
for run in "0 570,290" "4 570,290" "5 550,270"; do
  read -r start at <<<"$run"
  if "$bin" track --quiet --video "$d/jeans.mkv" --start "$start" --person-at "$at" --particles 500 --backend cpu \
    --out "$d/jeans-track" >"$d/jeans-track.txt" 2>&1; then
    hips "$d/jeans-track/detections.json" 0 0 >"$d/jeans-track.hips"
    jeans_row "track --start $start (frame $((505 + start))) --person-at $at" "$d/jeans-track.hips" $((505 + start))
  else
    echo "| track --start $start (frame $((505 + start))) --person-at $at | $(tr '|' '/' <"$d/jeans-track.txt" | tail -n 1) | | |"
  fi
done
