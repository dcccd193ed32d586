// A point cloud as plain data, for code that must not see PCL (lib/handpose keeps PCL inside its
// sources). Organised like a depth image: row-major, width x height, a missing depth is NaN.
// Frame: the skeleton's sensor frame (REP 103): x ahead of the sensor, y to its left, z up, metres.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace beckon::geometry {

struct Point3f {
  float x = 0, y = 0, z = 0;
  bool operator==(const Point3f&) const = default;
};

inline bool finite(const Point3f& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

struct OrganisedCloud {
  std::uint32_t width = 0;
  std::uint32_t height = 0;     // 1 for an unorganised cloud
  std::vector<Point3f> points;  // width x height, row by row; NaN where nothing was seen

  Point3f& at(std::uint32_t column, std::uint32_t row) { return points[row * width + column]; }
  const Point3f& at(std::uint32_t column, std::uint32_t row) const {
    return points[row * width + column];
  }
  std::size_t finite_count() const {
    std::size_t n = 0;
    for (const Point3f& p : points) n += finite(p) ? 1 : 0;
    return n;
  }
};

}  // namespace beckon::geometry
