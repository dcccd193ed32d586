// cloud.openni2: its depth-to-cloud conversion (OpenNI2's depth-to-world formula, then exactly
// skeleton.openni2's sensor frame), and the plugin against the real libOpenNI2 on a machine
// without a camera: missing_device error fails configure naming it, wait comes up, says so once
// and publishes nothing. With a camera the last two skip; the live path is not tested here.
#include <OniCAPI.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "depth_cloud.hpp"
#include "plugin_test.hpp"

namespace beckon::test {
namespace {

using cloud_openni2::depth_to_cloud;
using cloud_openni2::DepthImage;
using cloud_openni2::Optics;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}
std::size_t occurrences(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

struct Image {
  std::uint32_t width, height;
  std::size_t stride_pixels;
  std::vector<std::uint16_t> pixels;
  Image(std::uint32_t w, std::uint32_t h, std::uint16_t fill, std::size_t pad = 0)
      : width(w), height(h), stride_pixels(w + pad), pixels(stride_pixels * h, fill) {}
  std::uint16_t& at(std::uint32_t column, std::uint32_t row) {
    return pixels[row * stride_pixels + column];
  }
  DepthImage view(double unit = 1e-3) const {
    return {pixels.data(), width, height, stride_pixels * 2, unit};
  }
};

// skeleton.openni2's to_sensor_frame (plugins/sensors/skeleton_openni2): OpenNI world mm -> REP 103
// m.
geometry::Point3f skeleton_frame(double X, double Y, double Z, bool mirrored) {
  return {static_cast<float>(Z * 1e-3), static_cast<float>((mirrored ? X : -X) * 1e-3),
          static_cast<float>(Y * 1e-3)};
}

TEST(DepthToCloud, CentreAndCornersFollowOpenNI2) {
  Image img(640, 480, 2000);  // a wall 2 m ahead
  const Optics optics;        // PS1080's field of view
  const geometry::OrganisedCloud c = depth_to_cloud(img.view(), optics);
  ASSERT_EQ(c.width, 640u);
  ASSERT_EQ(c.height, 480u);
  ASSERT_EQ(c.points.size(), 640u * 480u);
  const geometry::Point3f centre = c.at(320, 240);  // normalised (0, 0)
  EXPECT_FLOAT_EQ(centre.x, 2.0f);
  EXPECT_NEAR(centre.y, 0.0f, 1e-7);
  EXPECT_NEAR(centre.z, 0.0f, 1e-7);
  // Column 0 is OpenNI's x = -0.5 * Z * 2 tan(hfov / 2): the sensor's left, +y; row 0 is up, +z.
  const double half_width = 2.0 * std::tan(optics.horizontal_fov / 2);
  const double half_height = 2.0 * std::tan(optics.vertical_fov / 2);
  const geometry::Point3f corner = c.at(0, 0);
  EXPECT_FLOAT_EQ(corner.x, 2.0f);
  EXPECT_NEAR(corner.y, half_width, 1e-6);
  EXPECT_NEAR(corner.z, half_height, 1e-6);
  const geometry::Point3f far = c.at(639, 479);
  EXPECT_NEAR(far.y, -(639.0 / 640 - 0.5) * 2 * half_width, 1e-6);
  EXPECT_NEAR(far.z, -(479.0 / 480 - 0.5) * 2 * half_height, 1e-6);
  EXPECT_EQ(c.finite_count(), 640u * 480u);
}

// A joint NiTE2 reports at OpenNI world (X, Y, Z) mm lies on the pixel that sees it: the cloud's
// point there is where skeleton.openni2 puts the joint, mirrored or not.
TEST(DepthToCloud, PointsLandWhereSkeletonOpenNi2PutsJoints) {
  const Optics base;
  const double xz = 2 * std::tan(base.horizontal_fov / 2), yz = 2 * std::tan(base.vertical_fov / 2);
  for (const bool mirrored : {false, true}) {
    Optics optics = base;
    optics.mirrored = mirrored;
    for (const auto& [column, row, depth] :
         std::vector<std::tuple<std::uint32_t, std::uint32_t, std::uint16_t>>{
             {100, 50, 1500}, {500, 400, 3200}, {320, 10, 800}, {17, 470, 4095}}) {
      Image img(640, 480, 0);
      img.at(column, row) = depth;
      const geometry::OrganisedCloud c = depth_to_cloud(img.view(), optics);
      // OpenNI2's convertDepthToWorldCoordinates for that pixel.
      const double Z = depth;
      const double X = (column / 640.0 - 0.5) * Z * xz;
      const double Y = (0.5 - row / 480.0) * Z * yz;
      const geometry::Point3f want = skeleton_frame(X, Y, Z, mirrored);
      const geometry::Point3f got = c.at(column, row);
      EXPECT_NEAR(got.x, want.x, 1e-6) << column << "," << row;
      EXPECT_NEAR(got.y, want.y, 1e-6) << column << "," << row;
      EXPECT_NEAR(got.z, want.z, 1e-6) << column << "," << row;
      EXPECT_EQ(c.finite_count(), 1u);  // every other pixel had no depth: NaN
    }
  }
}

TEST(DepthToCloud, NoDepthIsNaNAndStrideAndUnitsAreHonoured) {
  Image img(4, 3, 1000, /*pad=*/3);  // rows padded by 3 pixels
  img.at(1, 2) = 0;
  for (std::uint32_t r = 0; r < 3; ++r)
    for (std::size_t p = 4; p < img.stride_pixels; ++p)
      img.pixels[r * img.stride_pixels + p] = 9999;  // padding
  Optics optics;
  const geometry::OrganisedCloud mm = depth_to_cloud(img.view(), optics);
  EXPECT_TRUE(std::isnan(mm.at(1, 2).x) && std::isnan(mm.at(1, 2).y) && std::isnan(mm.at(1, 2).z));
  EXPECT_EQ(mm.finite_count(), 11u);
  for (const geometry::Point3f& p : mm.points)
    if (geometry::finite(p)) {
      EXPECT_FLOAT_EQ(p.x, 1.0f);  // never a padding pixel
    }
  const geometry::OrganisedCloud tenth = depth_to_cloud(img.view(1e-4), optics);  // DEPTH_100_UM
  EXPECT_FLOAT_EQ(tenth.at(0, 0).x, 0.1f);
  EXPECT_FLOAT_EQ(tenth.at(0, 0).y * 10, mm.at(0, 0).y);
  DepthImage bad = img.view();
  bad.stride_bytes = 6;
  EXPECT_THROW(depth_to_cloud(bad, optics), std::invalid_argument);
}

// The real libOpenNI2: is a camera plugged in here?
bool camera_present() {
  if (oniInitialize(ONI_API_VERSION) != ONI_STATUS_OK) return false;
  OniDeviceInfo* list = nullptr;
  int count = 0;
  const bool any = oniGetDeviceList(&list, &count) == ONI_STATUS_OK && count > 0;
  if (list) oniReleaseDeviceList(list);
  oniShutdown();
  return any;
}

class CloudOpenNi2Plugin : public PluginTest {
 protected:
  void SetUp() override { load_bundled("cloud_openni2"); }
  void TearDown() override {
    if (rt_) rt_->stop();
  }
  void make(const std::string& params) {
    rt_ = runtime(instance(instance_, "cloud.openni2", params, {{"cloud", topic_}}), "realtime",
                  lossless({topic_}));
    reader_ = lossless_reader<sensor_msgs_msg_dds__PointCloud2_>(*rt_, topic_, BECKON_QOS_SENSOR);
  }
  host::InstanceStatus status() const { return rt_->status().front(); }

  const std::string instance_ = "depth_" + std::to_string(getpid());
  const std::string topic_ = unique_topic("cloud");
  std::unique_ptr<host::Runtime> rt_;
  std::unique_ptr<TestReader<sensor_msgs_msg_dds__PointCloud2_>> reader_;
};

TEST_F(CloudOpenNi2Plugin, WithoutACameraErrorModeFailsConfigureNamingIt) {
  if (camera_present()) GTEST_SKIP() << "an OpenNI2 camera is plugged in here";
  make("{missing_device: error}");
  const std::string error = start_error(*rt_);
  rt_.reset();
  EXPECT_TRUE(contains(error, "configure failed")) << error;
  EXPECT_TRUE(contains(error, "cloud.openni2: no OpenNI2 device (plug in the camera")) << error;
}

TEST_F(CloudOpenNi2Plugin, WithoutACameraWaitModeRunsLogsOncePublishesNothing) {
  if (camera_present()) GTEST_SKIP() << "an OpenNI2 camera is plugged in here";
  CaptureStderr err;
  make("{retry: 0.1}");
  ASSERT_TRUE(rt_->start()) << status().error;
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // several retries
  EXPECT_EQ(reader_->take([](const sensor_msgs_msg_dds__PointCloud2_&) {}), 0);
  EXPECT_EQ(status().state, host::State::active);
  EXPECT_TRUE(status().error.empty()) << status().error;
  ASSERT_EQ(rt_->transition(instance_, host::Transition::deactivate), host::Outcome::success);
  ASSERT_EQ(rt_->transition(instance_, host::Transition::cleanup), host::Outcome::success);
  rt_->stop();
  const std::string log = err.text();
  EXPECT_EQ(occurrences(log, "cloud.openni2: no OpenNI2 device"), 1u) << log;
  EXPECT_TRUE(contains(log, "retrying every 0.1 s (missing_device: wait)")) << log;
}

}  // namespace
}  // namespace beckon::test
