// cloud.file: publishes PCD files (PCL's point-cloud format) as sensor_msgs/PointCloud2, one file
// per frame at `rate` Hz on the host clock, once or looped, so point-cloud recognisers run, are
// tested and evaluated without a depth camera.
#include <glob.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "beckon/cloud/pointcloud2.hpp"
#include "beckon/plugin.hpp"

namespace {

namespace fs = std::filesystem;
using beckon::geometry::OrganisedCloud;

const std::string kPrefix = "cloud.file: ";

bool is_pcd(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".pcd";
}

bool has_wildcard(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

// One entry of `files`: a PCD file, a folder (its .pcd files sorted by name) or a glob pattern
// (its matches sorted). Throws naming the entry when it gives no file.
std::vector<fs::path> expand(const std::string& entry) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (has_wildcard(entry) && !fs::exists(entry, ec)) {
    glob_t g{};
    const int rc = ::glob(entry.c_str(), GLOB_NOSORT, nullptr, &g);
    if (rc == 0)
      for (std::size_t i = 0; i < g.gl_pathc; ++i)
        if (fs::is_regular_file(g.gl_pathv[i], ec)) out.emplace_back(g.gl_pathv[i]);
    globfree(&g);
    if (out.empty()) throw std::runtime_error(kPrefix + "'" + entry + "' matches no file");
  } else if (fs::is_directory(entry, ec)) {
    for (const auto& e : fs::directory_iterator(entry, ec))
      if (e.is_regular_file() && is_pcd(e.path())) out.push_back(e.path());
    if (ec)
      throw std::runtime_error(kPrefix + entry + ": cannot list the folder (" + ec.message() + ")");
    if (out.empty())
      throw std::runtime_error(kPrefix + "folder '" + entry + "' holds no .pcd file");
  } else {
    if (!fs::exists(entry, ec)) throw std::runtime_error(kPrefix + entry + ": no such file");
    out.emplace_back(entry);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// What is wrong with a PCD file's header for a cloud of x, y, z: empty when nothing is.
std::string header_problem(const pcl::PCLPointCloud2& blob) {
  // PCL reads any text as a header with defaults: without FIELDS it was none.
  if (blob.fields.empty()) return "not a PCD file (its header names no FIELDS)";
  if (blob.width > beckon::cloud::kMaxWidth || blob.height > beckon::cloud::kMaxHeight)
    return std::to_string(blob.width) + " x " + std::to_string(blob.height) +
           " points is beyond the largest accepted cloud, " +
           std::to_string(beckon::cloud::kMaxWidth) + " x " +
           std::to_string(beckon::cloud::kMaxHeight);
  for (const char* axis : {"x", "y", "z"}) {
    const auto it = std::find_if(blob.fields.begin(), blob.fields.end(),
                                 [&](const pcl::PCLPointField& f) { return f.name == axis; });
    if (it == blob.fields.end()) {
      std::string names;
      for (const pcl::PCLPointField& f : blob.fields) names += (names.empty() ? "" : " ") + f.name;
      return std::string("no field '") + axis + "' (FIELDS " + (names.empty() ? "none" : names) +
             ")";
    }
    if (it->datatype != pcl::PCLPointField::FLOAT32)
      return std::string("field '") + axis + "' is not a 4-byte float (TYPE F, SIZE 4)";
  }
  return {};
}

// Checks that a file is there, readable, and a PCD of x, y, z; throws naming it.
void check_header(const fs::path& file) {
  if (!std::ifstream(file, std::ios::binary))
    throw std::runtime_error(kPrefix + file.string() + ": cannot read the file");
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_start = 0;
  if (reader.readHeader(file.string(), blob, origin, orientation, version, data_type, data_start) <
      0)
    throw std::runtime_error(kPrefix + file.string() +
                             ": not a PCD file (its header does not parse)");
  if (const std::string why = header_problem(blob); !why.empty())
    throw std::runtime_error(kPrefix + file.string() + ": " + why);
  // DATA binary: the points follow the header, point_step bytes each; a short file was cut off.
  if (data_type == 1) {
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(file, ec);
    const std::uintmax_t need =
        std::uintmax_t{data_start} + std::uintmax_t{blob.point_step} * blob.width * blob.height;
    if (!ec && size < need)
      throw std::runtime_error(kPrefix + file.string() + ": truncated (" + std::to_string(size) +
                               " bytes; its header needs " + std::to_string(need) + ")");
  }
}

// The cloud of a PCD file, organised or not; NaN points stay NaN. `optical`: the file is in a
// camera's optical frame (x right, y down, z ahead), turned into REP 103 (x ahead, y left, z up).
OrganisedCloud load(const fs::path& file, bool optical) {
  check_header(file);
  pcl::PCLPointCloud2 blob;
  if (pcl::io::loadPCDFile(file.string(), blob) < 0)
    throw std::runtime_error(kPrefix + file.string() +
                             ": malformed PCD (PCL could not read its data: truncated?)");
  if (const std::string why = header_problem(blob); !why.empty())
    throw std::runtime_error(kPrefix + file.string() + ": " + why);
  pcl::PointCloud<pcl::PointXYZ> points;
  pcl::fromPCLPointCloud2(blob, points);
  OrganisedCloud out;
  out.width = points.width;
  out.height = points.height;
  if (points.size() != std::size_t{out.width} * out.height)
    throw std::runtime_error(kPrefix + file.string() + ": holds " + std::to_string(points.size()) +
                             " points, not WIDTH x HEIGHT " + std::to_string(out.width) + " x " +
                             std::to_string(out.height));
  out.points.reserve(points.size());
  for (const pcl::PointXYZ& p : points) {
    if (optical)
      out.points.push_back({p.z, -p.x, -p.y});
    else
      out.points.push_back({p.x, p.y, p.z});
  }
  return out;
}

class CloudFile : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "cloud.file",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description =
            "Publishes PCD files (organised or not) as sensor_msgs/PointCloud2 (x, y, z float32), "
            "one file per frame at 'rate' Hz, once or looped; NaN points pass through.",
        .license = "Apache-2.0",
        .params = {Param::list("files", beckon::Json::array(),
                               "PCD files in order; an entry may be a folder (its .pcd files, "
                               "sorted by name) or a glob pattern ('clouds/*.pcd', sorted)"),
                   Param::real("rate", 30.0, "frames per second, on the host clock")
                       .range(0.01, 1000)
                       .unit("Hz"),
                   Param::boolean("loop", false,
                                  "start again after the last file (input never finishes)"),
                   Param::string("frame_id", "openni2_depth",
                                 "header.frame_id: the sensor frame (cloud.openni2's and "
                                 "skeleton.openni2's default)"),
                   Param::string("axes", "rep103",
                                 "the files' axes: rep103 (x ahead, y left, z up: sent as they "
                                 "are) or optical (a camera's x right, y down, z ahead: turned "
                                 "into REP 103)")
                       .one_of({"rep103", "optical"})},
        .topics = {beckon::writes<sensor_msgs_msg_dds__PointCloud2_>(
            "cloud", "sensors/cloud", beckon::Qos::sensor,
            "one organised (or unorganised) cloud per file, x y z float32, point_step 16")}};
  }

