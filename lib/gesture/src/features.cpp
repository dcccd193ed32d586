#include "beckon/gesture/features.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace beckon::gesture {
using namespace skeleton;  // frames and joints

namespace {

float distance(const JointSample& a, const JointSample& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}

bool at_zero(const JointSample& s) { return s.x == 0 && s.y == 0 && s.z == 0; }

bool good(const JointSample& s, float min_confidence) {
  return s.confidence > 0 && s.confidence >= min_confidence && !at_zero(s);
}

float median(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The joint's positions over the clip with its missing frames filled: interpolated between the
// good frames around a gap (a hand moving through a gap keeps moving), held before the first
// and after the last. Empty when the joint is never good.
std::vector<JointSample> track(const std::vector<const SkeletonFrame*>& frames, int joint, float min_confidence) {
  const auto j = static_cast<std::size_t>(joint);
  const std::size_t n = frames.size();
  std::vector<std::size_t> known;
  for (std::size_t i = 0; i < n; ++i)
    if (good((*frames[i])[j], min_confidence)) known.push_back(i);
  if (known.empty()) return {};
  std::vector<JointSample> out(n);
  for (std::size_t i = 0; i <= known.front(); ++i) out[i] = (*frames[known.front()])[j];
  for (std::size_t k = 0; k + 1 < known.size(); ++k) {
    const std::size_t a = known[k], b = known[k + 1];
    const JointSample &pa = (*frames[a])[j], &pb = (*frames[b])[j];
    for (std::size_t i = a; i < b; ++i) {
      const float t = static_cast<float>(i - a) / static_cast<float>(b - a);
      out[i] = {pa.x + t * (pb.x - pa.x), pa.y + t * (pb.y - pa.y), pa.z + t * (pb.z - pa.z), 1};
    }
  }
  for (std::size_t i = known.back(); i < n; ++i) out[i] = (*frames[known.back()])[j];
  return out;
}

}  // namespace

Sequence features(const std::vector<SkeletonFrame>& all_frames, const FeatureOptions& options) {
  std::vector<std::pair<int, float>> joints;  // joint, weight
  for (const int j : {left_hand, right_hand}) joints.emplace_back(j, 1.0f);
  if (options.set != FeatureSet::hands)
    for (const int j : {left_elbow, right_elbow}) joints.emplace_back(j, 1.0f);
  if (options.set == FeatureSet::arms || options.set == FeatureSet::body)
    for (const int j : {left_wrist, right_wrist}) joints.emplace_back(j, 1.0f);
  if (options.set == FeatureSet::body)
    for (const int j : {head, spine, hip_center, left_hip, right_hip, left_knee, right_knee, left_ankle, right_ankle,
                        left_foot, right_foot})
      joints.emplace_back(j, 1.0f);
  else if (options.leg_weight > 0)
    for (const int j : {left_knee, right_knee, left_ankle, right_ankle}) joints.emplace_back(j, options.leg_weight);

  // Frames in which nothing is tracked (the Kinect writes zeros) say nothing about the gesture.
  std::vector<const SkeletonFrame*> frames;
  for (const SkeletonFrame& f : all_frames)
    if (std::any_of(f.begin(), f.end(), [](const JointSample& s) { return good(s, 0); })) frames.push_back(&f);
  if (frames.empty()) throw SkeletonFileError("a clip with no tracked frame has no gesture");
  const std::size_t count = frames.size();

  // Scale: the median shoulder width over the frames where both shoulders are good (one bad
  // frame must not blow a gesture up).
  std::vector<float> widths;
  for (const SkeletonFrame* f : frames)
    if (good((*f)[left_shoulder], options.min_confidence) && good((*f)[right_shoulder], options.min_confidence))
      widths.push_back(distance((*f)[left_shoulder], (*f)[right_shoulder]));
  // Shoulders are seldom both confident at once in some recordings; their inferred positions
  // still give a usable scale.
  if (widths.empty())
    for (const SkeletonFrame* f : frames) widths.push_back(distance((*f)[left_shoulder], (*f)[right_shoulder]));
  const float width = median(std::move(widths));
  if (!(width > 1e-4f)) throw SkeletonFileError("shoulder width is zero: cannot scale the gesture");

  // The origin joint's track; the sensor's raw guesses when it is never good (better than none).
  std::vector<JointSample> origin = track(frames, options.origin, options.min_confidence);
  if (origin.empty())
    for (const SkeletonFrame* f : frames) origin.push_back((*f)[static_cast<std::size_t>(options.origin)]);
  if (!options.follow_origin) {
    std::vector<float> xs, ys, zs;
    for (const JointSample& o : origin) xs.push_back(o.x), ys.push_back(o.y), zs.push_back(o.z);
    const JointSample fixed{median(std::move(xs)), median(std::move(ys)), median(std::move(zs)), 1};
    std::fill(origin.begin(), origin.end(), fixed);
  }

  const std::size_t dims = joints.size() * 3;
  std::vector<float> values(count * dims);
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const auto [joint, weight] = joints[k];
    const std::vector<JointSample> path = track(frames, joint, options.min_confidence);
    for (std::size_t i = 0; i < count; ++i) {
      const JointSample& p = path.empty() ? origin[i] : path[i];
      float* v = values.data() + i * dims + k * 3;
      v[0] = weight * (p.x - origin[i].x) / width;
      v[1] = weight * (p.y - origin[i].y) / width;
      v[2] = weight * (p.z - origin[i].z) / width;
    }
  }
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
