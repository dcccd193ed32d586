# Seed 004's state machine (Figure 16) with Table 7's commands, for fusion.handsequence.
# Poses: closed (0 fingers), one, victory (2, the V sign), five (open palm). Zones (lib/pointing): above_neck,
# neck_to_hips (the commands), any (either of those); a hand below the hips rests and never counts.
# The first state is the initial one; from "*" means every state but the initial one.
# Actions are Charlie commands (backend.charlie): stop = 0, forward = 1 191, forward_left =
# 5 63 191, forward_right = 5 191 63, turn_left = 6, turn_right = 7; the TILT state tilts the
# camera (35 x) with the left hand's height. ON is the seed's "ON (Halt)", kept by the host side.
reset_s: 10
states:
  - OFF
  - ON
  - FORWARD
  - FORWARD_LEFT
  - FORWARD_RIGHT
  - TURN_LEFT
  - TURN_RIGHT
  - name: TILT
    # 2 cm of hand height = 5 degrees of camera, within 135 degrees (seed 004, section 3.4).
    tilt: {hand: left, pose: victory, zone: above_neck, cm_per_step: 2, degrees_per_step: 5, max_degrees: 135, start_degrees: 45, reverse_hysteresis: 0.25}
transitions:
  # Unlocking and locking: the same three left-hand poses (Experiment 4, steps 2 and 6).
  - {from: OFF, hand: left, zone: neck_to_hips, sequence: [five, victory, five], to: ON, action: stop}
  - {from: ON, hand: left, zone: neck_to_hips, sequence: [five, victory, five], to: OFF, action: stop}
  # A closed hand halts from any state (Figure 16): either hand, above the neck or between neck and hips.
  - {from: "*", hand: any, zone: any, sequence: [closed], to: ON, action: stop}
  # The right hand's open palm drives forward ("fingers up", section 3.4).
  - {from: [ON, FORWARD_LEFT, FORWARD_RIGHT, TURN_LEFT, TURN_RIGHT], hand: right, zone: neck_to_hips, sequence: [five], to: FORWARD, action: forward}
  # While driving, the left hand steers: open palm left, V sign right.
  - {from: [FORWARD, FORWARD_RIGHT], hand: left, zone: neck_to_hips, sequence: [five], to: FORWARD_LEFT, action: forward_left}
  - {from: [FORWARD, FORWARD_LEFT], hand: left, zone: neck_to_hips, sequence: [victory], to: FORWARD_RIGHT, action: forward_right}
  # From a halt, one finger of the hand on that side turns on the spot.
  - {from: ON, hand: left, zone: neck_to_hips, sequence: [one], to: TURN_LEFT, action: turn_left}
  - {from: ON, hand: right, zone: neck_to_hips, sequence: [one], to: TURN_RIGHT, action: turn_right}
  # The V sign above the neck, from a halt, tilts the camera with the hand's height.
  - {from: ON, hand: left, zone: above_neck, sequence: [victory], to: TILT}
