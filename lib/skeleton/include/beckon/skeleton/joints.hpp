// Reading and writing beckon::msg::Skeleton: joint names and lookups shared by every skeleton
// source and recogniser. Names follow ROS4HRI (hri_msgs/Skeleton2D, lower case) where it has the
// joint, and the Kinect SDK where only a Kinect tracks it; sdk/idl/beckon.idl documents the frame.
#pragma once

#include <array>
#include <cmath>
#include <cstring>
#include <string_view>
#include <vector>

#include "beckon/msgs.hpp"

namespace beckon::skeleton {

// The Kinect v1 joints in the order MSR Action3D files list them (its drawskt.m bone list).
inline constexpr std::array<std::string_view, 20> kKinectJoints = {
    "left_shoulder", "right_shoulder", "neck",       "spine",      "left_hip",   "right_hip",  "hip_center",
    "left_elbow",    "right_elbow",    "left_wrist", "right_wrist", "left_hand", "right_hand", "left_knee",
    "right_knee",    "left_ankle",     "right_ankle", "left_foot", "right_foot", "head"};

struct JointValue {
  double x = 0, y = 0, z = 0;
  double confidence = 0;
  // Tracked with at least min_confidence and with a finite position.
  bool usable(double min_confidence) const {
    return confidence >= min_confidence && std::isfinite(x) && std::isfinite(y) && std::isfinite(z) &&
           std::isfinite(confidence);
  }
};

// The joint called name, or nullptr.
inline const beckon_msg_Joint* find(const beckon_msg_Skeleton& s, std::string_view name) {
  for (std::uint32_t i = 0; i < s.joints._length; ++i)
    if (str(s.joints._buffer[i].name) == name) return &s.joints._buffer[i];
  return nullptr;
}

// The joint called name; confidence 0 when the message does not have it.
inline JointValue joint(const beckon_msg_Skeleton& s, std::string_view name) {
  const beckon_msg_Joint* j = find(s, name);
  if (!j) return {};
  return {j->position.x_, j->position.y_, j->position.z_, j->confidence};
}

// Replace the joints of s with these (names and values in the same order).
inline void assign_joints(beckon_msg_Skeleton& s, const std::vector<std::string_view>& names,
                          const std::vector<JointValue>& values) {
  for (std::uint32_t i = 0; i < s.joints._length; ++i) dds_free(s.joints._buffer[i].name);
  dds_free(s.joints._buffer);
  std::memset(&s.joints, 0, sizeof s.joints);
  const std::size_t n = std::min(names.size(), values.size());
  if (n == 0) return;
  s.joints._buffer = static_cast<beckon_msg_Joint*>(dds_alloc(sizeof(beckon_msg_Joint) * n));  // zeroed
  s.joints._maximum = s.joints._length = static_cast<std::uint32_t>(n);
  s.joints._release = true;
  for (std::size_t i = 0; i < n; ++i) {
    beckon_msg_Joint& j = s.joints._buffer[i];
    assign(j.name, names[i]);
    j.position.x_ = values[i].x;
    j.position.y_ = values[i].y;
    j.position.z_ = values[i].z;
    j.confidence = values[i].confidence;
  }
}

}  // namespace beckon::skeleton
