#!/usr/bin/env bash
# The likelihood probe on the suite, cue by cue and joint by joint: how
# often the truth outscores a perturbed pose (`sillywalk probe`, the
# suite's settings: 8 frames, seed 1) with each image cue alone, the edges
# and ridges together, and every cue, on each of the suite's 12 rendered
# sequences; then the one-joint pairs (a joint's angles moved 10°) joint
# by joint, summed over the suite. Reads the renders `assets/suite.sh`
# leaves in cache/suite/ (run that first). About 2 minutes on 2 cores.
#   usage: bash assets/probe-suite.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
c="$root/cache/suite"
names=(walk-front walk-side dance-30 dance-60 jump-15 jump-75 kick-45 kick-90 punch-0 punch-60 spin-30 spin-80)
for n in "${names[@]}"; do
  [[ -f $c/$n/truth.json && -d $c/$n/frames ]] || { echo "probe-suite.sh: no $c/$n: run bash assets/suite.sh first" >&2; exit 1; }
done
cues=(edge ridge motion edge,ridge all)
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
echo "| sequence | edges alone | ridges alone | motion alone | edges and ridges | every cue |"
echo "| --- | ---: | ---: | ---: | ---: | ---: |"
acc=""
joints=$(mktemp)
trap 'rm -f "$joints"' EXIT
for n in "${names[@]}"; do
  row=()
  for cue in "${cues[@]}"; do
    out=$("$bin" probe --frames "$c/$n/frames" --truth "$c/$n/truth.json" --probe-frames 8 --seed 1 --cues "$cue")
    row+=("$(get "$(grep '^probe:' <<<"$out")" true_wins)")
    # "one joint moved, NAME: the truth wins W of P (U move no joint a pixel)" → cue NAME W P U
    sed -n 's/^one joint moved, \(.*\): the truth wins \([0-9]*\) of \([0-9]*\) (\([0-9]*\) move.*$/'"$cue"' \1 \2 \3 \4/p' \
      <<<"$out" >>"$joints"
  done
  echo "| $n | ${row[0]} | ${row[1]} | ${row[2]} | ${row[3]} | ${row[4]} |"
  acc+="${row[*]}"$'\n'
done
awk 'NF==5 { for (i=1;i<=5;i++) { s[i]+=$i; if (n==0 || $i<lo[i]) lo[i]=$i; if ($i<0.95) u[i]++ } n++ }
  END {
    printf "| **mean** | %.3f | %.3f | %.3f | %.3f | %.3f |\n", s[1]/n, s[2]/n, s[3]/n, s[4]/n, s[5]/n
    printf "| **worst** | %.3f | %.3f | %.3f | %.3f | %.3f |\n", lo[1], lo[2], lo[3], lo[4], lo[5]
    printf "| **under 0.95** | %d | %d | %d | %d | %d |\n", u[1], u[2], u[3], u[4], u[5]
  }' <<<"$acc"
echo
echo "| joint moved 10° (one-joint pairs, the 12 sequences) | pairs | of them moving no joint a pixel | edges alone | ridges alone | motion alone | edges and ridges | every cue |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
awk '{ w[$2" "$1]+=$3; p[$2" "$1]+=$4; u[$2" "$1]+=$5; if (!($2 in seen)) { seen[$2]=1; order[++k]=$2 } }
  END {
    split("edge ridge motion edge,ridge all", cs, " ")
    for (j=1;j<=k;j++) {
      all=order[j]" all"
      printf "| %s | %d | %d |", order[j], p[all], u[all]
      for (c=1;c<=5;c++) { key=order[j]" "cs[c]; printf " %.3f |", w[key]/p[key] }
      printf "\n"
    }
  }' "$joints"
