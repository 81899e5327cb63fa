#!/usr/bin/env bash
# The weight of the nose, big toes and heels in the fit (`lift
# --face-feet-weight`, each residual's weight against a joint's): the
# tuning set's 15 sequences (where it is chosen) and the suite's 12 (where
# it is measured), each at three seeds of its keypoints' noise — seed 1 the
# renders assets/tuning-set.sh and assets/suite.sh leave in cache/ (run
# them first), seeds 2 and 3 the same sequences rendered again here with
# the seed + 1000 and + 2000 (their keypoints and truth only, in
# cache/seeds/) — lifted at each weight. Root-aligned MPJPE (mm): each
# seed's mean and worst, and the mean over the three. About 20 minutes on
# 2 cores.
#   usage: bash assets/face-feet-weight.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
m="$root/assets/mocap/deepmimic"
cmu="$root/assets/mocap/cmu/01_01.amc"
weights=(0.5 0.75 1 1.5)
# The two sets' sequences, as their own scripts define them: "name clip view distance background seed extra".
defs() { sed -n '/^sequences=(/,/^)/p' "$root/assets/$1" | sed '1d;$d' | sed 's/^ *"//; s/"$//'; }
for pair in tuning:tuning-set suite:suite; do
  [[ -d $root/cache/${pair%%:*} ]] ||
    { echo "face-feet-weight.sh: no cache/${pair%%:*}: run bash assets/${pair#*:}.sh first" >&2; exit 1; }
done
# Each set's sequences: name, clip file, the pose-parts file it is lifted with.
seqs() {
  if [[ $1 == tuning ]]; then
    defs tuning-set.sh | while read -r name clip rest; do
      clip=${clip//\$m/$m}; clip=${clip//\$cmu/$cmu}; echo "$name $clip $root/cache/tuning/parts-$name.json $rest"
    done
  else
    defs suite.sh | while read -r name clip rest; do echo "$name $m/$clip.txt $root/cache/suite/parts-$clip.json $rest"; done
  fi
}
dir_of() { if [[ $2 == 1 ]]; then echo "$root/cache/$1"; else echo "$root/cache/seeds/$1-s$2"; fi; }
for set in tuning suite; do
  for k in 2 3; do
    d=$(dir_of "$set" "$k")
    mkdir -p "$d"
    while read -r name clip parts view dist bg seed extra; do
      [[ -f $parts ]] || { echo "face-feet-weight.sh: no $parts: run the set's script first" >&2; exit 1; }
      [[ -f $d/$name/keypoints.json ]] && continue
      # shellcheck disable=SC2086
      "$bin" synth --quiet --motion "$clip" --fps 30 --view-deg "$view" --distance "$dist" --background "$bg" \
        --seed $((seed + 1000 * (k - 1))) $extra --out "$d/$name" >/dev/null
      rm -rf "$d/$name/frames"
    done < <(seqs "$set")
  done
done
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
lift_one() { # dir name parts weight -> root-aligned mm
  "$bin" lift --quiet --keypoints "$1/$2/keypoints.json" --camera "$1/$2/truth.json" --fps 30 --pose-parts "$3" \
    --face-feet-weight "$4" --out "$1/$2/lift-ff.json" >/dev/null
  get "$("$bin" eval --quiet --truth "$1/$2/truth.json" --poses "$1/$2/lift-ff.json")" rel_mpjpe_mm
}
for set in tuning suite; do
  label=$set
  [[ $set == tuning ]] && label="tuning set"
  echo "**The $label** (root-aligned mm of the lifting; each seed's mean / worst):"
  echo
  echo "| weight | seed 1 | seed 2 | seed 3 | mean over the seeds |"
  echo "| ---: | ---: | ---: | ---: | ---: |"
  for w in "${weights[@]}"; do
    cells=() all=()
    for k in 1 2 3; do
      d=$(dir_of "$set" "$k") vals=()
      while read -r name _ parts _; do vals+=("$(lift_one "$d" "$name" "$parts" "$w")"); done < <(seqs "$set")
      cells+=("$(printf '%s\n' "${vals[@]}" | awk '{s+=$1; if ($1>m) m=$1} END{printf "%.1f / %.1f", s/NR, m}')")
      all+=("${vals[@]}")
    done
    printf '| %s | %s | %s | %s | %s |\n' "$w" "${cells[0]}" "${cells[1]}" "${cells[2]}" \
      "$(printf '%s\n' "${all[@]}" | awk '{s+=$1} END{printf "%.1f", s/NR}')"
  done
  echo
done
