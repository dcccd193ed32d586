// The Scitos navigation simulator's core (plugins/backends/scitos/occupancy.hpp): map_server maps
// (YAML + PGM written here), their errors, and A* paths that keep the robot's radius from walls.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "beckon/nav/occupancy.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace beckon::nav;

namespace {

using beckon::test::TempDir;

// A binary PGM: rows top to bottom as the image stores them; 0 = black (occupied), 254 = free.
fs::path write_pgm(const TempDir& dir, const std::string& name, const std::vector<std::string>& rows) {
  std::string bytes = "P5\n" + std::to_string(rows[0].size()) + " " + std::to_string(rows.size()) + "\n255\n";
  for (const std::string& row : rows)
    for (const char c : row) bytes += static_cast<char>(c == '#' ? 0 : c == '?' ? 205 : 254);
  return dir.write(name, bytes);
}

// 40 x 20 cells of 0.1 m: a wall at x = 2.0 .. 2.1 m from the floor up to y = 1.6 m.
fs::path wall_map(const TempDir& dir) {
  std::vector<std::string> rows;
  for (int r = 0; r < 20; ++r) {  // image row 0 is the top: y = 1.9 .. 2.0
    std::string row(40, '.');
    if (r >= 4) row[20] = '#';
    rows.push_back(row);
  }
  write_pgm(dir, "wall.pgm", rows);
  return dir.write("wall.yaml", "image: wall.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                                "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
}

// True when every point of the path is at least `radius` from every occupied or unknown cell.
bool clear_of_walls(const OccupancyGrid& g, const Plan& plan, double radius) {
  for (std::size_t k = 1; k < plan.waypoints.size(); ++k) {
    const Point a = plan.waypoints[k - 1], b = plan.waypoints[k];
    for (double t = 0; t <= 1; t += 0.01) {
      const Point p{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
      for (int r = 0; r < g.height(); ++r)
        for (int c = 0; c < g.width(); ++c)
          if (g.at(c, r) != OccupancyGrid::Cell::free) {
            // Distance from p to the cell's square.
            const Point lo = g.centre(c, r);
            const double h = g.resolution() / 2;
            const double dx = std::max(0.0, std::abs(p.x - lo.x) - h), dy = std::max(0.0, std::abs(p.y - lo.y) - h);
            if (std::hypot(dx, dy) < radius - g.resolution()) return false;  // within a cell's rounding
          }
    }
  }
  return true;
}

TEST(OccupancyMap, ReadsMapServerFilesTheRightWayUp) {
  TempDir dir;
  const OccupancyGrid g = OccupancyGrid::load(wall_map(dir));
  EXPECT_EQ(g.width(), 40);
  EXPECT_EQ(g.height(), 20);
  EXPECT_EQ(g.at(20, 0), OccupancyGrid::Cell::occupied);   // the wall starts at the floor (y = 0)...
  EXPECT_EQ(g.at(20, 19), OccupancyGrid::Cell::free);      // ...and leaves a gap at the top
  EXPECT_EQ(g.cell_of({2.05, 0.05}), std::make_pair(20, 0));
  EXPECT_NEAR(g.centre(20, 0).x, 2.05, 1e-12);
  write_pgm(dir, "grey.pgm", {"?.", ".#"});
  const OccupancyGrid grey = OccupancyGrid::load(
      dir.write("grey.yaml", "image: grey.pgm\nresolution: 1\norigin: [-1, -1, 0]\nnegate: 0\n"));
  EXPECT_EQ(grey.at(0, 1), OccupancyGrid::Cell::unknown);  // top-left pixel is the top row
  EXPECT_EQ(grey.at(1, 0), OccupancyGrid::Cell::occupied);
  EXPECT_EQ(grey.cell_of({-0.5, 0.5}), std::make_pair(0, 1));
}

TEST(OccupancyMap, BadMapFilesAreNamed) {
  TempDir dir;
  const auto error = [&](const std::string& yaml) {
    try {
      OccupancyGrid::load(dir.write("m.yaml", yaml));
    } catch (const MapError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  write_pgm(dir, "ok.pgm", {".."});
  EXPECT_NE(error("image: missing.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n").find("missing.pgm: cannot read the map image"),
            std::string::npos);
  EXPECT_NE(error("image: ok.pgm\norigin: [0, 0, 0]\n").find("no 'resolution'"), std::string::npos);
  EXPECT_NE(error("image: ok.pgm\nresolution: fine\norigin: [0, 0, 0]\n").find("m.yaml:2: 'resolution' must be a number"),
            std::string::npos);
  EXPECT_NE(error("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 1.57]\n").find("rotated map"), std::string::npos);
  EXPECT_NE(error("image: ok.pgm\nresolution: 0.1\norigin: [0, 0]\n").find("[x, y, yaw]"), std::string::npos);
  EXPECT_NE(error("image: [ok.pgm\n").find("not YAML"), std::string::npos);
  EXPECT_THROW(OccupancyGrid::load(dir.path() / "absent.yaml"), MapError);
}

TEST(OccupancyPath, GoesThroughTheGapKeepingItsRadiusFromTheWall) {
  TempDir dir;
  const OccupancyGrid g = OccupancyGrid::load(wall_map(dir));
  std::string why;
  const auto plan = plan_path(g, {0.5, 0.5}, {3.5, 0.5}, 0.15, &why);
  ASSERT_TRUE(plan) << why;
  EXPECT_TRUE(clear_of_walls(g, *plan, 0.15));
  // Up to the gap (y >= 1.6 + 0.15), over and down: about 2 x hypot(1.5, 1.3) = 4.0 m, and far
  // more than the 3 m straight line through the wall.
  EXPECT_GT(plan->length_m, 3.8);
  EXPECT_LT(plan->length_m, 4.3);
  EXPECT_LE(plan->waypoints.size(), 5u);  // shortened: start, a corner or two, goal
  EXPECT_DOUBLE_EQ(plan->waypoints.front().x, 0.5);
  EXPECT_DOUBLE_EQ(plan->waypoints.back().x, 3.5);
  // In the open a straight line.
  const auto straight = plan_path(g, {0.5, 0.5}, {1.5, 1.0}, 0.15);
  ASSERT_TRUE(straight);
  EXPECT_EQ(straight->waypoints.size(), 2u);
  EXPECT_NEAR(straight->length_m, std::hypot(1.0, 0.5), 1e-9);
}

TEST(OccupancyPath, UnreachableAndBadGoalsSayWhy) {
  TempDir dir;
  const OccupancyGrid g = OccupancyGrid::load(wall_map(dir));
  std::string why;
  EXPECT_FALSE(plan_path(g, {0.5, 0.5}, {2.05, 0.5}, 0.15, &why));
  EXPECT_NE(why.find("goal is in an obstacle"), std::string::npos) << why;
  EXPECT_FALSE(plan_path(g, {0.5, 0.5}, {9, 9}, 0.15, &why));
  EXPECT_NE(why.find("goal is outside the map"), std::string::npos) << why;
  EXPECT_FALSE(plan_path(g, {-1, 0.5}, {3.5, 0.5}, 0.15, &why));
  EXPECT_NE(why.find("start is outside"), std::string::npos) << why;
  // A robot too wide for the 0.4 m gap: cut off.
  EXPECT_FALSE(plan_path(g, {0.5, 0.5}, {3.5, 0.5}, 0.3, &why));
  EXPECT_NE(why.find("cannot be reached"), std::string::npos) << why;
  // Unknown space is not driven through.
  std::vector<OccupancyGrid::Cell> cells(10 * 3, OccupancyGrid::Cell::free);
  for (int r = 0; r < 3; ++r) cells[std::size_t(r) * 10 + 5] = OccupancyGrid::Cell::unknown;
  const OccupancyGrid fog(10, 3, 0.5, {0, 0}, cells);
  EXPECT_FALSE(plan_path(fog, {0.5, 0.5}, {4.5, 0.5}, 0.1, &why));
}

}  // namespace
