# Seed 004's Charlie deployment in simulation: a synthetic Kinect (a person showing Experiment 4's
# hand poses) -> gesture.handpose -> fusion.handsequence -> backend.charlie -> WebSocket ->
# backend.charlie_sim. The same backend drives a real Charlie (configs/charlie.yaml).
#   beckon run configs/charlie-sim.yaml --bus-log run.jsonl
#   beckon plot route run.jsonl --odom charlie/odom -o path.png
#   beckon eval scenario configs/scenarios/charlie-experiment4.yaml --show --plot build/demo
beckon: 1
clock: realtime  # a real WebSocket between backend and robot: wall time on both sides
linger: 1.5
instances:
  - name: camera
    plugin: cloud.synthetic
    # script: configs/charlie/experiment4.yaml. At 2.4 m the Kinect's 43-degree vertical view
    # still holds the hand raised 10 cm above the neck to tilt the camera (at 1.6 m its fingers
    # leave the picture and the V sign reads as a closed hand).
    params: {rate: 10, distance: 2.4}
  - name: hands
    plugin: gesture.handpose  # the shipped database: the 4 command poses and 3 that command nothing
  - name: sequences
    plugin: fusion.handsequence  # the shipped machine: configs/charlie/handsequence.yaml
    params: {stale_after: 0.5}
  - name: robot
    plugin: backend.charlie
    params: {url: "ws://127.0.0.1:8765/"}
  - name: charlie
    plugin: backend.charlie_sim
    params: {port: 8765}
