#!/usr/bin/env bash
# Frame time of the simulator window at 1280x720 (3D view + a 256-line ultrasound frame each frame):
#   bench/render/bench_window.sh [BUILD_DIR] [BODY] [FRAMES] [MSAA] [RIG] [POSE]
# Runs `sonovox sim --bench` under Xvfb (FIFO present on Xvfb does not throttle to a display's refresh).
# With RIG (a .gltf, or "phantom"): the body posed in POSE (default arms_raised_90) and breathing, so every
# frame re-poses the body, rebuilds the mapper, re-skins the display mesh and scans through the rig's
# mapping. RIG "none": the rest pose without a rig.
set -euo pipefail
build=${1:-build}
body=${2:-../shared/austinman/2mm}
frames=${3:-40}
msaa=${4:-4}
rig=${5:-none}
pose=${6:-arms_raised_90}
posed=(--rig "$rig")
if [ "$rig" != "none" ]; then posed+=(--pose "$pose" --breathing); fi
exec xvfb-run -a -s "-screen 0 1280x720x24" "$build/plugins/cli/sonovox" sim "$body" --no-tissues \
  --size 1280,720 --msaa "$msaa" --frames "$frames" --bench "${posed[@]}"
