// cloud.file in-process under the replay clock: a folder of PCD files written here with PCL
// (binary, organised and not, with NaN points) comes out as PointCloud2 frames of the right sizes,
// in name order, at `rate`, NaN kept; broken files are named at configure.
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "beckon/cloud/pointcloud2.hpp"
#include "plugin_test.hpp"

namespace beckon::test {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// An organised cloud whose points say where they are: x = 1 + file, y = column, z = row; NaN at
// every seventh point.
pcl::PointCloud<pcl::PointXYZ> organised(int file, std::uint32_t width, std::uint32_t height) {
  pcl::PointCloud<pcl::PointXYZ> c(width, height);
  for (std::uint32_t r = 0; r < height; ++r)
    for (std::uint32_t col = 0; col < width; ++col) {
      const bool hole = (r * width + col) % 7 == 3;
      c.at(col, r) =
          hole ? pcl::PointXYZ(kNaN, kNaN, kNaN)
               : pcl::PointXYZ(1.0f + static_cast<float>(file), 0.01f * static_cast<float>(col),
                               -0.01f * static_cast<float>(r));
    }
  c.is_dense = false;
  return c;
}

struct Frame {
  geometry::OrganisedCloud cloud;
  std::string frame_id;
  std::int64_t stamp;
  bool dense;
  std::uint32_t point_step;
};

class CloudFilePlugin : public PluginTest {
 protected:
  void SetUp() override { load_bundled("cloud_file"); }
  void TearDown() override {
    if (rt_) rt_->stop();
  }

  void make(const std::string& params, const std::string& clock = "replay") {
    rt_ = runtime(instance(instance_, "cloud.file", params, {{"cloud", topic_}}), clock,
                  lossless({topic_}));
    reader_ = lossless_reader<sensor_msgs_msg_dds__PointCloud2_>(*rt_, topic_, BECKON_QOS_SENSOR);
  }
  void drain() {
    reader_->take([&](const sensor_msgs_msg_dds__PointCloud2_& m) {
      frames_.push_back({cloud::from_pointcloud2(m), std::string(str(m.header_.frame_id_)),
                         stamp_ns(m.header_), m.is_dense_, m.point_step_});
    });
  }
  // Spins the replay clock until n frames arrived (or wall time runs out).
  bool wait_for(std::size_t n) {
    return spin_until(*rt_, [&] {
      drain();
      return frames_.size() >= n;
    });
  }
  std::string save(const std::string& name, const pcl::PointCloud<pcl::PointXYZ>& c) {
    const fs::path file = dir_.path() / name;
    fs::create_directories(file.parent_path());
    EXPECT_EQ(pcl::io::savePCDFileBinary(file.string(), c), 0) << file;
    return file.string();
  }
  std::string start_error(const std::string& params) {
    make(params);
    const std::string error = PluginTest::start_error(*rt_);
    rt_.reset();
    return error;
  }

