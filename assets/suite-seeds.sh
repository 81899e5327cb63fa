#!/usr/bin/env bash
# The suite (assets/suite.sh) at three seeds of its renders' noise: seed 1
# the renders suite.sh leaves in cache/suite/ (run it first), seeds 2 and 3
# the same sequences rendered again with the seed + 1000 and + 2000 (as
# assets/face-feet-weight.sh renders their keypoints; here with their
# frames, in cache/seeds/suite-s2-frames/ and -s3-frames/). Each sequence
# lifted and tracked from its own noisy keypoints as suite.sh lifts and
# tracks them (the default cues, 2000 particles, CPU path, seed 1).
# Root-aligned MPJPE (mm) per sequence and seed, each seed's mean and
# worst, and how many frames the tracks weighed the image on (the default
# cues weigh it only where a frame has too few keypoints to fit). About 8
# minutes on 2 cores.
#   usage: bash assets/suite-seeds.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
m="$root/assets/mocap/deepmimic"
[[ -d $root/cache/suite ]] || { echo "suite-seeds.sh: no cache/suite: run bash assets/suite.sh first" >&2; exit 1; }
# The suite's sequences, as suite.sh defines them: "name clip view distance background seed extra".
defs() { sed -n '/^sequences=(/,/^)/p' "$root/assets/suite.sh" | sed '1d;$d' | sed 's/^ *"//; s/"$//'; }
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
dir_of() { if [[ $1 == 1 ]]; then echo "$root/cache/suite"; else echo "$root/cache/seeds/suite-s$1-frames"; fi; }
names=()
while read -r name clip view dist bg seed extra; do
  names+=("$name")
  parts="$root/cache/suite/parts-$clip.json"
  [[ -f $parts ]] || { echo "suite-seeds.sh: no $parts: run bash assets/suite.sh first" >&2; exit 1; }
  for k in 2 3; do
    d="$(dir_of "$k")/$name"
    [[ -d $d/frames ]] && continue
    # shellcheck disable=SC2086
    "$bin" synth --quiet --motion "$m/$clip.txt" --fps 30 --view-deg "$view" --distance "$dist" --background "$bg" \
      --seed $((seed + 1000 * (k - 1))) $extra --out "$d" >/dev/null
  done
done < <(defs)
results=$(mktemp)
trap 'rm -f "$results"' EXIT
while read -r name clip view dist bg seed extra; do
  parts="$root/cache/suite/parts-$clip.json"
  for k in 1 2 3; do
    d="$(dir_of "$k")/$name"
    o="$root/cache/seeds/suite-seeds/s$k-$name"
    mkdir -p "$o"
    "$bin" lift --quiet --keypoints "$d/keypoints.json" --camera "$d/truth.json" --fps 30 --pose-parts "$parts" \
      --out "$o/lift.json" >/dev/null
    el=$("$bin" eval --quiet --truth "$d/truth.json" --poses "$o/lift.json")
    t=$("$bin" track --quiet --frames "$d/frames" --keypoints "$d/keypoints.json" --camera "$d/truth.json" \
      --pose-parts "$parts" --backend cpu --seed 1 --out "$o/track")
    ek=$("$bin" eval --quiet --truth "$d/truth.json" --poses "$o/track/poses.json")
    echo "$name $k $(get "$el" rel_mpjpe_mm) $(get "$ek" rel_mpjpe_mm) $(get "$t" image_frames) $(get "$t" frames)" >>"$results"
  done
done < <(defs)
echo "| sequence | seed 1: lift / track mm | seed 2: lift / track mm | seed 3: lift / track mm |"
echo "| --- | ---: | ---: | ---: |"
for name in "${names[@]}"; do
  awk -v n="$name" '$1==n { c[$2] = $3 " / " $4 } END { printf "| %s | %s | %s | %s |\n", n, c[1], c[2], c[3] }' "$results"
done
awk '{ l[$2]+=$3; t[$2]+=$4; if ($3>lw[$2]) lw[$2]=$3; if ($4>tw[$2]) tw[$2]=$4; n[$2]++; img+=$5; fr+=$6 }
  END {
    printf "| **mean** | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f |\n", l[1]/n[1], t[1]/n[1], l[2]/n[2], t[2]/n[2], l[3]/n[3], t[3]/n[3]
    printf "| **worst** | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f |\n", lw[1], tw[1], lw[2], tw[2], lw[3], tw[3]
    printf "\nMean over the three seeds: lift %.1f mm, track %.1f mm; the image weighed on %d of the tracks %d frames.\n",
      (l[1]+l[2]+l[3])/(n[1]+n[2]+n[3]), (t[1]+t[2]+t[3])/(n[1]+n[2]+n[3]), img, fr
  }' "$results"
