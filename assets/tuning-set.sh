#!/usr/bin/env bash
# The tuning set: 15 rendered sequences of the clips the motion priors and
# the likelihood were learned from (the DeepMimic walker's walk and turns,
# its run, stretches of the CMU clip 01_01), none of them the suite's
# (assets/suite.sh), so that the fit's weights can be chosen here and
# measured there. Views all round, 3.5–6 m, eight backgrounds, two with a
# panning camera, 30 fps, 640×480, the same noisy keypoints as the suite
# (σ = 3 px, 5% missed, 2% of the left–right pairs swapped); the body parts
# each is lifted with learned from all the capture but its own clip.
# Lifts each (`lift --camera`, the fit) with the smoothing's pull along
# and across the camera's rays at each setting below, and prints the
# root-aligned MPJPE (mm) per sequence, the mean and the worst. About 5
# minutes on 2 cores.
#   usage: bash assets/tuning-set.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
m="$root/assets/mocap/deepmimic"
cmu="$root/assets/mocap/cmu/01_01.amc"
c="$root/cache/tuning"
mkdir -p "$c"
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
all=("$m"/walker/*.txt "$m/humanoid3d_run.txt" "$cmu" "$m"/humanoid3d_{dance_a,jump,kick,punch,spin,walk}.txt)
# name clip view distance background seed extra...
sequences=(
  "t1 $m/walker/0walk_forward.txt 20 4 coffee 301"
  "t2 $m/walker/turn_left0.txt 120 5 rocket 302 --moving-camera"
  "t3 $m/humanoid3d_run.txt 70 6 chelsea 303"
  "t4 $cmu 160 4.5 astronaut 304 --start 300 --frames 90"
  "t5 $m/walker/turn_right1.txt 300 4 brick 305"
  "t6 $m/walker/turn_left1.txt 45 3.5 grass 306"
  "t7 $cmu 30 4 gravel 307 --start 900 --frames 90"
  "t8 $m/walker/turn_right0.txt 0 5 motorcycle_left 308"
  "t9 $m/walker/0walk_forward.txt 90 5 gravel 309 --moving-camera"
  "t10 $m/humanoid3d_run.txt 10 5 brick 310"
  "t11 $cmu 90 5 coffee 311 --start 1500 --frames 90"
  "t12 $cmu 220 4 rocket 312 --start 2100 --frames 90"
  "t13 $m/walker/turn_left0.txt 60 3.5 chelsea 313"
  "t14 $m/walker/turn_right0.txt 200 4.5 astronaut 314"
  "t15 $m/walker/turn_left1.txt 270 6 motorcycle_left 316 --moving-camera"
)
for s in "${sequences[@]}"; do
  read -r name clip view dist bg seed extra <<<"$s"
  others=()
  for f in "${all[@]}"; do [[ $f == "$clip" ]] || others+=("$f"); done
  [[ -f $c/parts-$name.json ]] || "$bin" learn --quiet pose-parts --motion "${others[@]}" --out "$c/parts-$name.json" >/dev/null
  # shellcheck disable=SC2086
  "$bin" synth --quiet --motion "$clip" --fps 30 --view-deg "$view" --distance "$dist" --background "$bg" \
    --seed "$seed" $extra --out "$c/$name" >/dev/null
done
# along across (the smoothing's pull, pixels per metre at a 1000 px focal length)
settings=("300 300" "300 150" "300 90" "300 30" "600 150" "600 75" "1200 150")
header="| pull along / across the rays (px/m) |"
rule="| --- |"
for s in "${sequences[@]}"; do header+=" ${s%% *} |"; rule+=" ---: |"; done
echo "$header mean | worst |"
echo "$rule ---: | ---: |"
for st in "${settings[@]}"; do
  read -r along across <<<"$st"
  row="| $along / $across |"
  acc=""
  for s in "${sequences[@]}"; do
    name=${s%% *}
    d="$c/$name"
    "$bin" lift --quiet --keypoints "$d/keypoints.json" --camera "$d/truth.json" --fps 30 --pose-parts "$c/parts-$name.json" \
      --smooth-depth-px-per-m "$along" --smooth-across-px-per-m "$across" --out "$d/lift.json" >/dev/null
    e=$(get "$("$bin" eval --quiet --truth "$d/truth.json" --poses "$d/lift.json")" rel_mpjpe_mm)
    row+=" $e |"
    acc+="$e"$'\n'
  done
  echo "$row $(awk 'NF { s += $1; if ($1 > x) x = $1; n++ } END { printf "%.1f | %.1f |", s / n, x }' <<<"$acc")"
done
