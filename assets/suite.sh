#!/usr/bin/env bash
# The suite: 12 rendered sequences of DeepMimic clips that no model
# sillywalk tracks with was trained on (walk, dance, jump, kick, punch,
# spin: the motion priors and the likelihood learned from the walker, turn,
# run and CMU clips; the body parts the fit weighs its hypotheses by learned
# from all the capture but the sequence's own clip), at views
# from 0° to 90°, distances 3.5–6 m, eight backgrounds, one with a panning
# camera, 30 fps, 640×480. Each is measured
#   - lifted from its noisy keypoints (synth's keypoints.json: σ = 3 px,
#     5% of the joints missed, 2% of the left–right pairs swapped),
#   - tracked from them (2000 particles, the default cues: the keypoints
#     where a frame has them, the image where it has too few; CPU path),
#   - tracked from them with every cue on every frame (--cues all),
#   - tracked from the image alone (from the true first pose, image cues),
#   - and the likelihood probed (how often the truth outscores a perturbed
#     pose, and its limbs' depth mirrors, which reproject alike).
# Root-aligned MPJPE and PA-MPJPE (mm) per sequence, and how often the
# lifting's and the keypoint track's limb joints lie on the wrong side of
# their parents in depth (`eval`'s limb_depth_sign_wrong), then the mean
# and the worst. About 8 minutes on 2 cores.
#   usage: bash assets/suite.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-"$root/target/release/sillywalk"}
m="$root/assets/mocap/deepmimic"
c="$root/cache/suite"
mkdir -p "$c"
get() { tr ' ' '\n' <<<"$1" | awk -F= -v k="$2" '$1==k{print $2}'; }
# The capture the bundled assets/models/pose_parts.json is learned from (all
# but the DeepMimic walk); each sequence's parts leave its own clip out.
parts_clips=("$m"/walker/*.txt "$m/humanoid3d_run.txt" "$root/assets/mocap/cmu/01_01.amc"
  "$m"/humanoid3d_{dance_a,jump,kick,punch,spin}.txt)
parts_for() {
  local out="$c/parts-$1.json" others=()
  for f in "${parts_clips[@]}"; do [[ $(basename "$f" .txt) == "$1" ]] || others+=("$f"); done
  [[ -f $out ]] || "$bin" learn --quiet pose-parts --motion "${others[@]}" --out "$out" >/dev/null
  echo "$out"
}
# name clip view distance background seed extra
sequences=(
  "walk-front humanoid3d_walk 0 4 coffee 201"
  "walk-side humanoid3d_walk 90 6 brick 202 --moving-camera"
  "dance-30 humanoid3d_dance_a 30 4 grass 203"
  "dance-60 humanoid3d_dance_a 60 5 rocket 204"
  "jump-15 humanoid3d_jump 15 4.5 gravel 205"
  "jump-75 humanoid3d_jump 75 4 astronaut 206"
  "kick-45 humanoid3d_kick 45 4 chelsea 207"
  "kick-90 humanoid3d_kick 90 3.5 motorcycle_left 208"
  "punch-0 humanoid3d_punch 0 3.5 coffee 209"
  "punch-60 humanoid3d_punch 60 5 brick 210"
  "spin-30 humanoid3d_spin 30 4 grass 211"
  "spin-80 humanoid3d_spin 80 4.5 gravel 212"
)
echo "| sequence | frames | lift from keypoints: root-aligned / PA mm | track from keypoints: root-aligned / PA mm | track, every cue on every frame (--cues all): root-aligned / PA mm | track from the image alone: root-aligned / PA mm | probe: truth wins | probe: truth beats its limbs' depth mirrors | limbs' depth on the wrong side: lift / track from keypoints |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
acc=""
for s in "${sequences[@]}"; do
  read -r name clip view dist bg seed extra <<<"$s"
  d="$c/$name"
  parts=$(parts_for "$clip")
  "$bin" synth --quiet --motion "$m/$clip.txt" --fps 30 --view-deg "$view" --distance "$dist" --background "$bg" \
    --seed "$seed" ${extra:+"$extra"} --out "$d" >/dev/null
  "$bin" lift --quiet --keypoints "$d/keypoints.json" --camera "$d/truth.json" --fps 30 --pose-parts "$parts" \
    --out "$d/lift.json" >/dev/null
  el=$("$bin" eval --quiet --truth "$d/truth.json" --poses "$d/lift.json")
  "$bin" track --quiet --frames "$d/frames" --keypoints "$d/keypoints.json" --camera "$d/truth.json" \
    --pose-parts "$parts" --backend cpu --seed 1 --out "$d/track" >/dev/null
  ek=$("$bin" eval --quiet --truth "$d/truth.json" --poses "$d/track/poses.json")
  "$bin" track --quiet --frames "$d/frames" --keypoints "$d/keypoints.json" --camera "$d/truth.json" \
    --pose-parts "$parts" --cues all --backend cpu --seed 1 --out "$d/track-all" >/dev/null
  ep=$("$bin" eval --quiet --truth "$d/truth.json" --poses "$d/track-all/poses.json")
  "$bin" track --quiet --frames "$d/frames" --truth "$d/truth.json" --prior smooth --backend cpu --seed 1 \
    --out "$d/image" >/dev/null
  ei=$("$bin" eval --quiet --truth "$d/truth.json" --poses "$d/image/poses.json")
  pr=$("$bin" probe --quiet --frames "$d/frames" --truth "$d/truth.json" --probe-frames 8 --seed 1)
  n=$(get "$ek" frames)
  row=("$(get "$el" rel_mpjpe_mm)" "$(get "$el" pa_mpjpe_mm)" "$(get "$ek" rel_mpjpe_mm)" "$(get "$ek" pa_mpjpe_mm)"
    "$(get "$ep" rel_mpjpe_mm)" "$(get "$ep" pa_mpjpe_mm)"
    "$(get "$ei" rel_mpjpe_mm)" "$(get "$ei" pa_mpjpe_mm)" "$(get "$pr" true_wins)" "$(get "$pr" true_wins_mirrors)"
    "$(get "$el" limb_depth_sign_wrong)" "$(get "$ek" limb_depth_sign_wrong)")
  echo "| $name | $n | ${row[0]} / ${row[1]} | ${row[2]} / ${row[3]} | ${row[4]} / ${row[5]} | ${row[6]} / ${row[7]} | ${row[8]} | ${row[9]} | ${row[10]} / ${row[11]} |"
  acc+="${row[*]}"$'\n'
done
awk 'NF==12 { for (i=1;i<=12;i++) { s[i]+=$i; if (n==0 || $i>x[i]) x[i]=$i; if (n==0 || $i<lo[i]) lo[i]=$i } n++ }
  END {
    printf "| **mean** | | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f | %.3f | %.3f | %.3f / %.3f |\n", s[1]/n, s[2]/n, s[3]/n, s[4]/n, s[5]/n, s[6]/n, s[7]/n, s[8]/n, s[9]/n, s[10]/n, s[11]/n, s[12]/n
    printf "| **worst** | | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f | %.1f / %.1f | %.3f | %.3f | %.3f / %.3f |\n", x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], lo[9], lo[10], x[11], x[12]
  }' <<<"$acc"
