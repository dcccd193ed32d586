#!/usr/bin/env bash
# Set-up, build and the main demo: seed 000 on the TurtleBot simulation. One session of spoken
# commands and Kinect gestures goes through speech and gesture recognition, fusion and
# backend.turtlebot to the simulated robot over ROS 2 topics; every recognised command and the
# robot's poses are printed, and the path is drawn in build/demo/<scenario>/session.png.
# With the team's recordings (../shared/data) the session uses real speech and skeleton clips;
# without them, speech spoken by espeak-ng and gestures made from kinematics.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
# Keep DDS traffic on this machine; a real robot deployment uses its own Cyclone config.
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$PWD/tools/cyclonedds-loopback.xml}
scenario=configs/scenarios/demo.yaml
if [ -d ../shared/data/speech/gsc ] && [ -d ../shared/data/skeleton/msr-action3d ]; then
  scenario=configs/scenarios/demo-shared.yaml
else
  echo "demo: ../shared/data is not here: espeak-ng speech and synthetic gestures ($scenario)"
fi
build/bin/beckon eval scenario "$scenario" --show --plot build/demo
