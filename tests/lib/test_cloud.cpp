// beckon::cloud: OrganisedCloud to PointCloud2 and back, the layout written, other layouts read,
// and the malformed clouds refused with an error naming what is wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "beckon/cloud/pointcloud2.hpp"

namespace beckon::cloud {
namespace {

using geometry::OrganisedCloud;
using geometry::Point3f;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

OrganisedCloud grid(std::uint32_t width, std::uint32_t height) {
  OrganisedCloud c;
  c.width = width;
  c.height = height;
  for (std::uint32_t r = 0; r < height; ++r)
    for (std::uint32_t col = 0; col < width; ++col)
      c.points.push_back({1.0f + 0.01f * static_cast<float>(r),
                          0.5f - 0.001f * static_cast<float>(col),
                          -0.25f * static_cast<float>(r + col)});
  return c;
}

bool same(const Point3f& a, const Point3f& b) {
  const auto eq = [](float x, float y) {
    return (std::isnan(x) && std::isnan(y)) || std::memcmp(&x, &y, sizeof x) == 0;
  };
  return eq(a.x, b.x) && eq(a.y, b.y) && eq(a.z, b.z);
}

void expect_same(const OrganisedCloud& a, const OrganisedCloud& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i)
    ASSERT_TRUE(same(a.points[i], b.points[i])) << "point " << i;
}

std::string error_of(const PointCloud2& msg) {
  try {
    from_pointcloud2(msg);
  } catch (const CloudError& e) {
    return e.what();
  }
  return "(accepted)";
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Replaces a message's data with n bytes (zeroed).
void set_data(PointCloud2& msg, std::size_t n) {
  dds_free(msg.data_._buffer);
  std::memset(&msg.data_, 0, sizeof msg.data_);
  if (n == 0) return;
  msg.data_._buffer = static_cast<std::uint8_t*>(dds_alloc(n));
  msg.data_._maximum = msg.data_._length = static_cast<std::uint32_t>(n);
  msg.data_._release = true;
}

TEST(PointCloud2, WritesXyzFloat32WithPointStep16) {
  OrganisedCloud c = grid(4, 3);
  const Sample<PointCloud2> msg = to_pointcloud2(c, "openni2_depth", 12'345'678'901LL);
  EXPECT_EQ(msg->width_, 4u);
  EXPECT_EQ(msg->height_, 3u);
  EXPECT_EQ(msg->point_step_, 16u);
  EXPECT_EQ(msg->row_step_, 64u);
  EXPECT_FALSE(msg->is_bigendian_);
  EXPECT_TRUE(msg->is_dense_);
  EXPECT_EQ(msg->data_._length, 4u * 3u * 16u);
  EXPECT_EQ(str(msg->header_.frame_id_), "openni2_depth");
  EXPECT_EQ(stamp_ns(msg->header_), 12'345'678'901LL);
  ASSERT_EQ(msg->fields_._length, 3u);
  const char* names[] = {"x", "y", "z"};
  for (std::uint32_t i = 0; i < 3; ++i) {
    EXPECT_EQ(str(msg->fields_._buffer[i].name_), names[i]);
    EXPECT_EQ(msg->fields_._buffer[i].offset_, 4 * i);
    EXPECT_EQ(msg->fields_._buffer[i].datatype_, 7);  // FLOAT32
    EXPECT_EQ(msg->fields_._buffer[i].count_, 1u);
  }
  // Point (col 2, row 1): its floats at 1 * 64 + 2 * 16, little-endian; padding zero.
  float xyz[4];
  std::memcpy(xyz, msg->data_._buffer + 64 + 32, sizeof xyz);
  EXPECT_EQ(xyz[0], c.at(2, 1).x);
  EXPECT_EQ(xyz[1], c.at(2, 1).y);
  EXPECT_EQ(xyz[2], c.at(2, 1).z);
  EXPECT_EQ(xyz[3], 0.0f);
  // Its JSON form: the data is one base64 string (msgs.cpp), 4 characters per 3 bytes.
  const Json j = type_support_of<PointCloud2>().to_json(msg.get());
  ASSERT_TRUE(j.at("data").is_string());
  EXPECT_EQ(json::to_string(j.at("data")).size(), (192u + 2) / 3 * 4);
}

TEST(PointCloud2, RoundTripKeepsEveryPointAndNaN) {
  OrganisedCloud c = grid(640, 480);
  c.at(0, 0) = {kNaN, kNaN, kNaN};
  c.at(639, 479) = {kNaN, kNaN, kNaN};
  c.at(320, 240) = {2.0f, -0.0f, std::numeric_limits<float>::denorm_min()};
  const Sample<PointCloud2> msg = to_pointcloud2(c, "f", 0);
  EXPECT_FALSE(msg->is_dense_);
  EXPECT_EQ(msg->data_._length, 640u * 480u * 16u);  // 4.9 MB
  const OrganisedCloud back = from_pointcloud2(*msg);
  expect_same(back, c);
  EXPECT_EQ(back.finite_count(), 640u * 480u - 2u);
  // Through the JSON codec as well (what beckon record writes).
  const TypeSupport& t = type_support_of<PointCloud2>();
  Sample<PointCloud2> decoded;
  t.from_json(json::parse(json::dump(t.to_json(msg.get()))), decoded.get());
  expect_same(from_pointcloud2(*decoded), c);
}

TEST(PointCloud2, UnorganisedAndEmptyClouds) {
  OrganisedCloud line;
  line.width = 5;
  line.height = 1;
  line.points = {{1, 2, 3}, {4, 5, 6}, {kNaN, 0, 0}, {7, 8, 9}, {0, 0, 0}};
  expect_same(from_pointcloud2(*to_pointcloud2(line, "", 0)), line);
  OrganisedCloud empty;
  const Sample<PointCloud2> msg = to_pointcloud2(empty, "", 0);
  EXPECT_EQ(msg->data_._length, 0u);
  EXPECT_TRUE(msg->is_dense_);
  const OrganisedCloud back = from_pointcloud2(*msg);
  EXPECT_EQ(back.width, 0u);
  EXPECT_TRUE(back.points.empty());
}

// Any point_step, row padding and field order, with extra fields: a PCL PointXYZRGB-like layout
// of z, y, x at 8, 4, 0 ... written here by hand in another order.
TEST(PointCloud2, ReadsOtherLayouts) {
  Sample<PointCloud2> msg;
  msg->width_ = 3;
  msg->height_ = 2;
  msg->point_step_ = 20;
  msg->row_step_ = 3 * 20 + 8;  // rows padded
  auto& f = msg->fields_;
  f._buffer = static_cast<sensor_msgs_msg_dds__PointField_*>(
      dds_alloc(4 * sizeof(sensor_msgs_msg_dds__PointField_)));
  f._maximum = f._length = 4;
  f._release = true;
  const struct {
    const char* name;
    std::uint32_t offset;
    std::uint8_t type;
  } fields[] = {{"rgb", 0, 6}, {"z", 4, 7}, {"x", 12, 7}, {"y", 16, 7}};
  for (int i = 0; i < 4; ++i) {
    assign(f._buffer[i].name_, fields[i].name);
    f._buffer[i].offset_ = fields[i].offset;
    f._buffer[i].datatype_ = fields[i].type;
    f._buffer[i].count_ = 1;
  }
  set_data(*msg, msg->row_step_ * 2);
  OrganisedCloud want = grid(3, 2);
  want.at(1, 1).z = kNaN;
  for (std::uint32_t r = 0; r < 2; ++r)
    for (std::uint32_t c = 0; c < 3; ++c) {
      std::uint8_t* p = msg->data_._buffer + r * msg->row_step_ + c * 20;
      std::memset(p, 0xab, 4);  // rgb
      std::memcpy(p + 4, &want.at(c, r).z, 4);
      std::memcpy(p + 12, &want.at(c, r).x, 4);
      std::memcpy(p + 16, &want.at(c, r).y, 4);
    }
  expect_same(from_pointcloud2(*msg), want);
  // point_step 12, packed, as some drivers send.
  Sample<PointCloud2> packed = to_pointcloud2(want, "", 0);
  std::vector<std::uint8_t> bytes;
  for (const Point3f& p : want.points) {
    const auto* b = reinterpret_cast<const std::uint8_t*>(&p);
    bytes.insert(bytes.end(), b, b + 12);
  }
  packed->point_step_ = 12;
  packed->row_step_ = 36;
  set_data(*packed, bytes.size());
  std::memcpy(packed->data_._buffer, bytes.data(), bytes.size());
  expect_same(from_pointcloud2(*packed), want);
}

TEST(PointCloud2, MalformedCloudsAreRefusedNamingWhatIsWrong) {
  const OrganisedCloud c = grid(4, 3);
  {
    Sample<PointCloud2> m = to_pointcloud2(c, "", 0);
    set_data(*m, 4 * 3 * 16 - 5);
    const std::string e = error_of(*m);
    EXPECT_TRUE(has(e, "data has 187 bytes, not row_step 64 x height 3 = 192 (truncated)")) << e;
  }
  {
    Sample<PointCloud2> m = to_pointcloud2(c, "", 0);
    set_data(*m, 4 * 3 * 16 + 16);
    EXPECT_TRUE(has(error_of(*m), "data has 208 bytes")) << error_of(*m);
  }
  {
    Sample<PointCloud2> m = to_pointcloud2(c, "", 0);
    assign(m->fields_._buffer[2].name_, "intensity");
    const std::string e = error_of(*m);
    EXPECT_TRUE(has(e, "no field 'z' (its fields: x, y, intensity)")) << e;
  }
  {
    Sample<PointCloud2> m = to_pointcloud2(c, "", 0);
    m->fields_._buffer[1].datatype_ = 8;  // FLOAT64
    const std::string e = error_of(*m);
    EXPECT_TRUE(has(e, "field 'y' is datatype 8 (FLOAT64), not 7 (FLOAT32)")) << e;
  }
  {
    Sample<PointCloud2> m = to_pointcloud2(c, "", 0);
    m->fields_._buffer[0].datatype_ = 2;
    EXPECT_TRUE(has(error_of(*m), "'x' is datatype 2 (UINT8)")) << error_of(*m);
  }
  {
    Sample<PointCloud2> m = to_pointcloud2(c, "", 0);
    m->fields_._buffer[2].offset_ = 14;  // 14 + 4 > 16
    EXPECT_TRUE(
        has(error_of(*m), "field 'z' at offset 14 does not fit in a point of point_step 16"))
        << error_of(*m);
  }
  {
    Sample<PointCloud2> m = to_pointcloud2(c, "", 0);
    m->row_step_ = 60;
    const std::string e = error_of(*m);
    EXPECT_TRUE(has(e, "row_step 60 is less than width 4 x point_step 16 = 64")) << e;
  }
  {
    Sample<PointCloud2> m = to_pointcloud2(c, "", 0);
    m->is_bigendian_ = true;
    EXPECT_TRUE(has(error_of(*m), "big-endian")) << error_of(*m);
  }
  {
    Sample<PointCloud2> m = to_pointcloud2(c, "", 0);
    m->fields_._buffer[0].count_ = 0;
    EXPECT_TRUE(has(error_of(*m), "'x' has count 0")) << error_of(*m);
  }
  {
    Sample<PointCloud2> m = to_pointcloud2(c, "", 0);
    for (std::uint32_t i = 0; i < m->fields_._length; ++i) dds_free(m->fields_._buffer[i].name_);
    dds_free(m->fields_._buffer);
    std::memset(&m->fields_, 0, sizeof m->fields_);
    EXPECT_TRUE(has(error_of(*m), "no field 'x' (its fields: none)")) << error_of(*m);
  }
}

// A header claiming more than 4096 x 4096 points is refused before anything is allocated, and
// width x height overflowing 32 bits cannot make a small buffer pass the size check.
TEST(PointCloud2, OversizedAndOverflowingHeadersAreRefused) {
  Sample<PointCloud2> m = to_pointcloud2(grid(2, 2), "", 0);
  m->width_ = 4097;
  m->height_ = 1;
  m->row_step_ = 4097 * 16;
  EXPECT_TRUE(has(error_of(*m), "4097 x 1 points is beyond the largest accepted, 4096 x 4096"))
      << error_of(*m);
  m->width_ = 65536;
  m->height_ = 65536;  // 2^32 points: width * height wraps to 0 in 32 bits
  m->row_step_ = 0;
  set_data(*m, 0);
  EXPECT_TRUE(has(error_of(*m), "65536 x 65536")) << error_of(*m);
  // Within the limit, a row_step that overflows 32-bit arithmetic with height is still caught.
  m->width_ = 4096;
  m->height_ = 4096;
  m->point_step_ = 16;
  m->row_step_ = 4096 * 16;
  set_data(*m, 64);
  EXPECT_TRUE(has(error_of(*m), "data has 64 bytes, not row_step 65536 x height 4096 = 268435456"))
      << error_of(*m);
  m->point_step_ = 1u << 20;  // 4096 x 2^20 = 2^32: wraps to 0 in 32 bits
  m->row_step_ = 0;
  EXPECT_TRUE(
      has(error_of(*m), "row_step 0 is less than width 4096 x point_step 1048576 = 4294967296"))
      << error_of(*m);
  // Writing is bounded the same way, and the point count must match the size.
  OrganisedCloud big;
  big.width = 5000;
  big.height = 1;
  EXPECT_THROW(to_pointcloud2(big, "", 0), CloudError);
  OrganisedCloud short_cloud = grid(4, 3);
  short_cloud.points.pop_back();
  try {
    to_pointcloud2(short_cloud, "", 0);
    ADD_FAILURE() << "accepted 11 points for 4 x 3";
  } catch (const CloudError& e) {
    EXPECT_TRUE(has(e.what(), "has 11 points, not 12")) << e.what();
  }
}

}  // namespace
}  // namespace beckon::cloud
