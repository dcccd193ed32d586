#include "rooms.hpp"

#include <yaml-cpp/yaml.h>

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "beckon/files/files.hpp"

namespace beckon::rooms {
namespace fs = std::filesystem;

// --- k-d tree -------------------------------------------------------------------------------

// nanoflann reads the points through this adaptor (its dataset interface).
struct KdTree::Index {
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Index>, Index, 2>;

  explicit Index(std::vector<std::pair<std::string, Point>> p) : points(std::move(p)) { tree.buildIndex(); }

  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return dim == 0 ? points[i].second.x : points[i].second.y; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;  // nanoflann computes it
  }

  std::vector<std::pair<std::string, Point>> points;
  Tree tree{2, *this, nanoflann::KDTreeSingleIndexAdaptorParams(10)};
};

KdTree::KdTree() = default;
KdTree::KdTree(std::vector<std::pair<std::string, Point>> points) : index_(std::make_unique<Index>(std::move(points))) {}
KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

std::size_t KdTree::size() const { return index_ ? index_->points.size() : 0; }

std::vector<Nearby> KdTree::nearest(Point q, std::size_t k) const {
  std::vector<Nearby> best;
  k = std::min(k, size());
  if (k == 0) return best;
  const double query[2] = {q.x, q.y};
  std::vector<std::uint32_t> indices(k);
  std::vector<double> squared(k);
  k = index_->tree.knnSearch(query, k, indices.data(), squared.data());
  // Every point as far as the k-th too, so that ties are broken by name, not by the tree's order.
  std::vector<std::pair<std::uint32_t, double>> within;
  index_->tree.radiusSearch(query, squared[k - 1] * (1 + 1e-12) + 1e-300, within, nanoflann::SearchParams());
  for (const auto& [i, d2] : within) {
    const auto& [name, p] = index_->points[i];
    best.push_back({name, p, std::hypot(p.x - q.x, p.y - q.y)});
  }
  std::sort(best.begin(), best.end(), [](const Nearby& a, const Nearby& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.name < b.name);
  });
  best.resize(std::min(best.size(), k));
  return best;
}

// --- the map ------------------------------------------------------------------------------

namespace {

bool valid_name(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::string at(const fs::path& file, const YAML::Node& n) {
  return file.string() + ":" + std::to_string(n.Mark().line + 1);
}

}  // namespace

RoomMap RoomMap::load(const fs::path& file, bool missing_is_empty) {
  RoomMap map;
  if (!fs::exists(file)) {
    if (missing_is_empty) return map;
    throw RoomsError(file.string() + ": no rooms file");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::ParserException& e) {
    throw RoomsError(file.string() + ":" + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw RoomsError(file.string() + ": cannot read: " + e.what());
  }
  if (!root.IsMap() || !root["rooms"])
    throw RoomsError(file.string() + ": a rooms file is a mapping with 'rooms: {name: [x, y], ...}'");
  const YAML::Node rooms = root["rooms"];
  if (rooms.IsNull()) return map;  // "rooms:" with nothing yet
  if (!rooms.IsMap()) throw RoomsError(at(file, rooms) + ": 'rooms' must map names to [x, y]");
  for (const auto& kv : rooms) {
    const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (!valid_name(name)) throw RoomsError(at(file, kv.first) + ": '" + name + "' is not a room name ([a-z0-9_])");
    const YAML::Node& p = kv.second;
    if (!p.IsSequence() || p.size() != 2) throw RoomsError(at(file, p) + ": room '" + name + "' needs [x, y]");
    Point point;
    try {
      point = {p[0].as<double>(), p[1].as<double>()};
    } catch (const YAML::Exception&) {
      throw RoomsError(at(file, p) + ": room '" + name + "': x and y must be numbers");
    }
    if (!std::isfinite(point.x) || !std::isfinite(point.y))
      throw RoomsError(at(file, p) + ": room '" + name + "': x and y must be finite");
    map.rooms_[name] = point;
  }
  map.rebuild();
  return map;
}

void RoomMap::save(const fs::path& file) const {
  std::ostringstream text;
  text.precision(17);  // round-trips every double
  text << "rooms:\n";
  for (const auto& [name, p] : rooms_) text << "  " << name << ": [" << p.x << ", " << p.y << "]\n";
  try {
    files::write_atomically(file, text.str());
  } catch (const files::FileError& e) {
    throw RoomsError(e.what());
  }
}

void RoomMap::label(const std::string& name, Point at) {
  if (!valid_name(name)) throw std::invalid_argument("'" + name + "' is not a room name ([a-z0-9_])");
  if (!std::isfinite(at.x) || !std::isfinite(at.y)) throw std::invalid_argument("room '" + name + "' needs a finite position");
  rooms_[name] = at;
  rebuild();
}

std::optional<Point> RoomMap::find(const std::string& name) const {
  const auto it = rooms_.find(name);
  if (it == rooms_.end()) return std::nullopt;
  return it->second;
}

void RoomMap::rebuild() { tree_ = KdTree(std::vector<std::pair<std::string, Point>>(rooms_.begin(), rooms_.end())); }

// --- answers -------------------------------------------------------------------------------

std::string spoken(const std::string& name) {
  std::string out = name;
  std::replace(out.begin(), out.end(), '_', ' ');
  return out;
}

std::string where_am_i(const RoomMap& map, Point at) {
  const auto nearest = map.nearest(at, 1);
  if (nearest.empty()) return "I do not know any rooms yet";
  const Nearby& n = nearest.front();
  if (n.distance < 1) return "I am in the " + spoken(n.name);
  if (n.distance <= 3) return "I am near the " + spoken(n.name);
  return "I am near the " + spoken(n.name) + ", which is " + std::to_string(std::lround(n.distance)) + " meters away";
}

std::string places_near(const RoomMap& map, Point at, double radius) {
  std::vector<Nearby> near;
  for (const Nearby& n : map.nearest(at, 3))
    if (n.distance <= radius) near.push_back(n);
  if (near.empty()) return "I know no places within " + std::to_string(std::lround(radius)) + " meters";
  std::string out = "Near me ";
  out += near.size() == 1 ? "is " : "are ";
  for (std::size_t i = 0; i < near.size(); ++i) {
    if (i) out += i + 1 == near.size() ? " and " : ", ";
    const long metres = std::lround(near[i].distance);
    out += "the " + spoken(near[i].name) + " (" + std::to_string(metres) + (metres == 1 ? " meter)" : " meters)");
  }
  return out;
}

}  // namespace beckon::rooms
