# Seed 004's Experiment 4 (section 3.4) as cloud.synthetic shows it: unlock with three left-hand
# poses, drive to the entrance (forward, bear left round the sofa, straight on, bear right to the
# door), halt, tilt the camera up to the visitor's face, halt, turn left out of the way, halt, lock.
# A step is `frames` frames (10 per second by default) of one hand; pose: rest lowers it below the
# hips, which ends a partial sequence and lets the same pose count again. zone: neck_to_hips (the
# default) or above_neck; rise_cm raises the hand over the step, offset_cm holds it higher.
steps:
  # Step 2: unlock.
  - {hand: left, pose: five, frames: 6}
  - {hand: left, pose: victory, frames: 6}
  - {hand: left, pose: five, frames: 6}
  - {hand: left, pose: rest, frames: 4}
  # Step 3: to the entrance.
  - {hand: right, pose: five, frames: 6}
  - {hand: right, pose: rest, frames: 4}
  - {hand: left, pose: five, frames: 6}
  - {hand: left, pose: rest, frames: 4}
  - {hand: right, pose: five, frames: 6}
  - {hand: right, pose: rest, frames: 4}
  - {hand: left, pose: victory, frames: 6}
  - {hand: left, pose: rest, frames: 4}
  - {hand: right, pose: closed, frames: 6}
  - {hand: right, pose: rest, frames: 4}
  # Step 4: tilt the camera, the V sign above the neck rising 11 cm (5 whole steps of 2 cm, 5
  # degrees each; the top half a step from a boundary, so the last step does not hang on jitter), halt.
  - {hand: left, pose: victory, zone: above_neck, frames: 6}
  - {hand: left, pose: victory, zone: above_neck, frames: 21, rise_cm: 11}
  - {hand: left, pose: victory, zone: above_neck, frames: 3, offset_cm: 11}
  - {hand: left, pose: closed, zone: above_neck, frames: 6}
  - {hand: left, pose: rest, frames: 4}
  # Step 5: turn left out of the way, halt.
  - {hand: left, pose: one, frames: 6}
  - {hand: left, pose: closed, frames: 6}
  - {hand: left, pose: rest, frames: 4}
  # Step 6: lock.
  - {hand: left, pose: five, frames: 6}
  - {hand: left, pose: victory, frames: 6}
  - {hand: left, pose: five, frames: 6}
  - {hand: left, pose: rest, frames: 4}
