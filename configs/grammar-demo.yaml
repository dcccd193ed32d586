# Typed commands -> a JSGF grammar -> a simulated robot. The same grammar would parse the words
# of a speech recogniser, so typed and spoken commands give the same intents.
#   beckon run configs/grammar-demo.yaml --clock replay
#   beckon grammar parse --config configs/grammar-demo.yaml "go forward ten meters"
# "go to the kitchen" is not in this grammar: the robot asks "Again, please." on rt/beckon/say.
beckon: 1
name: grammar-demo
domain: ${ROS_DOMAIN_ID:-0}
clock: realtime
linger: 1.5          # s after the last command, so the robot can finish what it was told
instances:
  - name: console
    plugin: text.console
    params:
      file: grammar-demo-commands.txt   # relative to this file
      interval: 1.5
  - name: grammar
    plugin: intent.grammar
    params:
      grammar: grammars/diffdrive.gram  # relative to this file
  - name: robot
    plugin: backend.diffdrive_sim
    params:
      # Brisker than the defaults so each short motion ends before the next command, 1.5 s later.
      max_linear: 1.0
      max_linear_accel: 2.0
      max_angular_accel: 6.0
      speed: 0.5
      turn_speed: 1.5
