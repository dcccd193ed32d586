// geometry::OrganisedCloud to and from sensor_msgs/PointCloud2 (sdk/idl/ros.idl: ROS 2's exact DDS
// layout), for plugins that publish or read clouds without PCL.
//
// Written clouds have three float32 fields x, y, z at offsets 0, 4 and 8 and a point_step of 16:
// the layout of PCL's PointXYZ (x, y, z and a padding float, so a point is one 16-byte SSE word),
// which pcl::fromROSMsg copies row by row without rearranging and RViz and pcl_ros read as is.
// Twelve bytes would be a quarter smaller on the wire; 16 keeps every point aligned and is what
// ROS's own depth_image_proc and PCL publishers send. The padding bytes are zero.
// row_step = width * 16, little-endian, is_dense false when any point is NaN. Organised clouds
// keep width x height (a depth image's 640 x 480); unorganised ones have height 1.
//
// Reading accepts any point_step, row padding and field order, with x, y and z float32; anything
// else is refused with a CloudError that names what is wrong.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "beckon/geometry/cloud.hpp"
#include "beckon/msgs.hpp"

namespace beckon::cloud {

using PointCloud2 = sensor_msgs_msg_dds__PointCloud2_;

// sensor_msgs/PointField datatypes.
enum class FieldType : std::uint8_t {
  int8 = 1,
  uint8 = 2,
  int16 = 3,
  uint16 = 4,
  int32 = 5,
  uint32 = 6,
  float32 = 7,
  float64 = 8
};

inline constexpr std::uint32_t kPointStep = 16;  // bytes per written point (PCL's PointXYZ)
// The largest cloud read or written: 4096 x 4096 points (16.7 M, 268 MB at 16 bytes a point).
// Past that a header is corrupt or hostile, not a depth camera.
inline constexpr std::uint32_t kMaxWidth = 4096;
inline constexpr std::uint32_t kMaxHeight = 4096;

// A cloud that cannot be converted; what() names the field or size that is wrong.
class CloudError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The cloud as a PointCloud2 of x, y, z float32 (point_step 16), stamped stamp_ns in frame_id.
// Throws CloudError when points.size() != width * height or the cloud exceeds kMaxWidth x
// kMaxHeight.
Sample<PointCloud2> to_pointcloud2(const geometry::OrganisedCloud& cloud, std::string_view frame_id,
                                   std::int64_t stamp_ns);

// The x, y, z of every point, width x height as sent (NaN stays NaN). Throws CloudError when the
// layout is not one it can read: a missing x, y or z field, one that is not float32 or does not
// fit in point_step, big-endian data, row_step < width * point_step, data.size() != row_step *
// height, or a cloud beyond kMaxWidth x kMaxHeight.
geometry::OrganisedCloud from_pointcloud2(const PointCloud2& msg);

}  // namespace beckon::cloud
