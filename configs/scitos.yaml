# Seed 001 on a real MetraLabs Scitos G5 with RoboHead: the microphone (seed 001: a webcam's) and
# the keyboard -> pocketsphinx and scitos.gram -> fusion.interpreter -> backend.scitos -> the
# robot's own ROS 2 topics on the DDS domain (ROS_DOMAIN_ID), no ROS installed on this machine:
# rt/cmd_vel (Twist), rt/goal_pose (nav2), rt/head/commanded_state (scitos_drivers' head),
# rt/bumper in, rt/motor_stop out (latched). Replies on the sound device.
#   ROS_DOMAIN_ID=30 MIC=hw:1,0 SCITOS_ROOMS=/var/lib/beckon/rooms.yaml POSE=rt/map_pose \
#     beckon run configs/scitos.yaml
# SCITOS_ROOMS (required) is this robot's rooms file; "this is the X" rewrites it. The interpreter
# and the backend need the pose in the map frame (nav_msgs/Odometry with frame_id map): POSE names
# a localised one, e.g. a relay of amcl's pose. The robot's own rt/odom is in frame odom, which
# both ignore (with a warning): driving works, rooms and goals do not.
beckon: 1
name: scitos
domain: ${ROS_DOMAIN_ID:-0}
clock: realtime
qos:
  beckon/velocity: {liveliness_ms: 500}   # direct driving stops within ~0.5 s if the interpreter dies
instances:
  - name: mic
    plugin: audio.alsa
    params:
      device: ${MIC:-default}
      rate: 16000
      channels: 1
  - name: keyboard
    plugin: text.console                  # typed commands from stdin, and rt/beckon/sentence
  - name: ears
    plugin: speech.pocketsphinx
    params:
      grammar: grammars/scitos.gram
      pronunciations: ["scitos S AY T OW S", "leds EH L IY D Z"]   # not in CMUdict
  - name: grammar
    plugin: intent.grammar
    params: {grammar: grammars/scitos.gram}
  - name: interpreter
    plugin: fusion.interpreter
    params:
      rooms: ${SCITOS_ROOMS}
    remap: {odom: "${POSE:-rt/odom}"}
  - name: base
    plugin: backend.scitos
    remap: {odom: "${POSE:-rt/odom}"}
  - name: voice
    plugin: output.espeak
    params: {output: device}
