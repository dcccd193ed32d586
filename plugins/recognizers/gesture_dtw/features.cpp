#include "features.hpp"

#include <algorithm>
#include <cmath>

namespace beckon::gesture {

namespace {
float distance(const JointSample& a, const JointSample& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}
}  // namespace

Sequence features(const std::vector<SkeletonFrame>& frames, const FeatureOptions& options) {
  std::vector<int> joints = {left_hand, right_hand};
  if (options.set != FeatureSet::hands) joints.insert(joints.end(), {left_elbow, right_elbow});
  if (options.set == FeatureSet::arms || options.set == FeatureSet::body)
    joints.insert(joints.end(), {left_wrist, right_wrist});
  if (options.set == FeatureSet::body)
    joints.insert(joints.end(), {head, spine, hip_center, left_hip, right_hip, left_knee, right_knee, left_ankle,
                                 right_ankle, left_foot, right_foot});
  // Scale: the median shoulder width over the frames where both shoulders are good (one bad
  // frame must not blow a gesture up).
  if (frames.empty()) throw SkeletonFileError("an empty clip has no gesture");
  std::vector<float> widths;
  for (const SkeletonFrame& f : frames)
    if (f[left_shoulder].confidence >= options.min_confidence && f[right_shoulder].confidence >= options.min_confidence)
      widths.push_back(distance(f[left_shoulder], f[right_shoulder]));
  // Shoulders are seldom both confident at once in some recordings; their inferred positions
  // still give a usable scale.
  if (widths.empty())
    for (const SkeletonFrame& f : frames) widths.push_back(distance(f[left_shoulder], f[right_shoulder]));
  std::nth_element(widths.begin(), widths.begin() + static_cast<std::ptrdiff_t>(widths.size() / 2), widths.end());
  const float width = widths[widths.size() / 2];
  if (!(width > 1e-4f)) throw SkeletonFileError("shoulder width is zero: cannot scale the gesture");

  std::vector<JointSample> last(joint_count);  // last good sample of each joint (origin = 0)
  std::vector<bool> seen(joint_count, false);
  std::vector<float> values;
  values.reserve(frames.size() * joints.size() * 3);
  for (const SkeletonFrame& f : frames) {
    for (int j = 0; j < joint_count; ++j)
      if (f[static_cast<std::size_t>(j)].confidence >= options.min_confidence) {
        last[static_cast<std::size_t>(j)] = f[static_cast<std::size_t>(j)];
        seen[static_cast<std::size_t>(j)] = true;
      }
    const auto o = static_cast<std::size_t>(options.origin);
    const JointSample origin = seen[o] ? last[o] : f[o];
    for (const int j : joints) {
      const JointSample& p = seen[static_cast<std::size_t>(j)] ? last[static_cast<std::size_t>(j)] : origin;
      values.push_back((p.x - origin.x) / width);
      values.push_back((p.y - origin.y) / width);
      values.push_back((p.z - origin.z) / width);
    }
  }
  const std::size_t dims = joints.size() * 3, count = frames.size();
  if (options.center) {
    for (std::size_t k = 0; k < dims; ++k) {
      double mean = 0;
      for (std::size_t i = 0; i < count; ++i) mean += values[i * dims + k];
      mean /= static_cast<double>(count);
      for (std::size_t i = 0; i < count; ++i) values[i * dims + k] -= static_cast<float>(mean);
    }
  }
  if (options.velocity_weight > 0) {
    std::vector<float> with(count * dims * 2);
    for (std::size_t i = 0; i < count; ++i)
      for (std::size_t k = 0; k < dims; ++k) {
        with[i * 2 * dims + k] = values[i * dims + k];
        const std::size_t prev = i == 0 ? 0 : i - 1;
        with[i * 2 * dims + dims + k] = options.velocity_weight * (values[i * dims + k] - values[prev * dims + k]);
      }
    return Sequence(dims * 2, std::move(with));
  }
  return Sequence(dims, std::move(values));
}

}  // namespace beckon::gesture
