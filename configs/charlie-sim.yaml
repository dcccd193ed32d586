# Seed 004's Charlie deployment in simulation: a synthetic Kinect (a person showing Experiment 4's
# hand poses) -> gesture.handpose -> fusion.handsequence -> backend.charlie -> WebSocket ->
# backend.charlie_sim. The same backend drives a real Charlie (configs/charlie.yaml).
#   beckon run configs/charlie-sim.yaml --bus-log run.jsonl
#   beckon plot route run.jsonl --odom charlie/odom -o path.png
beckon: 1
clock: realtime  # a real WebSocket between backend and robot: wall time on both sides
linger: 1.5
instances:
  - name: camera
    plugin: cloud.synthetic
    params: {rate: 10}  # script: configs/charlie/experiment4.yaml
  - name: hands
    plugin: gesture.handpose  # the shipped database: closed, one, victory, five of either hand
  - name: sequences
    plugin: fusion.handsequence  # the shipped machine: configs/charlie/handsequence.yaml
    params: {stale_after: 0.5}
  - name: robot
    plugin: backend.charlie
    params: {url: "ws://127.0.0.1:8765/"}
  - name: charlie
    plugin: backend.charlie_sim
    params: {port: 8765}
