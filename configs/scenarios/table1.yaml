# Seed 000's Table I on the TurtleBot simulation (configs/turtlebot-sim.yaml): speech spoken by
# espeak-ng, gestures and pointings made from kinematics (synthetic-gestures.json is their template
# database: `beckon gesture synthetic -o synthetic-gestures.json`), so it needs nothing outside
# the repository.
#   beckon eval scenario configs/scenarios/table1.yaml
beckon-scenario: 1
deployment: ../turtlebot-sim.yaml
inputs: {audio: recordings, skeleton: camera}
set:
  - gestures.database=./synthetic-gestures.json
  - fusion.go_distance=1          # "go there" drives a metre
cases:
  - name: 1-go-then-point
    group: complementary
    events:
      - {at: 0.5, say: go}
      - {at: 1.5, point: 30}      # to the right (seed 000: positive = right)
    expect: [{action: go, angle: -30, distance: 1, modalities: [speech, pointing]}]
    pose: {x: 0.866, y: -0.5, yaw: -30}
  - name: 2-point-then-go
    group: complementary
    events:
      - {at: 0.5, point: -45}     # to the left
      - {at: 2.5, say: go}
    expect: [{action: go, angle: 45, distance: 1, modalities: [speech, pointing]}]
    pose: {x: 0.707, y: 0.707, yaw: 45}
  - name: 3-same-command
    group: agreeing
    events:
      - {at: 0.5, say: please turn left}
      - {at: 0.5, gesture: horizontal_arm_wave}
    expect: [{action: left, modalities: [speech, gesture]}]
    pose: {x: 0, y: 0, yaw: 90}
  - name: 4-different-commands
    group: conflicting
    events:
      - {at: 0.5, say: go forward}
      - {at: 0.5, gesture: side_boxing}
    winner: {speech: forward, gesture: right}
  - name: 5-single-command
    group: single
    events:
      - {at: 0.5, say: turn right}
    expect: [{action: right}]
    pose: {x: 0, y: 0, yaw: -90}
  - name: 5-single-gesture
    group: single
    events:
      - {at: 0.5, gesture: forward_punch}
    expect: [{action: forward}]
  - name: stop-interrupts-a-drive
    group: stop
    events:
      - {at: 0.5, say: go forward two meters}
      - {at: 6.0, gesture: high_arm_wave}
    expect: [{action: forward, distance: 2}, {action: stop}]
