#!/usr/bin/env bash
# Headless check of the teaching demo: runs it for a few frames under a virtual X display
# (Xvfb, mesa's software OpenGL), saves a screenshot and checks that it is not blank; then
# the same panels drawn without any window (--offscreen, PNG and SVG). Exits 0 with a SKIP line when no
# virtual display is available; nonzero when the demo fails or draws a blank picture.
#
#   scripts/check_demo.sh [OUT_DIR]        (default target/demo-check)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-target/demo-check}"
mkdir -p "$out"
frames="${DEMO_FRAMES:-20}"
cargo build --release --example teaching_demo --features viewer
bin=target/release/examples/teaching_demo
# A picture with fewer colours than this is blank or nearly so (a cleared window has one).
min_colours=200

# ... and the specimen covers at least this many pixels in the soil's colour.
min_soil=5000

check() { # FILE LINE: the demo's report line names the colours and soil pixels it saw
    local line colours soil
    line="$2"
    colours=$(sed -n 's/.*, \([0-9]*\) colours.*/\1/p' <<<"$line")
    soil=$(sed -n 's/.*, \([0-9]*\) soil px.*/\1/p' <<<"$line")
    if [[ ! -s "$1" || -z "$colours" || "$colours" -lt $min_colours || -z "$soil" || "$soil" -lt $min_soil ]]; then
        echo "FAIL: $1 looks blank ($line)"
        exit 1
    fi
    echo "ok: $1 has $colours distinct colours and $soil px of soil"
}

# Without a display the window cannot open: a message naming --offscreen and xvfb-run, exit 2,
# no panic.
set +e
msg=$(env -u DISPLAY -u WAYLAND_DISPLAY "$bin" 2>&1)
code=$?
set -e
if [[ $code -ne 2 || "$msg" != *"--offscreen FILE.png"* || "$msg" != *"xvfb-run"* || "$msg" == *panicked* ]]; then
    echo "FAIL: without a display the demo exited $code: $msg"
    exit 1
fi
echo "ok: without a display the demo says what to do (exit 2)"

line=$("$bin" --offscreen "$out/demo_offscreen.png" --frames "$frames" | tail -1)
echo "$line"
check "$out/demo_offscreen.png" "$line"
# ... and the same panels as SVG beside it.
if ! grep -q "<svg" "$out/demo_offscreen.svg" 2>/dev/null; then
    echo "FAIL: no SVG beside $out/demo_offscreen.png"
    exit 1
fi
echo "ok: $out/demo_offscreen.svg beside it"

if ! command -v xvfb-run >/dev/null 2>&1; then
    echo "SKIP: window check of the teaching demo: xvfb-run is not installed (apt-get install xvfb xauth libgl1-mesa-dri)"
    exit 0
fi
line=$(timeout 300 xvfb-run -a -s "-screen 0 1280x800x24" "$bin" --screenshot "$out/demo_window.png" --frames "$frames" | tail -1)
echo "$line"
check "$out/demo_window.png" "$line"
echo "teaching demo: window and offscreen pictures drawn ($out)"
