// map_server map files: the YAML (yaml-cpp) and its image (OpenCV, when beckon is built with it).
#include <yaml-cpp/yaml.h>

#include <cmath>

#if BECKON_NAV_WITH_OPENCV
#include <opencv2/imgcodecs.hpp>
#endif

#include "beckon/nav/occupancy.hpp"

namespace beckon::nav {
namespace fs = std::filesystem;

OccupancyGrid OccupancyGrid::load(const fs::path& yaml) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml.string());
  } catch (const YAML::BadFile&) {
    throw MapError(yaml.string() + ": cannot read the map file");
  } catch (const YAML::ParserException& e) {
    throw MapError(yaml.string() + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  const auto field = [&](const char* name) {
    const YAML::Node n = root[name];
    if (!n) throw MapError(yaml.string() + ": the map file has no '" + name + "'");
    return n;
  };
  const auto number = [&](const YAML::Node& n, const char* name) {
    try {
      const double v = n.as<double>();
      if (std::isfinite(v)) return v;
    } catch (const YAML::Exception&) {
    }
    throw MapError(yaml.string() + ":" + std::to_string(n.Mark().line + 1) + ": '" + name + "' must be a number");
  };
  if (!root.IsMap()) throw MapError(yaml.string() + ": a map file is a mapping (image, resolution, origin, ...)");
  const fs::path image = [&] {
    const fs::path p = field("image").as<std::string>();
    return p.is_absolute() ? p : yaml.parent_path() / p;
  }();
  const double resolution = number(field("resolution"), "resolution");
  const YAML::Node origin = field("origin");
  if (!origin.IsSequence() || origin.size() != 3)
    throw MapError(yaml.string() + ":" + std::to_string(origin.Mark().line + 1) + ": 'origin' must be [x, y, yaw]");
  const Point at{number(origin[0], "origin"), number(origin[1], "origin")};
  if (number(origin[2], "origin") != 0)
    throw MapError(yaml.string() + ":" + std::to_string(origin.Mark().line + 1) + ": a rotated map (origin yaw) is not supported");
  const bool negate = root["negate"] && number(root["negate"], "negate") != 0;
  const double occupied = root["occupied_thresh"] ? number(root["occupied_thresh"], "occupied_thresh") : 0.65;
  const double free = root["free_thresh"] ? number(root["free_thresh"], "free_thresh") : 0.196;
  if (!(resolution > 0) || !(free < occupied))
    throw MapError(yaml.string() + ": resolution must be > 0 and free_thresh < occupied_thresh");

  if (!fs::is_regular_file(image))
    throw MapError(image.string() + ": cannot read the map image (named by " + yaml.string() + ")");
#if BECKON_NAV_WITH_OPENCV
  const cv::Mat pixels = cv::imread(image.string(), cv::IMREAD_GRAYSCALE);
  if (pixels.empty()) throw MapError(image.string() + ": cannot read the map image (named by " + yaml.string() + ")");
  std::vector<Cell> cells(std::size_t(pixels.rows) * std::size_t(pixels.cols));
  for (int r = 0; r < pixels.rows; ++r)
    for (int c = 0; c < pixels.cols; ++c) {
      const double value = pixels.at<std::uint8_t>(r, c) / 255.0;
      const double p = negate ? value : 1.0 - value;  // map_server: dark = occupied
      // The image's top row is the map's highest y: row 0 of the grid is the image's last.
      cells[std::size_t(pixels.rows - 1 - r) * std::size_t(pixels.cols) + std::size_t(c)] =
          p > occupied ? Cell::occupied : p < free ? Cell::free : Cell::unknown;
    }
  return OccupancyGrid(pixels.cols, pixels.rows, resolution, at, std::move(cells));
#else
  (void)negate, (void)at, (void)resolution, (void)occupied, (void)free;
  throw MapError(image.string() + ": cannot read map images: beckon was built without OpenCV (BECKON_WITH_OPENCV=OFF)");
#endif
}

}  // namespace beckon::nav
