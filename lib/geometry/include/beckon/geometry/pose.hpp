// A robot's pose on the floor.
#pragma once

#include <cmath>

#include "beckon/geometry/angles.hpp"

namespace beckon::geometry {

// Position (m) and heading (rad, counter-clockwise from +x) in some planar frame.
struct Pose2D {
  double x = 0;
  double y = 0;
  double yaw = 0;
};

// The point `ahead` m in front of the pose and `left` m to its left, in the pose's frame: the
// pose composed with the offset rotated by its yaw. The heading is the pose's.
inline Pose2D compose(const Pose2D& pose, double ahead, double left) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  return {pose.x + c * ahead - s * left, pose.y + s * ahead + c * left, pose.yaw};
}

}  // namespace beckon::geometry
