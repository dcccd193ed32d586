# False commands (issue 13): ten minutes of hand movement that is no command must give the robot
# nothing, with the machine unlocked (ON: every pose of the right shape would drive) and locked
# (OFF, as the robot starts). Replay clock: the minutes run as fast as the machine classifies.
#   beckon eval scenario configs/scenarios/charlie-idle.yaml --json
# The test suite runs a one-minute locked cut of it (tests/integration/charlie_scenario_test.cpp).
beckon-scenario: 1
deployment: ../charlie-sim.yaml
inputs: none
topics: {odometry: charlie/odom}
cases:
  - name: ten-minutes-unlocked
    set: [camera.script=../charlie/idle.yaml, camera.seed=7, sequences.initial_state=ON]
    expect: []
  - name: ten-minutes-locked
    set: [camera.script=../charlie/idle.yaml, camera.seed=8]
    expect: []
