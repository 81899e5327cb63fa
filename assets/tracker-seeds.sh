#!/usr/bin/env bash
# How much of the suite's tracked figure is the tracker's own random draws:
# each of the suite's twelve sequences at the three seeds of its renders'
# noise (seed 1: cache/suite/, from assets/suite.sh; seeds 2 and 3:
# cache/seeds/suite-s2-frames/ and -s3-frames/, from assets/suite-seeds.sh:
# run both first) tracked from its own noisy keypoints as suite.sh tracks
# it (the default cues, 2000 particles, CPU path) with the particle
# filter seeded 1, 2 and 3 (`track --seed`). Root-aligned MPJPE (mm): each
# of the nine runs' mean over the twelve and its worst sequence, then the
# mean over the nine, the spread of the nine means, and how many are over
# issue 16's 60 mm. About 14 minutes on 2 cores.
#   usage: bash assets/tracker-seeds.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
renders() { if [[ $1 == 1 ]]; then echo "$root/cache/suite"; else echo "$root/cache/seeds/suite-s$1-frames"; fi; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
while read -r name clip _; do
  parts="$root/cache/suite/parts-$clip.json"
  for k in 1 2 3; do
    d="$(renders "$k")/$name"
    [[ -d $d/frames && -f $parts ]] ||
      { echo "tracker-seeds.sh: no $d/frames or $parts: run bash assets/suite.sh and bash assets/suite-seeds.sh first" >&2; exit 1; }
    for s in 1 2 3; do
      "$bin" track --quiet --frames "$d/frames" --keypoints "$d/keypoints.json" --camera "$d/truth.json" \
        --pose-parts "$parts" --backend cpu --seed "$s" --out "$work/track" >/dev/null
      e=$("$bin" eval --quiet --truth "$d/truth.json" --poses "$work/track/poses.json")
      echo "$k $s $name $(get "$e" rel_mpjpe_mm)" >>"$work/results"
    done
  done
done < <(sed -n '/^sequences=(/,/^)/p' "$root/assets/suite.sh" | sed '1d;$d' | sed 's/^ *"//; s/"$//')
echo "| renders' noise seed | tracker seed 1: mean / worst mm | tracker seed 2: mean / worst mm | tracker seed 3: mean / worst mm |"
echo "| --- | ---: | ---: | ---: |"
awk '{ key = $1 " " $2; s[key] += $4; n[key]++; if ($4 > w[key]) w[key] = $4 }
  END {
    for (k = 1; k <= 3; k++) {
      row = "| " k
      for (t = 1; t <= 3; t++) { key = k " " t; row = row sprintf(" | %.1f / %.1f", s[key] / n[key], w[key]) }
      print row " |"
    }
    lo = 1e9; hi = 0; over = 0; all = 0
    for (key in s) { m = s[key] / n[key]; all += m; if (m < lo) lo = m; if (m > hi) hi = m; if (m > 60.0) over++ }
    printf "\nOver the nine runs: mean %.1f mm, the runs %.1f to %.1f, %d of 9 over 60 mm.\n", all / 9, lo, hi, over
  }' "$work/results"
