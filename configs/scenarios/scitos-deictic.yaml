# "go there" and "go to that door" on the simulated Scitos G5 (configs/scitos-sim.yaml):
# espeak-ng speech through scitos.gram, synthetic pointing seen by the Kinect on the robot
# (0.2 m ahead of its centre; the person 2.5 m ahead of the camera, facing it), fusion.grounding
# over worlds/scitos-lab.yaml, the interpreter's goal driven by backend.navigation_sim. Expected
# figures from the geometry, the robot starting at (1, 4) facing +x:
#   go over there, pointed at the corridor floor at (6.5, 3.8): angle -2.1 deg, 5.50 m, ends there
#   go to that door, pointed at the office door (2.1, 5): angle 42.3 deg, 1.49 - 1.0 m short
#   beckon eval scenario configs/scenarios/scitos-deictic.yaml --plot build/scitos-deictic
beckon-scenario: 1
deployment: ../scitos-sim.yaml
inputs: {audio: microphone, skeleton: camera}
topics: {command: beckon/grounded_intent}
set:
  - keyboard.file=./no-typing.txt
world: ../worlds/scitos-lab.yaml
tail: 25
cases:
  - name: go-there
    events:
      - {at: 0.3, point: 0.4, down: 26.2, hold: 2.5}
      - {at: 0.8, say: go over there}
    expect:
      - {action: go, angle: -2.1, angle_tolerance: 3, distance: 5.50, distance_tolerance: 0.25}
    pose: {x: 6.5, y: 3.8}
  - name: that-door
    events:
      - {at: 0.3, point: -152.9, down: 11.9, hold: 2.5}
      - {at: 0.8, say: go to that door}
    expect:
      - {action: go, angle: 42.3, distance: 0.49, distance_tolerance: 0.1}
    pose: {x: 1.36, y: 4.33}        # 0.49 m along 42.3 deg from (1, 4)
