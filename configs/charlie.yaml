# Seed 004's Charlie deployment with a Kinect v1 and the real robot: skeletons and depth clouds
# from OpenNI2 (NiTE2 for the skeleton) -> gesture.handpose -> fusion.handsequence ->
# backend.charlie over the robot's WebSocket API. Set the robot's address:
#   beckon run configs/charlie.yaml --set robot.url=ws://charlie.local:8765/
beckon: 1
clock: realtime
instances:
  - name: skeletons
    plugin: skeleton.openni2
  - name: depth
    plugin: cloud.openni2
  - name: hands
    plugin: gesture.handpose  # train your own: beckon handpose train (plugin README)
  - name: sequences
    plugin: fusion.handsequence
  - name: robot
    plugin: backend.charlie
    params: {url: "ws://192.168.1.20:8765/"}
