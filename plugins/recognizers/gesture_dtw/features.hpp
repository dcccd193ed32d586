// Gesture features from skeleton frames (seed 000): hand (and optionally elbow) positions
// relative to a body joint, divided by the shoulder width, so the same gesture by a tall or
// short person, near or far, gives the same numbers. No mirroring: left and right differ.
#pragma once

#include <vector>

#include "dtw.hpp"
#include "msr_action3d.hpp"

namespace beckon::gesture {

enum class FeatureSet { hands, hands_elbows, arms, body };

struct FeatureOptions {
  FeatureSet set = FeatureSet::arms;  // best of hands / +elbows / +wrists / body on MSR Action3D
  // The spine moves least with the arms: 75.3 % on MSR Action3D against 71.8 % for seed 000's
  // shoulder centre and 69.8 % for the head (docs/results.md).
  MsrJoint origin = spine;
  float min_confidence = 0.5f;  // joints below it keep their last good position
  float velocity_weight = 0;     // > 0: append the frame-to-frame change, times this
  bool center = true;            // subtract each value's mean over the clip (posture offsets)
};

// One frame of features per skeleton frame. A joint that is never good in the clip is placed
// at the origin; an empty clip, or one with no shoulder width at all, is refused
// (SkeletonFileError).
Sequence features(const std::vector<SkeletonFrame>& frames, const FeatureOptions& options = {});

}  // namespace beckon::gesture
