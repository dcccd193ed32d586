# Seed 001 in simulation: the MetraLabs Scitos G5's voice interface on a simulated floor. Typed
# commands (text.console) and spoken ones (audio.file -> speech.pocketsphinx) go through
# scitos.gram (intent.grammar) to fusion.interpreter, which decides with the pose and the known
# rooms; backend.scitos sends velocity, nav2 goals and RoboHead joints over ROS 2 topics;
# backend.navigation_sim stands in for the robot and nav2 (A* on configs/maps/scitos-lab.yaml).
# Replies are spoken by output.espeak (WAV files). "go there" / "go to that door" while pointing
# (a skeleton clip or recording, SCITOS_SKELETON) are grounded by fusion.grounding in the floor's
# objects (worlds/scitos-lab.yaml; the camera on the robot) before the interpreter hears them.
#   bash tools/demo-scitos.sh                       # a spoken-and-typed session (README)
#   SCITOS_COMMANDS=my-session.txt SCITOS_ROOMS=/tmp/rooms.yaml beckon run configs/scitos-sim.yaml
# The rooms file (SCITOS_ROOMS) starts as the floor's rooms (maps/scitos-lab-rooms.yaml) and keeps
# what "this is the X" teaches from one run to the next.
beckon: 1
name: scitos-sim
domain: ${ROS_DOMAIN_ID:-0}
clock: realtime
linger: 2
qos:
  beckon/audio: {reliability: reliable, depth: 1000}   # not one chunk lost, even under replay
instances:
  - name: keyboard
    plugin: text.console
    params:
      file: ${SCITOS_COMMANDS:-scitos-commands.txt}   # relative to this file
      interval: 3
  - name: microphone
    plugin: audio.file
    params:
      input: ${SCITOS_SPEECH:-}   # spoken commands: a folder of WAV files (by name) or a labels .tsv
      gap: 1.0
      rate: 16000
      mono: true
  - name: ears
    plugin: speech.pocketsphinx
    params:
      grammar: grammars/scitos.gram
      pronunciations: ["scitos S AY T OW S", "leds EH L IY D Z"]   # not in CMUdict
    # The simulated robot speaks into WAV files that no microphone hears, so the ears need not be
    # muted while it speaks (under the replay clock, synthesis time would mute them at random).
    remap: {speaking: sim/unheard_speaking}
  - name: grammar
    plugin: intent.grammar
    params: {grammar: grammars/scitos.gram}
  - name: camera
    plugin: skeleton.file
    params: {input: "${SCITOS_SKELETON:-}"}   # empty: no one points
  - name: world
    plugin: world.objects
    params: {file: worlds/scitos-lab.yaml}
  - name: grounding
    plugin: fusion.grounding
    params:
      sensor_pose: [0.2, 0, 0, 0]   # the Kinect on the robot, 0.2 m ahead of its centre
      sensor_on_robot: true
      stop_short: 1.0
    remap: {command: beckon/grounded_intent}   # the interpreter's input
  - name: interpreter
    plugin: fusion.interpreter
    remap: {intent: beckon/grounded_intent}
    params:
      rooms: ${SCITOS_ROOMS:-/tmp/beckon-scitos-sim-rooms.yaml}   # learnt rooms are saved here
      initial_rooms: maps/scitos-lab-rooms.yaml                   # the floor's rooms, for a new file
  - name: base
    plugin: backend.scitos
  - name: robot
    plugin: backend.navigation_sim
    params:
      map: maps/scitos-lab.yaml
      start: [1.0, 4.0, 0]    # in the corridor, facing the kitchen's end
  - name: voice
    plugin: output.espeak
