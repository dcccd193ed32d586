// beckon plot route BUS_LOG -o OUT.png [--map MAP.yaml] [--title TEXT] [--odom TOPIC]
// The route a robot drove in a run (`beckon run --bus-log`), drawn from its nav_msgs/Odometry,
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

#include "beckon/recording/recording.hpp"
#include "beckon/nav/occupancy.hpp"
#include "beckon/plot/path.hpp"

namespace {

constexpr const char* kUsage =
    "usage: beckon plot route BUS_LOG -o OUT.png [--map MAP.yaml] [--title TEXT] [--odom TOPIC]\n"
    "  the route in BUS_LOG's odometry (default topic rt/odom) with a marker per sentence on\n"
    "  beckon/intent, over a map_server occupancy map\n";

double number(const beckon::Json& j, std::initializer_list<const char*> path) {
  const beckon::Json* cur = &j;
  for (const char* key : path) {
    cur = cur->is_object() ? cur->find(key) : nullptr;
    if (!cur) return std::nan("");
  }
  return cur->is_number() ? cur->as_double() : std::nan("");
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

int route(const std::vector<std::string>& args) {
  std::string log, out, map_file, title, odom_topic = "rt/odom";
  for (std::size_t i = 0; i < args.size(); ++i) {
    const bool value = i + 1 < args.size();
    if ((args[i] == "-o" || args[i] == "--output") && value)
      out = args[++i];
    else if (args[i] == "--map" && value)
      map_file = args[++i];
    else if (args[i] == "--title" && value)
      title = args[++i];
    else if (args[i] == "--odom" && value)
      odom_topic = args[++i];
    else if (log.empty() && args[i].rfind('-', 0) != 0)
      log = args[i];
    else {
      std::cerr << "beckon plot route: unexpected argument '" << args[i] << "'\n" << kUsage;
      return 2;
    }
  }
  if (log.empty() || out.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  std::vector<beckon::plot::PathPose> path;
  std::vector<beckon::plot::PathMarker> markers;
  beckon::recording::Reader reader(log);
  while (const auto s = reader.next()) {
    try {
      if (s->topic == odom_topic) {
        const beckon::Json& pose = s->data.at("pose").at("pose");
        const double x = number(pose, {"orientation", "x"}), y = number(pose, {"orientation", "y"});
        const double z = number(pose, {"orientation", "z"}), w = number(pose, {"orientation", "w"});
        path.push_back({number(pose, {"position", "x"}), number(pose, {"position", "y"}),
                        std::atan2(2 * (w * z + x * y), w * w + x * x - y * y - z * z)});
      } else if (s->topic == "beckon/intent") {
        const std::string text = s->data.find("text") ? s->data.at("text").as_string() : "";
        markers.push_back({path.empty() ? beckon::plot::PathPose{std::nan(""), 0, 0} : path.back(),
                           text.empty() ? s->data.at("action").as_string() : text});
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
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << kUsage;
    return args.empty() ? 2 : 0;
  }
  if (args[0] != "route") {
    std::cerr << "beckon plot: unknown plot '" << args[0] << "' (known: route)\n" << kUsage;
    return 2;
  }
  try {
    return route({args.begin() + 1, args.end()});
  } catch (const std::exception& e) {  // a bad log line, map or output file, named in the message
    std::cerr << "beckon plot route: " << e.what() << "\n";
    return 2;
  }
}
