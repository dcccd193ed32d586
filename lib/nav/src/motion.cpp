#include "beckon/nav/motion.hpp"

#include <algorithm>
#include <cmath>

namespace beckon::nav {

double ramp(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

geometry::Pose2D drive(const geometry::Pose2D& pose, double linear, double angular, double dt) {
  geometry::Pose2D next = pose;
  const double turned = angular * dt;
  if (std::fabs(turned) < 1e-12) {
    next.x += linear * dt * std::cos(pose.yaw);
    next.y += linear * dt * std::sin(pose.yaw);
  } else {
    const double radius = linear / angular;
    next.x += radius * (std::sin(pose.yaw + turned) - std::sin(pose.yaw));
    next.y -= radius * (std::cos(pose.yaw + turned) - std::cos(pose.yaw));
  }
  next.yaw = geometry::wrap_radians(pose.yaw + turned);
  return next;
}

double stopping_speed(double remaining, double accel) { return std::sqrt(2 * accel * std::max(remaining, 0.0)); }

double braking_speed(double remaining, double accel, double dt) {
  if (remaining <= 0) return 0;
  // With v = (k + f) a dt the distance covered is a dt^2 (k + 1)(k/2 + f), so k and f follow in
  // closed form from remaining in units of a dt^2.
  const double steps = remaining / (accel * dt * dt);
  const double k = std::floor((std::sqrt(8 * steps + 1) - 1) / 2);
  const double f = std::clamp(steps / (k + 1) - k / 2, 0.0, 1.0);
  return (k + f) * accel * dt;
}

}  // namespace beckon::nav
