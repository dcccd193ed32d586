# The README demo with the team's recordings (../shared/data): real speech (pocketsphinx's
# "go forward" sample, a Speech Commands "go") and real Kinect skeleton clips (MSR Action3D)
# through the TurtleBot simulation (configs/turtlebot-sim.yaml). The pointing is drawn on the
# recorded person's body (MSR Action3D has no pointing). The shipped template database holds
# these clips too: this is a demonstration; `beckon scenario generate` is the evaluation.
#   beckon eval scenario configs/scenarios/demo-shared.yaml --show --plot build/demo
beckon-scenario: 1
deployment: ../turtlebot-sim.yaml
inputs: {audio: recordings, skeleton: camera}
set:
  - gestures.segmentation=clips       # the recorded clips are cut around each gesture
  - fusion.go_distance=1
cases:
  - name: session
    person: ../../../shared/data/skeleton/msr-action3d/a02_s03_e01_skeleton3D.txt
    events:
      - {at: 0.5, speech: ../../../shared/data/speech/pocketsphinx/goforward.raw}
      - {at: 8, skeleton: ../../../shared/data/skeleton/msr-action3d/a02_s03_e01_skeleton3D.txt}  # horizontal arm wave: left
      - {at: 16, speech: ../../../shared/data/speech/gsc/go/2f813234_nohash_1.wav}
      - {at: 17, point: -35}
      - {at: 21, skeleton: ../../../shared/data/skeleton/msr-action3d/a01_s03_e01_skeleton3D.txt}  # high arm wave: stop
    expect:
      - {action: forward, distance: 10}     # the recording says "go forward ten meters"
      - {action: left}
      - {action: go, angle: 35, distance: 1}
      - {action: stop}
