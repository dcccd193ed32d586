# Seed 003's deictic grounding on the simulated TurtleBot: spoken commands (recordings, or
# espeak-ng in the scenario) and skeleton clips -> speech.pocketsphinx + intent.grammar with
# configs/grammars/deictic.gram, world.objects (configs/worlds/deictic-room.yaml) ->
# fusion.grounding (which object is meant: pointing interest over the words, the words' class,
# colour, side and order; asks through output.espeak when it cannot tell) -> backend.turtlebot
# ("go" = turn, then drive) -> backend.diffdrive_sim.
#   beckon eval scenario configs/scenarios/deictic.yaml --plot build/deictic
#   SPEECH_INPUT=words.wav GESTURE_INPUT=clip.jsonl beckon run configs/deictic-sim.yaml
beckon: 1
name: deictic-sim
domain: ${ROS_DOMAIN_ID:-0}
clock: realtime
linger: 30           # s after the inputs end: a 3 m drive at the burger's 0.15 m/s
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
    params: {grammar: grammars/deictic.gram}
  - name: grammar
    plugin: intent.grammar
    params: {grammar: grammars/deictic.gram}
  - name: camera
    plugin: skeleton.file
    params:
      input: ${GESTURE_INPUT:-../../shared/data/skeleton/msr-action3d/a02_s09_e01_skeleton3D.txt}
  - name: world
    plugin: world.objects
    params: {file: worlds/deictic-room.yaml}
  - name: grounding
    plugin: fusion.grounding
    params: {sensor_pose: [0, 0, 0, 0], stop_short: 0.5}
  - name: voice
    plugin: output.espeak
  - name: base
    plugin: backend.turtlebot
    params: {model: burger}
  - name: robot
    plugin: backend.diffdrive_sim
    params: {max_linear: 0.22, max_angular: 2.84, max_linear_accel: 1.0, max_angular_accel: 3.0}
    remap: {intent: sim/unused_intent}   # driven over rt/cmd_vel only, as a real TurtleBot is
