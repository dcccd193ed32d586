#!/usr/bin/env bash
# Sourced by the demos that build only when needed: installs and builds when there is no build
# yet (as root on Debian 12, like tools/demo.sh), and keeps DDS traffic on this machine.
if [ ! -x build/bin/beckon ]; then
  bash tools/setup.sh
  bash tools/build.sh
fi
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$PWD/tools/cyclonedds-loopback.xml}
