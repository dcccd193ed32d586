# Arm gestures from replayed Kinect skeletons -> gesture.dtw (resting-pose segmentation, the
# shipped MSR Action3D templates) and gesture.pointing (pointing direction, hand zones).
#   beckon run configs/gestures.yaml --clock replay
#   GESTURE_INPUT=my-clips/labels.tsv beckon run configs/gestures.yaml
#   beckon echo humans/bodies/gesture        (in another terminal, realtime clock)
# The default input is the team's shared MSR Action3D recordings (../shared/data); for a live
# camera use skeleton.openni2 instead of skeleton.file.
beckon: 1
name: gestures
domain: ${ROS_DOMAIN_ID:-0}
clock: realtime
linger: 1
instances:
  - name: camera
    plugin: skeleton.file
    params:
      input: ${GESTURE_INPUT:-../../shared/data/skeleton/msr-action3d/a01_s01_e01_skeleton3D.txt}
      gap: 1.0
  - name: gestures
    plugin: gesture.dtw
    params:
      segmentation: rest
      min_confidence: 0.4
  - name: pointing
    plugin: gesture.pointing
