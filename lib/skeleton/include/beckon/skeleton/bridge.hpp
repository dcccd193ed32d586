// beckon::msg::Skeleton <-> the Kinect v1 joint array the features work on. Joints a source
// does not track (a ROS4HRI pose estimator has no hands or spine) are derived from the nearest
// ones it has; non-finite values count as untracked, so they never reach the features.
#pragma once

#include <cmath>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "beckon/recording/recording.hpp"
#include "beckon/skeleton/joints.hpp"
#include "beckon/skeleton/msr_action3d.hpp"

namespace beckon::skeleton {

inline SkeletonFrame frame_of(const beckon_msg_Skeleton& msg) {
  SkeletonFrame f{};
  for (std::size_t j = 0; j < skeleton::kKinectJoints.size(); ++j) {
    const skeleton::JointValue v = skeleton::joint(msg, skeleton::kKinectJoints[j]);
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) || !std::isfinite(v.confidence)) continue;
    f[j] = {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z),
            static_cast<float>(std::clamp(v.confidence, 0.0, 1.0))};
  }
  const auto mean = [](const JointSample& a, const JointSample& b) {
    return JointSample{(a.x + b.x) / 2, (a.y + b.y) / 2, (a.z + b.z) / 2, std::min(a.confidence, b.confidence)};
  };
  const auto fill = [&](MsrJoint missing, const JointSample& from) {
    if (f[missing].confidence <= 0 && from.confidence > 0) f[missing] = from;
  };
  fill(left_hand, f[left_wrist]);
  fill(right_hand, f[right_wrist]);
  fill(hip_center, mean(f[left_hip], f[right_hip]));
  fill(shoulder_center, mean(f[left_shoulder], f[right_shoulder]));
  fill(spine, mean(f[shoulder_center], f[hip_center]));
  if (f[head].confidence <= 0) {
    const skeleton::JointValue nose = skeleton::joint(msg, "nose");
    if (nose.usable(1e-6)) f[head] = {float(nose.x), float(nose.y), float(nose.z), float(nose.confidence)};
  }
  return f;
}

inline void fill_joints(beckon_msg_Skeleton& msg, const SkeletonFrame& f) {
  std::vector<std::string_view> names(skeleton::kKinectJoints.begin(), skeleton::kKinectJoints.end());
  std::vector<skeleton::JointValue> values;
  values.reserve(names.size());
  for (const JointSample& j : f) values.push_back({j.x, j.y, j.z, j.confidence});
  skeleton::assign_joints(msg, names, values);
}

// One Skeleton sample of a recording: the frame, when it was seen (ns) and the clip it belongs
// to (replayed sets and scenarios mark their clips; live recordings leave clip_id empty).
struct RecordedSkeleton {
  SkeletonFrame frame;
  std::int64_t t_ns = 0;
  std::string clip_id, label;
  bool end_of_clip = false;
};

// The Skeleton samples of a beckon recording; other samples are skipped. Throws
// recording::RecordingError naming the file and line.
inline std::vector<RecordedSkeleton> recorded_skeleton_samples(const std::filesystem::path& file) {
  recording::Reader reader(file);
  std::vector<RecordedSkeleton> out;
  while (const auto s = reader.next()) {
    if (s->type != MsgTraits<beckon_msg_Skeleton>::name) continue;
    Sample<beckon_msg_Skeleton> msg;
    try {
      type_support_of<beckon_msg_Skeleton>().from_json(s->data, msg.get());
    } catch (const JsonError& e) {
      throw recording::RecordingError(file.string() + ":" + std::to_string(s->line) + ": " + e.what());
    }
    out.push_back({frame_of(*msg), s->t_ns, std::string(str(msg->clip_id)), std::string(str(msg->label)),
                   msg->end_of_clip});
  }
  if (out.empty()) throw recording::RecordingError(file.string() + ": the recording holds no Skeleton samples");
  return out;
}

// The same, as frames with their recorded times (ns).
inline std::vector<std::pair<SkeletonFrame, std::int64_t>> recorded_skeletons(const std::filesystem::path& file) {
  std::vector<std::pair<SkeletonFrame, std::int64_t>> out;
  for (const RecordedSkeleton& r : recorded_skeleton_samples(file)) out.emplace_back(r.frame, r.t_ns);
  return out;
}

}  // namespace beckon::skeleton
