#!/usr/bin/env bash
# Drives the teaching demo as a person would, under a virtual display: waits for the
# specimen, presses Space (load), drags the bag-strength slider down, presses Space
# (pause) and B (bag off), and saves a screenshot after each into OUT_DIR. A manual check
# (look at the pictures); needs xvfb, xdotool and imagemagick (`import`).
#
#   scripts/drive_demo.sh [OUT_DIR]        (default target/demo-drive)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-target/demo-drive}"
mkdir -p "$out"
for tool in Xvfb xdotool import; do
    command -v "$tool" >/dev/null || { echo "SKIP: $tool is not installed"; exit 0; }
done
cargo build --release --example teaching_demo --features viewer
display=":$((70 + RANDOM % 20))"
Xvfb "$display" -screen 0 1280x800x24 >/dev/null 2>&1 &
xvfb=$!
export DISPLAY="$display"
sleep 2
target/release/examples/teaching_demo >"$out/demo.log" 2>&1 &
demo=$!
trap 'kill $demo $xvfb 2>/dev/null || true' EXIT
sleep "${BUILD_WAIT:-15}"
win=$(xdotool search --name "soilbag" | head -1)
shot() { import -window root "$out/$1.png"; echo "$out/$1.png"; }
shot 1_built
xdotool key --window "$win" space
sleep 15
shot 2_loading
# The strength slider's track runs from x = 814 to 1180 at y = 118 (see the demo's layout).
xdotool mousemove --window "$win" 900 118; sleep 0.5; xdotool mousedown 1; sleep 0.5
xdotool mousemove --window "$win" 850 118; sleep 0.5; xdotool mousemove --window "$win" 820 118; sleep 0.5
xdotool mouseup 1
sleep 3
shot 3_weaker_bag
xdotool key --window "$win" space
sleep 2
shot 4_paused
xdotool key --window "$win" b
sleep 2
shot 5_no_bag_building
