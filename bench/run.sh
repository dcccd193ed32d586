#!/bin/sh
# Runs the bus, start-up and memory benchmarks of an existing build; builds nothing.
#   bench/run.sh [BUILD_DIR] [bus_bench options...]     (BUILD_DIR default: build)
#   e.g. bench/run.sh build-bench --only latency --sizes 0 --rounds 3
# DDS traffic stays on loopback (tools/cyclonedds-loopback.xml) unless CYCLONEDDS_URI is set.
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
build=build
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then build=$1; shift; fi
build=$(cd "$build" && pwd)
exe=$build/bin/bus_bench
if [ ! -x "$exe" ]; then
  echo "run.sh: $exe not found; build first: cmake --build $build --target bus_bench" >&2
  exit 2
fi
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$src/tools/cyclonedds-loopback.xml}"
export BECKON_PLUGIN_PATH="$build/bench-plugins"
exec "$exe" --plugins "$build/bench-plugins" --beckon "$build/bin/beckon" "$@"
