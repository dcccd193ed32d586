// The path a robot drove, with the commands it executed on the way, as a PNG. OpenCV stays behind
// this header.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace beckon::plot {

struct PathPose {
  double x = 0, y = 0;  // metres, odometry frame (REP 103: x ahead at start, y to the left)
  double yaw = 0;       // rad, counter-clockwise
};

struct PathMarker {
  PathPose pose;      // where the robot was when the command was executed
  std::string label;  // e.g. "forward 2.00 m (speech+gesture)"
};

// An occupancy map drawn under the path, in the path's frame: occupied cells dark, unknown light.
struct PathMap {
  int width = 0, height = 0;          // cells
  double resolution = 0.05;           // m per cell
  double origin_x = 0, origin_y = 0;  // m: the outer corner of cell (0, 0), the lowest x and y
  std::vector<std::uint8_t> cells;    // row 0 at the bottom: 0 free, 1 occupied, 2 unknown
};

// An object of the world drawn as its footprint with its name (deictic deployments).
struct PathObject {
  double x = 0, y = 0;            // centre, m
  double half_x = 0, half_y = 0;  // half-sizes, m (0: a small square)
  std::string label;
};

// The robot's path as a PNG: the path as a line, the start pose and the end pose as arrows
// (heading), a numbered dot per marker with a legend listing "N label", metre grid with axis
// labels, equal scale on both axes, x to the right and y up, a margin so that a path of length
// zero (robot only turned) still gives a sensible ~2 m x 2 m view. Non-finite poses are skipped.
// Throws std::runtime_error naming the file when it cannot be written or when path is empty (or
// holds no finite pose). With a map, the view takes in the whole map and the map is drawn first;
// objects are taken into the view too and drawn under the path.
void write_path_png(const std::string& file, const std::string& title,
                    const std::vector<PathPose>& path, const std::vector<PathMarker>& markers,
                    const PathMap* map = nullptr, const std::vector<PathObject>& objects = {});

}  // namespace beckon::plot
