// The map of known rooms (seed 001 §4.2): named points on the robot's map, read from and saved to
// a YAML file in the seed's format
//
//   rooms:
//     museum: [101.75, 25.83]
//     students: [64.05, 14.68]
//
// answering "where are you" from the nearest room (nanoflann's 2-d k-d tree) in the seed's three bands.
// No DDS: fusion.interpreter and its tests use it directly.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace beckon::rooms {

// A rooms file that cannot be read or written: the message names the file (and line).
class RoomsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Point {
  double x = 0, y = 0;  // metres, map frame
};

struct Nearby {
  std::string name;   // the map's key ("big_laboratory")
  Point at;
  double distance = 0;  // metres from the query
};

// Nearest-neighbour search over fixed points: nanoflann's 2-d tree (Debian: libnanoflann-dev).
class KdTree {
 public:
  KdTree();
  explicit KdTree(std::vector<std::pair<std::string, Point>> points);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;
  // The k nearest points, nearest first (fewer when there are fewer points); ties by name.
  std::vector<Nearby> nearest(Point query, std::size_t k) const;
  std::size_t size() const;

  struct Index;  // the points and nanoflann's tree over them (rooms.cpp)

 private:
  std::unique_ptr<Index> index_;
};

class RoomMap {
 public:
  RoomMap() = default;
  // Reads `rooms: {name: [x, y], ...}`; a missing file is an empty map only when
  // missing_is_empty. Names are lower case, [a-z0-9_]; coordinates finite.
  static RoomMap load(const std::filesystem::path& file, bool missing_is_empty = false);
  // Writes the map next to the file and renames it over it after fsync, so a kill during the
  // save leaves either the old file or the new one, never half of one.
  void save(const std::filesystem::path& file) const;

  // "this is the kitchen": add or move a room. Throws std::invalid_argument for a bad name or a
  // non-finite point.
  void label(const std::string& name, Point at);
  std::optional<Point> find(const std::string& name) const;
  const std::map<std::string, Point>& rooms() const { return rooms_; }

  std::vector<Nearby> nearest(Point at, std::size_t k) const { return tree_.nearest(at, k); }

 private:
  void rebuild();
  std::map<std::string, Point> rooms_;
  KdTree tree_;
};

// A room's key as spoken: "big_laboratory" -> "big laboratory".
std::string spoken(const std::string& name);

// Seed 001's answer to "where are you": nearest room under 1 m "I am in the X", from 1 m to 3 m
// "I am near the X", over 3 m "I am near the X, which is N meters away" (N rounded); no rooms:
// "I do not know any rooms yet".
std::string where_am_i(const RoomMap& map, Point at);
// "which places are near you": up to three rooms within `radius` metres, nearest first.
std::string places_near(const RoomMap& map, Point at, double radius = 10);

}  // namespace beckon::rooms
