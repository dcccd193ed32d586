#include "depth_cloud.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace beckon::cloud_openni2 {

geometry::OrganisedCloud depth_to_cloud(const DepthImage& depth, const Optics& optics) {
  if (depth.stride_bytes < std::size_t{depth.width} * 2)
    throw std::invalid_argument("depth image stride is less than its width");
  geometry::OrganisedCloud cloud;
  cloud.width = depth.width;
  cloud.height = depth.height;
  cloud.points.resize(std::size_t{depth.width} * depth.height);
  if (cloud.points.empty()) return cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const double xz = std::tan(optics.horizontal_fov / 2) * 2;
  const double yz = std::tan(optics.vertical_fov / 2) * 2;
  const double lateral_sign = optics.mirrored ? 1.0 : -1.0;  // y left = -X unmirrored
  const auto* bytes = reinterpret_cast<const unsigned char*>(depth.pixels);
  geometry::Point3f* out = cloud.points.data();
  for (std::uint32_t row = 0; row < depth.height; ++row) {
    const double ny = 0.5 - static_cast<double>(row) / depth.height;
    const unsigned char* line = bytes + row * depth.stride_bytes;
    for (std::uint32_t column = 0; column < depth.width; ++column, ++out) {
      std::uint16_t d = 0;
      std::memcpy(&d, line + 2 * std::size_t{column}, sizeof d);
      if (d == 0) {
        *out = {nan, nan, nan};
        continue;
      }
      const double z = d * depth.metres_per_unit;  // OpenNI Z, metres
      const double nx = static_cast<double>(column) / depth.width - 0.5;
      const double world_x = nx * z * xz;
      const double world_y = ny * z * yz;
      *out = {static_cast<float>(z), static_cast<float>(lateral_sign * world_x),
              static_cast<float>(world_y)};
    }
  }
  return cloud;
}

}  // namespace beckon::cloud_openni2
