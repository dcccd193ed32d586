# Seed 003 on the simulated TurtleBot (configs/deictic-sim.yaml): "go to that one" while
# pointing, a gesture that disagrees with the words and the spoken answer to the robot's question,
# and the words alone. Speech by espeak-ng, pointing from kinematics (the person 2.5 m ahead of
# the robot, facing it). Expected angles and distances are the world file's geometry
# (configs/worlds/deictic-room.yaml) from the robot at the origin, 0.5 m short of the object:
#   box_red (3.27, -1.52): atan2(-1.52, 3.27) = -24.9 deg, |(3.27, -1.52)| - 0.5 = 3.11 m
#   box_blue (1.73, -1.52): -41.3 deg, 1.80 m;  chair_green (2.23, 1.7): 37.3 deg, 2.30 m
#   beckon eval scenario configs/scenarios/deictic.yaml --plot build/deictic
beckon-scenario: 1
deployment: ../deictic-sim.yaml
inputs: {audio: recordings, skeleton: camera}
tail: 25
world: ../worlds/deictic-room.yaml          # drawn on the path pictures
cases:
  - name: that-one
    events:
      - {at: 0.3, point: 60, down: 35, hold: 2.5}     # at the red box, with the person's left arm
      - {at: 0.8, say: go to that one}
    expect:
      - {action: go, angle: -24.9, distance: 3.11, distance_tolerance: 0.1, modalities: [speech, pointing]}
  - name: words-and-pointing-disagree
    events:
      - {at: 0.3, point: 120, down: 35, hold: 2.5}    # at the blue box ...
      - {at: 0.8, say: go to the box on the left}     # ... but the red one is on the left
      - {at: 9.0, say: the blue one}                  # after "Do you mean ...?" has been said
    expect:
      - {action: go, angle: -41.3, distance: 1.80, distance_tolerance: 0.1, modalities: [speech]}
  - name: words-alone
    events:
      - {at: 0.5, say: go to the green chair}
    expect:
      - {action: go, angle: 37.3, distance: 2.30, distance_tolerance: 0.1, modalities: [speech]}
