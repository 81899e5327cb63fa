#!/usr/bin/env bash
# What the measured body costs the lifting: the suite's 12 sequences and
# the tuning set's 15 lifted from their noisy keypoints as assets/suite.sh
# and assets/tuning-set.sh lift them (`sillywalk lift`, the own body
# measured from the keypoints), then again with the rendered actor's own
# body (`--body-of`: its lengths, a yardstick no user has), with its
# proportions at the measured stature, and with the measured proportions
# at its stature. Root-aligned MPJPE (mm) per sequence, the mean and the
# worst. Reads the renders those two scripts leave in cache/suite/ and
# cache/tuning/ (run them first). About 8 minutes on 2 cores.
#   usage: bash assets/body-oracle.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
suite=(walk-front:humanoid3d_walk walk-side:humanoid3d_walk dance-30:humanoid3d_dance_a dance-60:humanoid3d_dance_a
  jump-15:humanoid3d_jump jump-75:humanoid3d_jump kick-45:humanoid3d_kick kick-90:humanoid3d_kick
  punch-0:humanoid3d_punch punch-60:humanoid3d_punch spin-30:humanoid3d_spin spin-80:humanoid3d_spin)
tuning=()
for i in $(seq 1 15); do tuning+=("t$i:t$i"); done
bodies=("measured (the default)|" "the actor's|--body-of TRUTH" "the actor's proportions, the measured stature|--body-of TRUTH --body-of-part proportions"
  "the measured proportions, the actor's stature|--body-of TRUTH --body-of-part stature")
table() {
  local dir=$1
  shift
  local names=() e
  for s in "$@"; do names+=("${s%%:*}"); done
  for n in "${names[@]}"; do
    [[ -f $dir/$n/truth.json ]] ||
      { echo "body-oracle.sh: no $dir/$n: run bash assets/suite.sh and bash assets/tuning-set.sh first" >&2; exit 1; }
  done
  echo "| body | $(IFS='|'; echo "${names[*]}" | sed 's/|/ | /g') | mean | worst |"
  echo "| --- |$(for _ in "${names[@]}"; do printf ' ---: |'; done) ---: | ---: |"
  for b in "${bodies[@]}"; do
    local label=${b%%|*} args=${b#*|} vals=()
    for s in "$@"; do
      local n=${s%%:*} parts=${s#*:} d="$dir/${s%%:*}"
      # shellcheck disable=SC2086
      "$bin" lift --quiet --keypoints "$d/keypoints.json" --camera "$d/truth.json" --fps 30 \
        --pose-parts "$dir/parts-$parts.json" ${args//TRUTH/$d/truth.json} --out "$d/lift-body.json" >/dev/null
      e=$("$bin" eval --quiet --truth "$d/truth.json" --poses "$d/lift-body.json")
      vals+=("$(get "$e" rel_mpjpe_mm)")
    done
    printf '| %s | %s | %s |\n' "$label" "$(IFS='|'; echo "${vals[*]}" | sed 's/|/ | /g')" \
      "$(printf '%s\n' "${vals[@]}" | awk '{s+=$1; if ($1>m) m=$1} END{printf "%.1f | %.1f", s/NR, m}')"
  done
}
echo "**The suite** (lifted from noisy keypoints, root-aligned mm):"
echo
table "$root/cache/suite" "${suite[@]}"
echo
echo "**The tuning set** (the same):"
echo
table "$root/cache/tuning" "${tuning[@]}"
