// Angles: degrees and radians, and headings wrapped into one turn.
#pragma once

#include <cmath>
#include <numbers>

namespace beckon::geometry {

inline constexpr double kPi = std::numbers::pi;

constexpr double radians(double degrees) { return degrees * kPi / 180.0; }
constexpr double degrees(double radians) { return radians * 180.0 / kPi; }

// The same heading in (-pi, pi] (rad) or (-180, 180] (degrees): a turn by it is never longer
// than half a circle, and half a circle is always +180.
inline double wrap_radians(double rad) {
  const double r = std::remainder(rad, 2 * kPi);
  return r <= -kPi ? r + 2 * kPi : r;
}
inline double wrap_degrees(double deg) {
  const double d = std::remainder(deg, 360.0);
  return d <= -180.0 ? d + 360.0 : d;
}

}  // namespace beckon::geometry