  const std::string instance_ = "clouds_" + std::to_string(getpid());
  const std::string topic_ = unique_topic("cloud");
  std::unique_ptr<host::Runtime> rt_;
  std::unique_ptr<TestReader<sensor_msgs_msg_dds__PointCloud2_>> reader_;
  std::vector<Frame> frames_;
};

void expect_matches(const geometry::OrganisedCloud& got,
                    const pcl::PointCloud<pcl::PointXYZ>& want) {
  ASSERT_EQ(got.width, want.width);
  ASSERT_EQ(got.height, want.height);
  ASSERT_EQ(got.points.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    const pcl::PointXYZ& w = want[i];
    const geometry::Point3f& g = got.points[i];
    if (std::isnan(w.x)) {
      EXPECT_TRUE(std::isnan(g.x) && std::isnan(g.y) && std::isnan(g.z))
          << "point " << i << " lost its NaN";
    } else {
      EXPECT_EQ(g.x, w.x) << i;
      EXPECT_EQ(g.y, w.y) << i;
      EXPECT_EQ(g.z, w.z) << i;
    }
  }
}

TEST_F(CloudFilePlugin, PublishesAFolderOfPcdFilesInNameOrderAtTheRate) {
  std::vector<pcl::PointCloud<pcl::PointXYZ>> clouds;
  for (int i = 0; i < 4; ++i) clouds.push_back(organised(i, 64, 48));
  // Written out of order: played sorted by name.
  for (int i : {2, 0, 3, 1})
    save("clouds/frame_" + std::to_string(i) + ".pcd", clouds[static_cast<std::size_t>(i)]);
  save("clouds/notes.txt.bak", clouds[0]);  // not .pcd: left out of a folder
  make("{files: ['" + (dir_.path() / "clouds").string() + "'], rate: 20, frame_id: kinect_depth}");
  ASSERT_TRUE(rt_->start()) << status_of(*rt_, instance_).error;
  ASSERT_TRUE(wait_for(4)) << frames_.size() << " frames";
  rt_->spin(1.0);  // nothing more comes: no loop
  drain();
  ASSERT_EQ(frames_.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    expect_matches(frames_[i].cloud, clouds[i]);
    EXPECT_EQ(frames_[i].cloud.finite_count(), 64u * 48u - (64u * 48u + 3) / 7);
    EXPECT_EQ(frames_[i].frame_id, "kinect_depth");
    EXPECT_FALSE(frames_[i].dense);
    EXPECT_EQ(frames_[i].point_step, 16u);
    if (i > 0) {
      EXPECT_EQ(frames_[i].stamp - frames_[i - 1].stamp, 50'000'000);  // 20 Hz of replay time
    }
  }
}

TEST_F(CloudFilePlugin, ListsGlobsUnorganisedCloudsAndLoop) {
  pcl::PointCloud<pcl::PointXYZ> line;
  for (int i = 0; i < 10; ++i) line.push_back(pcl::PointXYZ(static_cast<float>(i), 2.0f, 3.0f));
  line.push_back(pcl::PointXYZ(kNaN, kNaN, kNaN));  // an unorganised cloud may carry NaN too
  line.is_dense = false;
  const std::string a = save("a/one.pcd", organised(0, 8, 6));
  save("b/x1.pcd", line);
  save("b/x2.pcd", organised(5, 4, 4));
  make("{files: ['" + a + "', '" + (dir_.path() / "b" / "x*.pcd").string() +
       "'], loop: true, rate: 100}");
  ASSERT_TRUE(rt_->start()) << status_of(*rt_, instance_).error;
  ASSERT_TRUE(wait_for(7)) << frames_.size() << " frames";
  const std::uint32_t widths[] = {8, 11, 4};
  for (std::size_t i = 0; i < 7; ++i)
    EXPECT_EQ(frames_[i].cloud.width, widths[i % 3]) << "frame " << i;
  EXPECT_EQ(frames_[1].cloud.height, 1u);
  expect_matches(frames_[1].cloud, line);
  expect_matches(frames_[4].cloud, line);  // the second pass
}

TEST_F(CloudFilePlugin, OpticalAxesBecomeRep103) {
  pcl::PointCloud<pcl::PointXYZ> c;
  c.push_back(pcl::PointXYZ(0.5f, -0.25f, 2.0f));  // right, up, ahead in a camera's optical frame
  const std::string file = save("optical.pcd", c);
  make("{files: ['" + file + "'], axes: optical}");
  ASSERT_TRUE(rt_->start()) << status_of(*rt_, instance_).error;
  ASSERT_TRUE(wait_for(1));
  const geometry::Point3f& p = frames_[0].cloud.points.at(0);
  EXPECT_EQ(p.x, 2.0f);   // ahead
  EXPECT_EQ(p.y, -0.5f);  // right is -y
  EXPECT_EQ(p.z, 0.25f);  // up
}

TEST_F(CloudFilePlugin, BrokenFilesFailConfigureNamingThem) {
  const std::string good = save("good.pcd", organised(0, 4, 3));
  const std::string garbage = dir_.write("garbage.pcd", "this is no point cloud\n").string();
  const std::string missing = (dir_.path() / "missing.pcd").string();
  // Cut off: the header promises 4 x 3 points of 16 bytes.
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string truncated =
      dir_.write("truncated.pcd", bytes.substr(0, bytes.size() - 20)).string();
  const std::string no_z =
      dir_.write("no_z.pcd",
                 "VERSION .7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\n"
                 "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2\n")
          .string();
  const std::string doubles =
      dir_.write(
              "doubles.pcd",
              "VERSION .7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
              "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n")
          .string();
  const std::string huge = dir_.write("huge.pcd",
                                      "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 "
                                      "1\nWIDTH 5000\nHEIGHT 5000\n"
                                      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 25000000\nDATA binary\n")
                               .string();
  fs::create_directories(dir_.path() / "empty");
  const struct {
    std::string entry, expected;
  } cases[] = {
      {garbage, garbage + ": not a PCD file"},
      {missing, missing + ": no such file"},
      {truncated, truncated + ": truncated (" + std::to_string(bytes.size() - 20) +
                      " bytes; its header needs " + std::to_string(bytes.size()) + ")"},
      {no_z, no_z + ": no field 'z' (FIELDS x y)"},
      {doubles, doubles + ": field 'x' is not a 4-byte float"},
      {huge, huge + ": 5000 x 5000 points is beyond the largest accepted cloud, 4096 x 4096"},
      {(dir_.path() / "empty").string(),
       "folder '" + (dir_.path() / "empty").string() + "' holds no .pcd file"},
      {(dir_.path() / "nothing*.pcd").string(),
       "'" + (dir_.path() / "nothing*.pcd").string() + "' matches no file"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.entry);
    const std::string error = start_error("{files: ['" + good + "', '" + c.entry + "']}");
    EXPECT_TRUE(contains(error, "configure failed")) << error;
    EXPECT_TRUE(contains(error, "cloud.file: " + c.expected)) << error;
  }
  if (::geteuid() != 0) {  // root reads any file
    const std::string locked = save("locked.pcd", organised(0, 2, 2));
    fs::permissions(locked, fs::perms::none);
    const std::string error = start_error("{files: ['" + locked + "']}");
    EXPECT_TRUE(contains(error, "cloud.file: " + locked + ": cannot read the file")) << error;
  }
}

// No files: nothing to play, and the input ends at once (a deployment winds down).
TEST_F(CloudFilePlugin, NoFilesPlaysNothing) {
  make("{}");
  ASSERT_TRUE(rt_->start()) << status_of(*rt_, instance_).error;
  rt_->spin(0.5);
  drain();
  EXPECT_TRUE(frames_.empty());
  EXPECT_EQ(status_of(*rt_, instance_).state, host::State::active);
}

}  // namespace
}  // namespace beckon::test
