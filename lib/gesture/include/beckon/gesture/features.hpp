// Gesture features from skeleton frames (seed 000, reworked for issue 4): arm (and, weighted
// lower, leg) joint positions over the median shoulder width, minus their mean over the clip, so
// the same gesture by a tall or short person, near or far, gives the same numbers. No mirroring:
// left and right differ. Measured on MSR Action3D in docs/results.md.
#pragma once

#include <vector>

#include "beckon/gesture/dtw.hpp"
#include "beckon/skeleton/msr_action3d.hpp"

namespace beckon::gesture {

enum class FeatureSet { hands, hands_elbows, arms, body };

struct FeatureOptions {
  FeatureSet set = FeatureSet::arms;  // best of hands / +elbows / +wrists / body on MSR Action3D
  // Knees and ankles appended to the hands / hands_elbows / arms sets with this weight (0: none;
  // `body` has every joint at weight 1): bend, kicks and jogging differ mostly in the legs, but
  // at full weight they drown the arms.
  float leg_weight = 0.5f;
  // Positions are taken relative to this joint: its median position over the clip, or, with
  // follow_origin, its position in each frame (seed 000). Following it removes the trunk's own
  // motion, which is what tells a bend, a kick or jogging apart. With `center` the clip-median
  // origin cancels out entirely.
  skeleton::MsrJoint origin = skeleton::spine;
  bool follow_origin = false;
  // A joint is missing in a frame when its confidence is 0 (not tracked, as on the skeleton bus),
  // below min_confidence, or its position is exactly (0, 0, 0) (what the Kinect writes for an
  // untracked joint). Missing positions are interpolated linearly between the neighbouring good
  // frames and held before the first / after the last. The default keeps the sensor's inferred
  // (low-confidence) positions: on MSR Action3D they beat interpolation.
  float min_confidence = 0;
  float velocity_weight = 0;  // > 0: append the frame-to-frame change, times this
  bool center = true;         // subtract each value's mean over the clip (posture offsets)
};

// One frame of features per tracked skeleton frame: frames with no joint tracked at all carry no
// information and are dropped. A joint never good in the clip is placed at the origin (so it
// adds nothing once centred). A clip with no tracked frame, or with no shoulder width at all, is
// refused (SkeletonFileError).
Sequence features(const std::vector<skeleton::SkeletonFrame>& frames, const FeatureOptions& options = {});

}  // namespace beckon::gesture
