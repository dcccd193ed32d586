#!/usr/bin/env bash
# The third demo: seed 004's Experiment 4 with Charlie in simulation (configs/charlie-sim.yaml). A
# synthetic Kinect shows the script's hand poses (configs/charlie/experiment4.yaml);
# gesture.handpose names each hand's pose from the depth cloud, fusion.handsequence runs Figure
# 16's state machine and backend.charlie drives the Charlie simulator over a real WebSocket.
# `beckon eval scenario` checks that exactly the experiment's fifteen commands came, prints what
# the machine did and draws Charlie's path in build/demo/charlie-experiment4/experiment4.png.
# Builds first when there is no build yet (as root on Debian 12, like tools/demo.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/ensure-built.sh
build/bin/beckon eval scenario configs/scenarios/charlie-experiment4.yaml --show --plot build/demo
