#include "beckon/nav/occupancy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace beckon::nav {
namespace fs = std::filesystem;

OccupancyGrid::OccupancyGrid(int width, int height, double resolution, Point origin, std::vector<Cell> cells)
    : width_(width), height_(height), resolution_(resolution), origin_(origin), cells_(std::move(cells)) {
  if (width <= 0 || height <= 0 || !(resolution > 0) || cells_.size() != std::size_t(width) * std::size_t(height))
    throw MapError("an occupancy grid needs width x height cells and a resolution > 0");
}


std::pair<int, int> OccupancyGrid::cell_of(Point p) const {
  return {int(std::floor((p.x - origin_.x) / resolution_)), int(std::floor((p.y - origin_.y) / resolution_))};
}

Point OccupancyGrid::centre(int col, int row) const {
  return {origin_.x + (col + 0.5) * resolution_, origin_.y + (row + 0.5) * resolution_};
}

namespace {

// Cells a robot centre may occupy: free, and no occupied or unknown cell within the radius;
// beyond the map's edge is unknown too.
std::vector<std::uint8_t> passable(const OccupancyGrid& g, double radius) {
  const int reach = int(std::ceil(radius / g.resolution()));
  std::vector<std::uint8_t> ok(std::size_t(g.width()) * std::size_t(g.height()), 1);
  for (int r = -reach; r < g.height() + reach; ++r)
    for (int c = -reach; c < g.width() + reach; ++c) {
      if (g.inside(c, r) && g.at(c, r) == OccupancyGrid::Cell::free) continue;
      for (int dr = -reach; dr <= reach; ++dr)
        for (int dc = -reach; dc <= reach; ++dc)
          if (g.inside(c + dc, r + dr) && std::hypot(dc, dr) * g.resolution() <= radius)
            ok[std::size_t(r + dr) * std::size_t(g.width()) + std::size_t(c + dc)] = 0;
    }
  return ok;
}

}  // namespace

std::optional<Plan> plan_path(const OccupancyGrid& g, Point start, Point goal, double radius, std::string* why) {
  const auto fail = [&](std::string reason) -> std::optional<Plan> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  const std::vector<std::uint8_t> ok = passable(g, radius);
  const auto index = [&](int c, int r) { return std::size_t(r) * std::size_t(g.width()) + std::size_t(c); };
  const auto [sc, sr] = g.cell_of(start);
  const auto [gc, gr] = g.cell_of(goal);
  if (!g.inside(sc, sr)) return fail("the start is outside the map");
  if (!g.inside(gc, gr)) return fail("the goal is outside the map");
  if (!ok[index(sc, sr)]) return fail("the start is in an obstacle or closer than the robot's radius to one");
  if (!ok[index(gc, gr)]) return fail("the goal is in an obstacle or closer than the robot's radius to one");

  // A* with the octile distance (exact for 8-connected moves, so the first path found is shortest).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> cost(ok.size(), inf);
  std::vector<std::int64_t> from(ok.size(), -1);
  const auto h = [&](int c, int r) {
    const double dx = std::abs(c - gc), dy = std::abs(r - gr);
    return std::max(dx, dy) + (std::sqrt(2.0) - 1) * std::min(dx, dy);
  };
  using Entry = std::pair<double, std::size_t>;  // f, cell
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[index(sc, sr)] = 0;
  open.push({h(sc, sr), index(sc, sr)});
  const std::size_t target = index(gc, gr);
  while (!open.empty()) {
    const auto [f, cell] = open.top();
    open.pop();
    if (cell == target) break;
    const int c = int(cell % std::size_t(g.width())), r = int(cell / std::size_t(g.width()));
    if (f - h(c, r) > cost[cell] + 1e-9) continue;  // a stale entry
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        if ((dr == 0 && dc == 0) || !g.inside(c + dc, r + dr)) continue;
        const std::size_t next = index(c + dc, r + dr);
        // A diagonal step may not cut the corner of a blocked cell.
        if (!ok[next] || (dr && dc && (!ok[index(c + dc, r)] || !ok[index(c, r + dr)]))) continue;
        const double step = (dr && dc) ? std::sqrt(2.0) : 1.0;
        if (cost[cell] + step < cost[next]) {
          cost[next] = cost[cell] + step;
          from[next] = std::int64_t(cell);
          open.push({cost[next] + h(c + dc, r + dr), next});
        }
      }
  }
  if (!std::isfinite(cost[target])) return fail("no path: the goal cannot be reached from here");

  std::vector<std::pair<int, int>> cells;
  for (std::int64_t at = std::int64_t(target); at >= 0; at = from[std::size_t(at)])
    cells.emplace_back(int(std::size_t(at) % std::size_t(g.width())), int(std::size_t(at) / std::size_t(g.width())));
  std::reverse(cells.begin(), cells.end());
  // Shortcuts: from each kept point, the farthest later cell in sight (every cell the straight
  // segment crosses, sampled at a quarter cell, passable).
  const auto in_sight = [&](std::pair<int, int> a, std::pair<int, int> b) {
    const double steps = std::ceil(std::hypot(b.first - a.first, b.second - a.second) * 4);
    for (double s = 0; s <= steps; ++s) {
      const double t = steps == 0 ? 0 : s / steps;
      const int c = int(std::lround(a.first + t * (b.first - a.first))), r = int(std::lround(a.second + t * (b.second - a.second)));
      if (!ok[index(c, r)]) return false;
    }
    return true;
  };
  Plan plan;
  plan.waypoints.push_back(start);
  std::size_t i = 0;
  while (i + 1 < cells.size()) {
    std::size_t j = cells.size() - 1;
    while (j > i + 1 && !in_sight(cells[i], cells[j])) --j;
    if (j + 1 < cells.size()) plan.waypoints.push_back(g.centre(cells[j].first, cells[j].second));
    i = j;
  }
  plan.waypoints.push_back(goal);
  for (std::size_t k = 1; k < plan.waypoints.size(); ++k)
    plan.length_m += std::hypot(plan.waypoints[k].x - plan.waypoints[k - 1].x, plan.waypoints[k].y - plan.waypoints[k - 1].y);
  return plan;
}

}  // namespace beckon::nav
