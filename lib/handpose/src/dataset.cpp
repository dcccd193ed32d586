#include "beckon/handpose/dataset.hpp"

#include <pcl/io/pcd_io.h>

#include <charconv>
#include <fstream>
#include <sstream>

#include "pcl_convert.hpp"

namespace beckon::handpose {
namespace {

constexpr const char* kHeader =
    "file\tlabel\thand\tperson\tjoint_x\tjoint_y\tjoint_z\tzone\twrist_x\twrist_y\twrist_z\telbow_"
    "x\telbow_"
    "y\telbow_z";

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    out.push_back(line.substr(start, tab - start));
    if (tab == std::string::npos) return out;
    start = tab + 1;
  }
}

}  // namespace

Dataset Dataset::load(const std::filesystem::path& folder) {
  const auto index = folder / "index.tsv";
  std::ifstream in(index);
  if (!in) throw DatasetError(index.string() + ": cannot open (a dataset folder holds index.tsv)");
  Dataset data{folder, {}};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line.front() == '#' || (number == 1 && line.rfind("file\t", 0) == 0))
      continue;
    const auto where = [&](const std::string& what) {
      return DatasetError(index.string() + ":" + std::to_string(number) + ": " + what);
    };
    const auto f = split_tabs(line);
    if (f.size() != 8 && f.size() != 14)
      throw where(std::to_string(f.size()) + " fields, expected 8 or 14 (" + kHeader + ")");
    LabelledCloud c;
    c.file = f[0];
    c.label = f[1];
    const auto side = pointing::parse_side(f[2]);
    if (!side) throw where("hand '" + f[2] + "': left or right");
    c.hand = *side;
    c.person = f[3];
    const auto point_at = [&](std::size_t first) {
      float xyz[3];
      for (std::size_t i = 0; i < 3; ++i) {
        const std::string& t = f[first + i];
        try {
          std::size_t used = 0;
          xyz[i] = std::stof(t, &used);
          if (used != t.size() || !std::isfinite(xyz[i])) throw std::invalid_argument(t);
        } catch (const std::exception&) {
          throw where("coordinate '" + t + "' is not a finite number");
        }
      }
      return geometry::Point3f{xyz[0], xyz[1], xyz[2]};
    };
    c.joint = point_at(4);
    if (f.size() == 14) {
      c.wrist = point_at(8);
      c.elbow = point_at(11);
    }
    const auto zone = pointing::parse_zone(f[7]);
    if (!zone) throw where("zone '" + f[7] + "': above_neck, neck_to_hips, below_hips or unknown");
    c.zone = *zone;
    if (c.file.empty() || c.label.empty()) throw where("file and label must not be empty");
    data.clouds.push_back(std::move(c));
  }
  return data;
}

void Dataset::save_index() const {
  std::filesystem::create_directories(folder);
  std::ofstream out(folder / "index.tsv");
  out << kHeader << '\n';
  for (const LabelledCloud& c : clouds) {
    out << c.file << '\t' << c.label << '\t' << pointing::to_string(c.hand) << '\t' << c.person
        << '\t' << c.joint.x << '\t' << c.joint.y << '\t' << c.joint.z << '\t'
        << pointing::to_string(c.zone);
    if (c.wrist && c.elbow)
      out << '\t' << c.wrist->x << '\t' << c.wrist->y << '\t' << c.wrist->z << '\t' << c.elbow->x
          << '\t' << c.elbow->y << '\t' << c.elbow->z;
    out << '\n';
  }
  if (!out) throw DatasetError((folder / "index.tsv").string() + ": cannot write");
}

geometry::OrganisedCloud load_pcd(const std::filesystem::path& file) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::PCDReader reader;
  // PCL prints its own complaint to stderr as well; ours names the file and is what is thrown.
  if (!std::filesystem::is_regular_file(file)) throw DatasetError(file.string() + ": no such file");
  // PCL 1.13's read() can crash on a file without a usable header (seen on "not a pcd"): the
  // header is read and checked first, and only a plausible file goes on to read().
  pcl::PCLPointCloud2 header;
  int version = 0, type = 0;
  unsigned int data_offset = 0;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  if (reader.readHeader(file.string(), header, origin, orientation, version, type, data_offset) <
          0 ||
      header.width == 0 || header.height == 0)
    throw DatasetError(file.string() + ": not a PCD file (no usable header)");
  bool has_x = false, has_y = false, has_z = false;
  for (const auto& f : header.fields) {
    const bool f32 = f.datatype == pcl::PCLPointField::FLOAT32;
    has_x = has_x || (f.name == "x" && f32);
    has_y = has_y || (f.name == "y" && f32);
    has_z = has_z || (f.name == "z" && f32);
  }
  if (!has_x || !has_y || !has_z)
    throw DatasetError(file.string() + ": the PCD file has no float x, y and z fields");
  if (reader.read(file.string(), cloud) < 0)
    throw DatasetError(file.string() + ": not a readable PCD file with x, y and z");
  geometry::OrganisedCloud out;
  out.width = cloud.width;
  out.height = cloud.height;
  out.points = from_pcl(cloud);
  if (out.points.size() != static_cast<std::size_t>(out.width) * out.height)
    throw DatasetError(file.string() + ": " + std::to_string(out.points.size()) + " points for " +
                       std::to_string(out.width) + "x" + std::to_string(out.height));
  return out;
}

void save_pcd(const std::filesystem::path& file, const geometry::OrganisedCloud& cloud) {
  const auto pcl_cloud = to_pcl(cloud.points, cloud.width, cloud.height);
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  if (pcl::io::savePCDFileBinaryCompressed(file.string(), *pcl_cloud) < 0)
    throw DatasetError(file.string() + ": cannot write");
}

}  // namespace beckon::handpose
