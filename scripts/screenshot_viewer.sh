#!/usr/bin/env bash
# Screenshot of the native rerun viewer opening a recording with its saved layout, headless.
# Needs Debian's xvfb and a software Vulkan driver (mesa-vulkan-drivers: llvmpipe):
#   apt-get install -y xvfb mesa-vulkan-drivers
# Usage: scripts/screenshot_viewer.sh RECORDING.rrd OUT.png [WIDTHxHEIGHT]
set -euo pipefail
rrd=${1:?usage: $0 RECORDING.rrd OUT.png [WIDTHxHEIGHT]}
out=${2:?usage: $0 RECORDING.rrd OUT.png [WIDTHxHEIGHT]}
size=${3:-1600x900}
rerun_bin=$(command -v rerun || echo "$(dirname "$0")/../.venv/bin/rerun")
fifo=$(mktemp -u) && mkfifo "$fifo"
Xvfb -displayfd 3 -screen 0 1920x1080x24 3>"$fifo" >/dev/null 2>&1 &  # picks a free display
xvfb_pid=$!
trap 'kill $xvfb_pid 2>/dev/null || true; rm -f "$fifo"' EXIT
read -r number <"$fifo"
display=":$number"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
DISPLAY=$display timeout 180 "$rerun_bin" --screenshot-to "$out" --window-size "$size" "$rrd" \
  >/dev/null 2>&1 || { echo "rerun could not take the screenshot" >&2; exit 1; }
[ -s "$out" ] || { echo "no screenshot was written" >&2; exit 1; }
echo "wrote $out"
