#!/usr/bin/env bash
# Smoke test of the real workbench window: start a virtual X server (Xvfb),
# run `myofatigue` in its smoke-test mode (it steps the simulation, paints
# its window, writes a screenshot of that frame through the renderer,
# refuses a blank frame and exits), then check the screenshot and grab the
# X screen as a second, independent picture.
#
# Needs Xvfb (Debian package xvfb), xwd (x11-apps) for the screen grab and
# a Vulkan or OpenGL driver (mesa-vulkan-drivers); .ci/run installs them.
# Output: target/xvfb-smoke/{window.png,screen.xwd} (under $CARGO_TARGET_DIR when set).
set -euo pipefail
cd "$(dirname "$0")/.."
target_dir=${CARGO_TARGET_DIR:-target}
out=$target_dir/xvfb-smoke
mkdir -p "$out"
rm -f "$out/window.png" "$out/screen.xwd"
# The binary as `cargo test --release` builds it (with the features the
# tests unify): right after the test suite this builds nothing, where
# `cargo build --release` would rebuild the graphics stack with the
# binary's own feature set (about ten minutes on two cores).
cargo test --release --no-run --quiet
bin=$target_dir/release/myofatigue

display_number=97
while [ -e "/tmp/.X11-unix/X$display_number" ]; do display_number=$((display_number + 1)); done
Xvfb ":$display_number" -screen 0 1700x1100x24 -nolisten tcp >"$out/xvfb.log" 2>&1 &
xvfb_pid=$!
trap 'kill "$xvfb_pid" 2>/dev/null || true' EXIT
for _ in $(seq 50); do
    [ -e "/tmp/.X11-unix/X$display_number" ] && break
    sleep 0.1
done
[ -e "/tmp/.X11-unix/X$display_number" ] || { echo "xvfb_smoke: Xvfb did not start" >&2; cat "$out/xvfb.log" >&2; exit 1; }
export DISPLAY=":$display_number"
unset WAYLAND_DISPLAY

# The screen grab runs while the window is up (the smoke test takes a few
# seconds on a software rasteriser); a missing grab is not a failure.
( sleep 3; command -v xwd >/dev/null && xwd -root -silent >"$out/screen.xwd" 2>/dev/null ) &
grab_pid=$!
timeout 300 "$bin" --smoke-test "$out/window.png" --smoke-steps 300
wait "$grab_pid" || true

[ -s "$out/window.png" ] || { echo "xvfb_smoke: no screenshot written" >&2; exit 1; }
# A blank 1600x1000 PNG compresses to a few kilobytes; the workbench to
# hundreds (the app itself already refused a blank frame).
size=$(wc -c <"$out/window.png")
if [ "$size" -lt 50000 ]; then
    echo "xvfb_smoke: screenshot is only $size bytes, likely blank" >&2
    exit 1
fi
echo "xvfb_smoke: ok ($out/window.png, $size bytes)"
