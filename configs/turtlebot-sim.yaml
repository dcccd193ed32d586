# Seed 000 end to end, in simulation: spoken commands (recordings) and Kinect skeleton clips ->
# speech.pocketsphinx + intent.grammar and gesture.dtw + gesture.pointing -> fusion.integrator
# (primary and complementary integration) -> backend.turtlebot -> ROS 2 rt/cmd_vel ->
# backend.diffdrive_sim, which answers on rt/odom like a TurtleBot3 burger would.
#   beckon run configs/turtlebot-sim.yaml --clock replay
#   SPEECH_INPUT=cmds/labels.tsv GESTURE_INPUT=clips/ beckon run configs/turtlebot-sim.yaml
# Defaults: the team's shared recordings (../shared/data): a spoken "stop"-free "go forward" and
# an MSR Action3D "horizontal arm wave" (= left). Either input may be empty ("") to leave it out.
beckon: 1
name: turtlebot-sim
domain: ${ROS_DOMAIN_ID:-0}
clock: realtime
linger: 25           # s after the inputs end: a 2 m drive at the burger's cruise 0.15 m/s, after the 3 s window
qos:
  beckon/audio: {reliability: reliable, depth: 1000}
instances:
  - name: recordings
    plugin: audio.file
    params:
      input: ${SPEECH_INPUT:-../../shared/data/speech/pocketsphinx/goforward.raw}
      rate: 16000
      mono: true
  - name: ears
    plugin: speech.pocketsphinx
    params: {grammar: grammars/turtlebot.gram}
  - name: grammar
    plugin: intent.grammar
    params: {grammar: grammars/turtlebot.gram}
  - name: camera
    plugin: skeleton.file
    params:
      input: ${GESTURE_INPUT:-../../shared/data/skeleton/msr-action3d/a02_s09_e01_skeleton3D.txt}
  - name: gestures
    plugin: gesture.dtw
  - name: pointing
    plugin: gesture.pointing
  - name: fusion
    plugin: fusion.integrator
  - name: base
    plugin: backend.turtlebot
    params: {model: burger}
  - name: robot
    plugin: backend.diffdrive_sim
    params: {max_linear: 0.22, max_angular: 2.84, max_linear_accel: 1.0, max_angular_accel: 3.0}
    remap: {intent: sim/unused_intent}   # driven over rt/cmd_vel only, as a real TurtleBot is
