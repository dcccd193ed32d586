#!/usr/bin/env bash
# Set-up, build and the main demo: typed commands -> intents -> a simulated robot.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
# Keep DDS traffic on this machine; a real robot deployment uses its own Cyclone config.
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$PWD/tools/cyclonedds-loopback.xml}
build/bin/beckon run configs/demo.yaml
