# The README demo without ../shared: one session on the TurtleBot simulation
# (configs/turtlebot-sim.yaml) with speech spoken by espeak-ng and gestures and a pointing made
# from kinematics. tools/demo.sh runs it:
#   beckon eval scenario configs/scenarios/demo.yaml --show --plot build/demo
beckon-scenario: 1
deployment: ../turtlebot-sim.yaml
inputs: {audio: recordings, skeleton: camera}
set:
  - gestures.database=./synthetic-gestures.json
  - fusion.go_distance=1
cases:
  - name: session
    events:
      - {at: 0.5, say: go forward two meters}            # speech alone: after the 3 s window
      - {at: 18, say: please turn left}                 # said and waved: fused at once
      - {at: 18, gesture: horizontal_arm_wave}
      - {at: 25, say: go}                               # "go there": the pointing gives the way
      - {at: 26, point: 40}
      - {at: 37, gesture: forward_punch}                # a gesture alone: forward until...
      - {at: 44, gesture: high_arm_wave}                # ...the stop wave, at once
    expect:
      - {action: forward, distance: 2}
      - {action: left, modalities: [speech, gesture]}
      - {action: go, angle: -40, distance: 1, modalities: [speech, pointing]}
      - {action: forward}
      - {action: stop}
