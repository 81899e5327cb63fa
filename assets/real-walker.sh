#!/usr/bin/env bash
# A real walker seen from the side (issue 16, item 5): the walking prior
# against the smooth and textural priors on real footage, started from the
# first frame's keypoints and then left to the image alone.
#
# The footage: OpenCV's sample video vtest.avi (768×576, 10 frames/s, an
# outdoor scene from a raised camera, several people), as Debian ships it
# in its opencv-doc package (Apache-2.0 AND BSD-3-Clause by Debian's
# copyright file; the scene appears to be from the PETS 2009 benchmark). It
# is fetched into the git-ignored cache/ and never committed. The walker:
# the man in the red and black jacket who walks to the right across the
# lawn in profile, video frames 580–619 (4 s), cropped to the 480×360
# around his path (at full frame he is too small for the built-in
# detector, which then finds him in 6 frames of 44).
#
# Steps: the built-in detector on the clip (`detect --person-at`, every
# frame: the reference, since the footage has no 3D truth); a keypoint file
# with its first frame only; `track` with each prior from it (no
# calibration: the default camera; 2000 particles, the image cues after
# the first frame), seeds 1–3; `eval --keypoints` of each track against
# the detector's keypoints of every frame (mean 2D distance, pixels). The
# walking prior once more with the bundled priors file itself, learned at
# 30 frames/s, as `track` used it before it learned the priors at the
# video's rate. Needs apt-get (Debian) for the download, ffmpeg and
# python3. About 2 minutes on 2 cores.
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
clip="$c/walker.mkv"
ffmpeg -v error -y -i "$v" -vf "select='between(n\,580\,619)',setpts=N/10/TB,crop=480:360:140:170" -r 10 \
  -c:v ffv1 "$clip"
"$bin" detect --quiet --video "$clip" --person-at 115,230 --out "$c/keypoints.json" >"$c/detect.txt"
python3 - "$c/keypoints.json" "$c/first.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
d["frames"] = [f if i == 0 else None for i, f in enumerate(d["frames"])]
json.dump(d, open(sys.argv[2], "w"))
EOF
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
echo "detector: $(get "$(cat "$c/detect.txt")" found) of $(get "$(cat "$c/detect.txt")" frames) frames found"
echo
echo "| prior (from the first frame's keypoints, then the image alone) | 2D px from the detector's keypoints: mean (seeds 1, 2, 3) | first third | last third | worst frame |"
echo "| --- | ---: | ---: | ---: | ---: |"
row() {
  local label=$1 name=$2
  shift 2
  local s e all=() first=0 last=0 worst=0
  for s in 1 2 3; do
    "$bin" track --quiet --video "$clip" --keypoints "$c/first.json" --backend cpu --seed "$s" "$@" \
      --out "$c/$name-$s" >/dev/null 2>"$c/$name-$s.err"
    e=$("$bin" eval --quiet --poses "$c/$name-$s/poses.json" --keypoints "$c/keypoints.json")
    all+=("$(get "$e" err2d_px)")
    first=$(awk -v a="$first" -v b="$(get "$e" first_third_px)" 'BEGIN{print a+b/3}')
    last=$(awk -v a="$last" -v b="$(get "$e" last_third_px)" 'BEGIN{print a+b/3}')
    worst=$(awk -v a="$worst" -v b="$(get "$e" worst_px)" 'BEGIN{print (b>a)?b:a}')
  done
  mean=$(printf '%s\n' "${all[@]}" | awk '{s+=$1} END{printf "%.1f", s/NR}')
  printf '| %s | %s (%s) | %.1f | %.1f | %.1f |\n' "$label" "$mean" "$(IFS=,; echo "${all[*]}" | sed 's/,/, /g')" \
    "$first" "$last" "$worst"
}
row "walking" walking --prior walking
row "smooth" smooth --prior smooth
row "textural" textural --prior textural
row "walking, the bundled priors as learned (30 frames/s)" walking30 --prior walking \
  --prior-model "$root/assets/models/motion_priors.json"