  void on_configure() override {
    out_ = publisher<sensor_msgs_msg_dds__PointCloud2_>("cloud");
    period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / param<double>("rate")));
    loop_ = param<bool>("loop");
    frame_id_ = param<std::string>("frame_id");
    optical_ = param<std::string>("axes") == "optical";
    files_.clear();
    for (const std::string& entry : param<std::vector<std::string>>("files"))
      for (fs::path& f : expand(entry)) files_.push_back(std::move(f));
    // Every header is read now (not the data: a long sequence would not fit in memory), so a
    // missing, unreadable or malformed file is named before anything is played.
    for (const fs::path& f : files_) check_header(f);
    sent_ = 0;
    failed_ = 0;
    next_file_ = 0;
    if (files_.empty()) {
      log_warn("no files: nothing to play");
      next_ = after(beckon::nanoseconds(0), [this] { input_finished(); });
      return;
    }
    start_ns_ = -1;
    next_ = after(beckon::nanoseconds(0), [this] { send(); });
  }

  void on_cleanup() override { files_.clear(); }

 private:
  void send() {
    if (start_ns_ < 0) start_ns_ = now_ns();
    const fs::path& file = files_[next_file_];
    try {
      const beckon::Sample<sensor_msgs_msg_dds__PointCloud2_> msg =
          beckon::cloud::to_pointcloud2(load(file, optical_), frame_id_, now_ns());
      if (!out_.publish(*msg)) log_warn("could not publish the cloud of ", file.string());
    } catch (const std::exception& e) {  // changed since configure
      log_error(e.what(), " (skipped)");
      ++failed_;
    }
    ++sent_;
    if (++next_file_ == files_.size()) {
      if (!loop_ || failed_ == files_.size()) {
        log_info("played ", files_.size(), " cloud file(s)");
        input_finished();
        return;
      }
      next_file_ = 0;
      failed_ = 0;
    }
    // Frame n is due at start + n periods: no drift, however long a file takes to read.
    const std::int64_t due = start_ns_ + static_cast<std::int64_t>(sent_) * period_ns_;
    next_ =
        after(beckon::nanoseconds(std::max<std::int64_t>(0, due - now_ns())), [this] { send(); });
  }

  beckon::Publisher<sensor_msgs_msg_dds__PointCloud2_> out_;
  std::int64_t period_ns_ = 33'333'333;
  bool loop_ = false, optical_ = false;
  std::string frame_id_;
  std::vector<fs::path> files_;
  std::size_t next_file_ = 0;
  std::uint64_t sent_ = 0;  // frames due so far (published or skipped)
  std::size_t failed_ = 0;  // files of this pass that could not be read
  std::int64_t start_ns_ = -1;
  beckon::Timer next_;  // the next frame, when it is due
};

}  // namespace

BECKON_PLUGIN(CloudFile)
