// Planar poses in ROS messages: a heading as a yaw quaternion, a pose from nav_msgs/Odometry.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "beckon/geometry/pose.hpp"
#include "beckon/msgs.hpp"

namespace beckon::geometry {

// A planar heading as a ROS quaternion (rotation about z), and back (ZYX yaw of any non-zero
// quaternion, unit or not; NaN for a zero one).
inline geometry_msgs_msg_dds__Quaternion_ yaw_quaternion(double yaw) { return {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)}; }
inline double yaw_of(const geometry_msgs_msg_dds__Quaternion_& q) {
  if (q.x_ == 0 && q.y_ == 0 && q.z_ == 0 && q.w_ == 0) return std::nan("");
  // This form of the ZYX yaw does not change when the quaternion is scaled.
  return std::atan2(2 * (q.w_ * q.z_ + q.x_ * q.y_), q.w_ * q.w_ + q.x_ * q.x_ - q.y_ * q.y_ - q.z_ * q.z_);
}

// A robot's planar pose from nav_msgs/Odometry in frame `frame`; nothing when the sample is in
// another frame (odometry drifts from the map), not finite or has a zero quaternion, and `why`
// then says which.
inline std::optional<Pose2D> planar_pose(const nav_msgs_msg_dds__Odometry_& o, std::string_view frame,
                                         std::string* why = nullptr) {
  const auto fail = [&](std::string reason) -> std::optional<Pose2D> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  if (str(o.header_.frame_id_) != frame)
    return fail("frame '" + std::string(str(o.header_.frame_id_)) + "' is not '" + std::string(frame) + "'");
  const auto& p = o.pose_.pose_.position_;
  const double yaw = yaw_of(o.pose_.pose_.orientation_);
  if (!std::isfinite(p.x_) || !std::isfinite(p.y_) || !std::isfinite(yaw)) return fail("non-finite pose or zero quaternion");
  return Pose2D{p.x_, p.y_, yaw};
}

}  // namespace beckon::geometry
