// beckon-plot (`beckon plot route BUS_LOG -o OUT.png [--map MAP.yaml] [--title TEXT] [--odom TOPIC]`):
// the route a robot drove in a run (`beckon run --bus-log`), drawn from its nav_msgs/Odometry,
// with a numbered marker per understood sentence (beckon/intent) where the robot was when it came,
// over the deployment's occupancy map when one is given. Exit codes: 0 drawn, 2 bad input.
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "beckon/cli/cli.hpp"
#include "beckon/geometry/ros.hpp"
#include "beckon/recording/recording.hpp"
#include "beckon/nav/occupancy.hpp"
#include "beckon/plot/path.hpp"

namespace {

double number(const beckon::Json& j, std::initializer_list<const char*> path) {
  const beckon::Json* cur = &j;
  for (const char* key : path) {
    cur = beckon::json::find(*cur, key);
    if (!cur) return std::nan("");
  }
  return cur->is_number() ? beckon::json::to_double(*cur) : std::nan("");
}

beckon::plot::PathMap map_of(const beckon::nav::OccupancyGrid& g) {
  beckon::plot::PathMap m;
  m.width = g.width();
  m.height = g.height();
  m.resolution = g.resolution();
  m.origin_x = g.origin().x;
  m.origin_y = g.origin().y;
  m.cells.reserve(std::size_t(m.width) * std::size_t(m.height));
  for (int r = 0; r < m.height; ++r)
    for (int c = 0; c < m.width; ++c) m.cells.push_back(static_cast<std::uint8_t>(g.at(c, r)));
  return m;
}

struct RouteOptions {
  std::string log, out, map_file, title, odom_topic = "rt/odom";
};

int route(const RouteOptions& o) {
  const std::string &log = o.log, &out = o.out, &map_file = o.map_file, &title = o.title, &odom_topic = o.odom_topic;
  std::vector<beckon::plot::PathPose> path;
  std::vector<beckon::plot::PathMarker> markers;
  beckon::recording::Reader reader(log);
  while (const auto s = reader.next()) {
    try {
      if (s->topic == odom_topic) {
        const beckon::Json& pose = beckon::json::at(beckon::json::at(s->data, "pose"), "pose");
        const double x = number(pose, {"orientation", "x"}), y = number(pose, {"orientation", "y"});
        const double z = number(pose, {"orientation", "z"}), w = number(pose, {"orientation", "w"});
        path.push_back({number(pose, {"position", "x"}), number(pose, {"position", "y"}),
                        beckon::geometry::yaw_of({x, y, z, w})});
      } else if (s->topic == "beckon/intent") {
        const beckon::Json* text_member = beckon::json::find(s->data, "text");
        const std::string text = text_member ? beckon::json::to_string(*text_member) : "";
        markers.push_back({path.empty() ? beckon::plot::PathPose{std::nan(""), 0, 0} : path.back(),
                           text.empty() ? beckon::json::to_string(beckon::json::at(s->data, "action")) : text});
      }
    } catch (const beckon::JsonError& e) {
      throw std::runtime_error(log + ":" + std::to_string(s->line) + ": " + s->topic + ": " +
                               e.what());
    }
  }
  if (path.empty()) {
    std::cerr << "beckon plot route: " << log << " has no " << odom_topic << " samples\n";
    return 2;
  }
  std::optional<beckon::plot::PathMap> map;
  if (!map_file.empty()) map = map_of(beckon::nav::OccupancyGrid::load(map_file));
  beckon::plot::write_path_png(out, title.empty() ? "route of " + log : title, path, markers,
                               map ? &*map : nullptr);
  std::cout << "wrote " << out << " (" << path.size() << " poses, " << markers.size()
            << " sentences)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  beckon::cli::Command app("beckon plot", "route ...", "Pictures of runs. Exit codes: 0 drawn, 2 bad input.");
  app.require_subcommand(1);
  RouteOptions o;
  CLI::App* route_cmd = beckon::cli::subcommand(
      app, "route", "BUS_LOG -o OUT.png [--map MAP.yaml] [--title TEXT] [--odom TOPIC]",
      "The route in BUS_LOG's odometry with a marker per sentence on beckon/intent, over a map_server\n"
      "occupancy map.");
  route_cmd->add_option("BUS_LOG", o.log, "a run's bus log (beckon run --bus-log)")->required();
  route_cmd->add_option("-o,--output", o.out, "the picture to write")->type_name("OUT.png")->required();
  route_cmd->add_option("--map", o.map_file, "map_server map (YAML) to draw under the route")->type_name("MAP.yaml");
  route_cmd->add_option("--title", o.title, "the picture's title (default: route of BUS_LOG)");
  route_cmd->add_option("--odom", o.odom_topic, "nav_msgs/Odometry topic of the route")->type_name("TOPIC");
  if (const auto done = beckon::cli::parse(app, argc, argv)) return *done;
  try {
    return route(o);
  } catch (const std::exception& e) {  // a bad log line, map or output file, named in the message
    std::cerr << "beckon plot route: " << e.what() << "\n";
    return 2;
  }
}
