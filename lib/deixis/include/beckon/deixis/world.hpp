// The world model of deictic grounding: the objects a robot knows of, read from a YAML file and
// changed while running by a detector's updates (added or replaced by id, removed by id).
//
//   frame: map                 # frame of every position (REP 103: x ahead, y left, z up, m)
//   objects:
//     - id: box_red            # unique
//       class: box
//       position: [2.0, 1.0, 0.25]
//       extent: [0.25, 0.25, 0.25]     # half-sizes, m; optional, default 0 (a point)
//       attributes: {colour: red, size: large}   # optional, any keys
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "beckon/deixis/deixis.hpp"

namespace beckon::deixis {

struct World {
  std::string frame = "map";
  std::vector<Object> objects;

  const Object* find(const std::string& id) const;
  // Adds the object, or replaces the one with its id.
  void upsert(Object object);
  // False when no object has that id.
  bool remove(const std::string& id);
};

// Reads a world file. Throws text::DiagnosticError naming the file, line and field of every
// problem (unknown keys, a duplicate id, a position that is not three finite numbers, a negative
// extent); an empty object list is a valid, empty world.
World load_world(const std::filesystem::path& file);
World parse_world(const std::string& yaml, const std::string& file_name);

// Problems of one object as it would be added (empty id or class, non-finite numbers, negative
// extent); empty when it is usable.
std::string object_problem(const Object& object);

}  // namespace beckon::deixis
