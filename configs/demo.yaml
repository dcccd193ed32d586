# The bundled demo: typed commands -> keyword intents -> a simulated robot.
#   beckon run configs/demo.yaml                  # realtime, about 12 s, stops by itself
#   beckon run configs/demo.yaml --clock replay   # the same session as fast as possible, deterministic
# Set ROS_DOMAIN_ID to keep the demo off other deployments' DDS domain.
beckon: 1
name: demo
domain: ${ROS_DOMAIN_ID:-0}
clock: realtime
linger: 1.5          # s after the last command, so the robot can finish what it was told
instances:
  - name: console
    plugin: text.console
    params:
      file: demo-commands.txt   # relative to this file
      interval: 1.5
  - name: keywords
    plugin: intent.keywords
  - name: robot
    plugin: backend.diffdrive_sim
    params:
      # Brisker than the defaults so each short motion ends before the next command, 1.5 s later.
      max_linear: 1.0
      max_linear_accel: 2.0
      max_angular_accel: 6.0
      speed: 0.5
      turn_speed: 1.5
