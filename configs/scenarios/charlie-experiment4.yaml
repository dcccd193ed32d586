# Seed 004's Experiment 4 (section 3.4) through configs/charlie-sim.yaml: a synthetic Kinect shows
# the script's hand poses (configs/charlie/experiment4.yaml), gesture.handpose names them,
# fusion.handsequence runs Figure 16's machine and backend.charlie drives the Charlie simulator over
# a real WebSocket. Every command must come exactly, in order; the path picture shows the drive.
#   beckon eval scenario configs/scenarios/charlie-experiment4.yaml --show --plot build/demo
beckon-scenario: 1
deployment: ../charlie-sim.yaml
inputs: none          # cloud.synthetic plays the script: no audio or skeleton track
topics: {odometry: charlie/odom}
cases:
  - name: experiment4
    set: [camera.script=../charlie/experiment4.yaml]
    expect:
      - {action: stop}            # step 2: five, V, five with the left hand unlock (OFF -> ON)
      - {action: forward}         # step 3: right open palm
      - {action: forward_left}    #   round the sofa: left open palm
      - {action: forward}         #   straight on: right open palm
      - {action: forward_right}   #   to the door: left V
      - {action: stop}            #   halt: right closed hand
      - {action: tilt, slots: {degrees: 50}}  # step 4: left V above the neck, rising 10 cm:
      - {action: tilt, slots: {degrees: 55}}  #   2 cm of height = 5 degrees
      - {action: tilt, slots: {degrees: 60}}
      - {action: tilt, slots: {degrees: 65}}
      - {action: tilt, slots: {degrees: 70}}
      - {action: stop}            #   halt: left closed hand
      - {action: turn_left}       # step 5: left one finger
      - {action: stop}            #   halt
      - {action: stop}            # step 6: five, V, five lock (ON -> OFF)
