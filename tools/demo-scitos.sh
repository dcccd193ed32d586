#!/usr/bin/env bash
# The second demo: a spoken-and-typed session with the Scitos G5 in simulation
# (configs/scitos-sim.yaml, seed 001). espeak-ng speaks "go to the kitchen" and, while the robot
# drives on to the office, "stop"; pocketsphinx hears them with scitos.gram. The rest is typed
# (configs/scitos-demo-commands.txt): where are you, a goal refused while the stop is on, reset,
# resume, learning a new room, places near, help. Runs under the replay clock (a few seconds);
# prints what was heard and typed, the robot's replies and its route, and draws the route over
# the floor plan in build/demo/scitos/route.png (with the other files of the run).
# Builds first when there is no build yet (as root on Debian 12, like tools/demo.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/ensure-built.sh
out=build/demo/scitos
rm -rf "$out" && mkdir -p "$out/speech"
espeak-ng -w "$out/speech/1-kitchen.wav" "go to the kitchen"
espeak-ng -w "$out/speech/2-stop.wav" "stop"
# A new rooms file: it starts as the floor's rooms and learns what "this is the ..." teaches.
SCITOS_SPEECH="$PWD/$out/speech" SCITOS_ROOMS="$PWD/$out/rooms.yaml" \
SCITOS_COMMANDS="$PWD/configs/scitos-demo-commands.txt" ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-0} \
  build/bin/beckon run configs/scitos-sim.yaml --clock replay --bus-log "$out/bus.jsonl" \
    --set microphone.gap=32 --set keyboard.start_delay=22 --set "voice.wav_dir=$PWD/$out/voice" \
    >"$out/run.log" 2>&1 || { cat "$out/run.log"; exit 1; }
# The session as it happened: heard and typed commands, replies, the stop, the route.
grep -E "keyboard: >|ears: heard|interpreter: '|base: (motor stop|stop released|goal x|navigation cancelled)|robot: (path to|goal reached|path cancelled)" \
  "$out/run.log" | sed -E 's/^\[ *([0-9.]+)\] [A-Z]+ +/\1 s  /'
build/bin/beckon plot route "$out/bus.jsonl" -o "$out/route.png" --map configs/maps/scitos-lab.yaml \
  --title "Scitos G5 session on configs/maps/scitos-lab.yaml (tools/demo-scitos.sh)"
echo "rooms now known ($out/rooms.yaml):"
sed -n '/^rooms:/,$p' "$out/rooms.yaml"
echo "replies spoken to $out/voice/*.wav; the whole bus in $out/bus.jsonl"
