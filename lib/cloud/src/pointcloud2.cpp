#include "beckon/cloud/pointcloud2.hpp"

#include <array>
#include <bit>
#include <cstring>
#include <string>

namespace beckon::cloud {
namespace {

static_assert(std::endian::native == std::endian::little,
              "PointCloud2 data is written little-endian (is_bigendian false)");
static_assert(sizeof(geometry::Point3f) == 12);

constexpr std::array<const char*, 3> kAxes = {"x", "y", "z"};

const char* type_name(std::uint8_t datatype) {
  switch (datatype) {
    case 1:
      return "INT8";
    case 2:
      return "UINT8";
    case 3:
      return "INT16";
    case 4:
      return "UINT16";
    case 5:
      return "INT32";
    case 6:
      return "UINT32";
    case 7:
      return "FLOAT32";
    case 8:
      return "FLOAT64";
    default:
      return "unknown";
  }
}

std::string size_text(std::uint64_t width, std::uint64_t height) {
  return std::to_string(width) + " x " + std::to_string(height);
}

void check_size(std::uint64_t width, std::uint64_t height, const char* what) {
  if (width > kMaxWidth || height > kMaxHeight)
    throw CloudError(std::string(what) + " of " + size_text(width, height) +
                     " points is beyond the largest accepted, " + size_text(kMaxWidth, kMaxHeight));
}

}  // namespace

Sample<PointCloud2> to_pointcloud2(const geometry::OrganisedCloud& cloud, std::string_view frame_id,
                                   std::int64_t stamp_ns) {
  check_size(cloud.width, cloud.height, "a cloud");
  const std::size_t n = std::size_t{cloud.width} * cloud.height;
  if (cloud.points.size() != n)
    throw CloudError("a cloud of " + size_text(cloud.width, cloud.height) + " has " +
                     std::to_string(cloud.points.size()) + " points, not " + std::to_string(n));
  Sample<PointCloud2> msg;
  set_stamp(msg->header_, stamp_ns, frame_id);
  msg->width_ = cloud.width;
  msg->height_ = cloud.height;
  auto& fields = msg->fields_;
  fields._buffer = static_cast<sensor_msgs_msg_dds__PointField_*>(
      dds_alloc(sizeof(sensor_msgs_msg_dds__PointField_) * kAxes.size()));  // zeroed
  fields._maximum = fields._length = static_cast<std::uint32_t>(kAxes.size());
  fields._release = true;
  for (std::size_t i = 0; i < kAxes.size(); ++i) {
    assign(fields._buffer[i].name_, kAxes[i]);
    fields._buffer[i].offset_ = static_cast<std::uint32_t>(4 * i);
    fields._buffer[i].datatype_ = static_cast<std::uint8_t>(FieldType::float32);
    fields._buffer[i].count_ = 1;
  }
  msg->is_bigendian_ = false;
  msg->point_step_ = kPointStep;
  msg->row_step_ = kPointStep * cloud.width;
  bool dense = true;
  if (n > 0) {
    auto& data = msg->data_;
    data._buffer = static_cast<std::uint8_t*>(dds_alloc(n * kPointStep));  // zeroed: padding 0
    data._maximum = data._length = static_cast<std::uint32_t>(n * kPointStep);
    data._release = true;
    std::uint8_t* out = data._buffer;
    for (const geometry::Point3f& p : cloud.points) {
      std::memcpy(out, &p, sizeof p);  // x, y, z: three floats without padding
      dense = dense && geometry::finite(p);
      out += kPointStep;
    }
  }
  msg->is_dense_ = dense;
  return msg;
}

geometry::OrganisedCloud from_pointcloud2(const PointCloud2& msg) {
  const std::uint64_t width = msg.width_, height = msg.height_;
  check_size(width, height, "PointCloud2 width x height");
  if (msg.is_bigendian_)
    throw CloudError("PointCloud2 is big-endian (is_bigendian true): not supported");

  std::array<std::uint32_t, 3> offsets{};
  for (std::size_t axis = 0; axis < kAxes.size(); ++axis) {
    const sensor_msgs_msg_dds__PointField_* found = nullptr;
    for (std::uint32_t i = 0; i < msg.fields_._length && !found; ++i)
      if (str(msg.fields_._buffer[i].name_) == kAxes[axis]) found = &msg.fields_._buffer[i];
    if (!found) {
      std::string names;
      for (std::uint32_t i = 0; i < msg.fields_._length; ++i)
        names +=
            std::string(names.empty() ? "" : ", ") + std::string(str(msg.fields_._buffer[i].name_));
      throw CloudError(std::string("PointCloud2 has no field '") + kAxes[axis] +
                       "' (its fields: " + (names.empty() ? "none" : names) + ")");
    }
    const std::string field = std::string("PointCloud2 field '") + kAxes[axis] + "'";
    if (found->datatype_ != static_cast<std::uint8_t>(FieldType::float32))
      throw CloudError(field + " is datatype " + std::to_string(found->datatype_) + " (" +
                       type_name(found->datatype_) + "), not 7 (FLOAT32)");
    if (found->count_ == 0) throw CloudError(field + " has count 0");
    if (std::uint64_t{found->offset_} + 4 > msg.point_step_)
      throw CloudError(field + " at offset " + std::to_string(found->offset_) +
                       " does not fit in a point of point_step " + std::to_string(msg.point_step_) +
                       " bytes");
    offsets[axis] = found->offset_;
  }
  const std::uint64_t point_step = msg.point_step_, row_step = msg.row_step_;
  if (row_step < width * point_step)
    throw CloudError("PointCloud2 row_step " + std::to_string(row_step) + " is less than width " +
                     std::to_string(width) + " x point_step " + std::to_string(point_step) + " = " +
                     std::to_string(width * point_step));
  const std::uint64_t size = msg.data_._length;
  if (size != row_step * height)
    throw CloudError("PointCloud2 data has " + std::to_string(size) + " bytes, not row_step " +
                     std::to_string(row_step) + " x height " + std::to_string(height) + " = " +
                     std::to_string(row_step * height) +
                     (size < row_step * height ? " (truncated)" : ""));

  geometry::OrganisedCloud cloud;
  cloud.width = msg.width_;
  cloud.height = msg.height_;
  cloud.points.resize(width * height);
  const std::uint8_t* data = msg.data_._buffer;
  geometry::Point3f* out = cloud.points.data();
  for (std::uint64_t row = 0; row < height; ++row) {
    const std::uint8_t* point = data + row * row_step;
    for (std::uint64_t column = 0; column < width; ++column, point += point_step, ++out) {
      std::memcpy(&out->x, point + offsets[0], 4);
      std::memcpy(&out->y, point + offsets[1], 4);
      std::memcpy(&out->z, point + offsets[2], 4);
    }
  }
  return cloud;
}

}  // namespace beckon::cloud
