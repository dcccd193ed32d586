# Seed 000 on a real TurtleBot (3 burger by default; TURTLEBOT_MODEL=waffle|turtlebot4|kobuki):
# the Kinect's microphones and its skeleton tracker (OpenNI2 + NiTE2) -> speech and gestures ->
# fusion.integrator -> backend.turtlebot -> the robot's own ROS 2 topics on the DDS domain
# (ROS_DOMAIN_ID), no ROS installed on this machine.
#   ROS_DOMAIN_ID=30 MIC=hw:1,0 beckon run configs/turtlebot.yaml
# TurtleBot3 on Jazzy (enable_stamped_cmd_vel): --set base.stamped=true and remap
# cmd_vel_stamped to rt/cmd_vel (see plugins/backends/turtlebot/README.md); Kobuki listens on
# rt/commands/velocity. Without a sound card or camera the sources say what is missing.
beckon: 1
name: turtlebot
domain: ${ROS_DOMAIN_ID:-0}
clock: realtime
qos:
  beckon/command: {liveliness_ms: 500}   # the robot stops within ~0.5 s if fusion dies
instances:
  - name: mic
    plugin: audio.alsa
    params:
      device: ${MIC:-default}
      rate: 16000
      channels: ${MIC_CHANNELS:-4}     # the Kinect v1's array, for the speaker's direction
  - name: where
    plugin: audio.direction
  - name: ears
    plugin: speech.pocketsphinx
    params: {grammar: grammars/turtlebot.gram}
  - name: grammar
    plugin: intent.grammar
    params: {grammar: grammars/turtlebot.gram}
  - name: camera
    plugin: skeleton.openni2          # waits for NiTE2 and the camera, saying what is missing
  - name: gestures
    plugin: gesture.dtw
  - name: pointing
    plugin: gesture.pointing
  - name: fusion
    plugin: fusion.integrator
  - name: base
    plugin: backend.turtlebot
    params: {model: "${TURTLEBOT_MODEL:-burger}"}
  - name: voice
    plugin: output.espeak
    params: {output: device}
