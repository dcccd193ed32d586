// Occupancy maps in ROS map_server's format (a YAML file naming a PGM image) and paths on them:
// A* on the 8-connected grid after growing the obstacles by the robot's radius, then shortened
// along lines of sight. The core of backend.navigation_sim; no
// DDS, and OpenCV (which reads the image) stays in occupancy.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace beckon::nav {

// A map file or image that cannot be used: the message names the file (and line).
class MapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Point {
  double x = 0, y = 0;  // metres, map frame
};

class OccupancyGrid {
 public:
  enum class Cell : std::uint8_t { free, occupied, unknown };

  // map_server YAML: image (relative to the YAML file), resolution (m/cell), origin [x, y, yaw]
  // (yaw must be 0), negate, occupied_thresh, free_thresh (mode trinary).
  static OccupancyGrid load(const std::filesystem::path& yaml);
  // From cells directly, row 0 at the bottom (y = origin.y); for tests and synthetic maps.
  OccupancyGrid(int width, int height, double resolution, Point origin, std::vector<Cell> cells);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  Point origin() const { return origin_; }  // the outer corner of cell (0, 0)
  Cell at(int col, int row) const { return cells_[std::size_t(row) * std::size_t(width_) + std::size_t(col)]; }
  bool inside(int col, int row) const { return col >= 0 && row >= 0 && col < width_ && row < height_; }
  // The cell holding a point, and a cell's centre.
  std::pair<int, int> cell_of(Point p) const;
  Point centre(int col, int row) const;

 private:
  int width_ = 0, height_ = 0;
  double resolution_ = 0.05;
  Point origin_;
  std::vector<Cell> cells_;
};

struct Plan {
  std::vector<Point> waypoints;  // start, the corners, goal
  double length_m = 0;
};

// A path for a round robot of `radius` metres: free cells only (unknown counts as blocked),
// never closer than the radius to an occupied cell or the map's edge. nullopt when there is none, with `why` set:
// the start or the goal outside the map or too close to an obstacle, or the goal cut off.
std::optional<Plan> plan_path(const OccupancyGrid& grid, Point start, Point goal, double radius,
                              std::string* why = nullptr);

}  // namespace beckon::nav
