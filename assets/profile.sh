#!/usr/bin/env bash
# Where the time goes (issue 17's first step): perf's sampling profile of
# the likelihood benchmark (16 384 particles around the truth on a rendered
# 640×480 frame, CPU path), of a real track with every cue (Pose2Sim
# camera 1, every second frame at half size, 20 frames, 2000 particles, CPU
# path) and of the demo's rendered walk tracked from the truth with the
# walking prior and the image (60 frames at 640×480, 2000 particles, CPU
# path), each as a table of the functions with the most self time (their
# share of the samples). Needs perf (Debian's linux-perf) and a build with
# line tables, which it makes in target/profile unless given a binary:
#   usage: bash assets/profile.sh [path/to/sillywalk]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
command -v perf >/dev/null || { echo "profile.sh: perf is not installed (apt-get install linux-perf)" >&2; exit 1; }
if [ $# -ge 1 ]; then
  bin=$1
else
  (cd "$root" && CARGO_PROFILE_RELEASE_DEBUG=line-tables-only CARGO_TARGET_DIR="$root/target/profile" \
    cargo build --release --quiet)
  bin="$root/target/profile/release/sillywalk"
fi
r="$root/assets/real/pose2sim"
c="$root/cache/profile"
mkdir -p "$c"
top() {
  perf report -i "$1" --no-children --sort symbol --stdio 2>/dev/null |
    awk '/^ +[0-9.]+%/ { pct=$1; $1=""; $2=""; sub(/^ +/, ""); sub(/ +- +- *$/, ""); if (++n <= 10) printf "| %s | `%s` |\n", pct, $0 }'
}
perf record -q -F 499 -g -o "$c/bench.data" "$bin" bench --cpu --particles 16384 --quiet >"$c/bench.txt" \
  2>"$c/bench.err" || { cat "$c/bench.err" >&2; exit 1; }
tail -1 "$c/bench.txt"
echo
echo "| share of samples | function (sillywalk bench --cpu --particles 16384) |"
echo "| ---: | --- |"
top "$c/bench.data"
perf record -q -F 499 -g -o "$c/track.data" "$bin" track --quiet --video "$r/videos/cam01.mp4" \
  --calib "$r/calibration/Calib.toml" --cam cam_01 --keypoints "$r/pose/cam01" --every 2 --scale 0.5 --count 20 \
  --cues all --backend cpu --seed 1 --out "$c/track" >"$c/track.txt" 2>"$c/track.err" || { cat "$c/track.err" >&2; exit 1; }
echo
tail -1 "$c/track.txt"
echo
echo "| share of samples | function (track --cues all, real camera 1, 20 frames) |"
echo "| ---: | --- |"
top "$c/track.data"
"$bin" demo --quiet --cpu --out "$c/demo" >/dev/null 2>"$c/demo.err" || { cat "$c/demo.err" >&2; exit 1; }
perf record -q -F 499 -g -o "$c/walk.data" "$bin" track --quiet --frames "$c/demo/frames" --truth "$c/demo/truth.json" \
  --prior walking --backend cpu --seed 1 --out "$c/walk" >"$c/walk.txt" 2>"$c/walk.err" || { cat "$c/walk.err" >&2; exit 1; }
echo
tail -1 "$c/walk.txt"
echo
echo "| share of samples | function (track, the demo's rendered walk from the truth, walking prior, 60 frames) |"
echo "| ---: | --- |"
top "$c/walk.data"
