#include "beckon/deixis/world.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "beckon/text/diagnostic.hpp"

namespace beckon::deixis {

const Object* World::find(const std::string& id) const {
  const auto it =
      std::find_if(objects.begin(), objects.end(), [&](const Object& o) { return o.id == id; });
  return it == objects.end() ? nullptr : &*it;
}

void World::upsert(Object object) {
  const auto it = std::find_if(objects.begin(), objects.end(),
                               [&](const Object& o) { return o.id == object.id; });
  if (it == objects.end())
    objects.push_back(std::move(object));
  else
    *it = std::move(object);
}

bool World::remove(const std::string& id) {
  const auto it =
      std::remove_if(objects.begin(), objects.end(), [&](const Object& o) { return o.id == id; });
  const bool removed = it != objects.end();
  objects.erase(it, objects.end());
  return removed;
}

std::string object_problem(const Object& o) {
  const auto finite = [](const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  if (o.id.empty()) return "an object needs an id";
  if (o.cls.empty()) return "object '" + o.id + "' needs a class";
  if (!finite(o.position)) return "object '" + o.id + "': position must be finite";
  if (!finite(o.extent) || o.extent.x < 0 || o.extent.y < 0 || o.extent.z < 0)
    return "object '" + o.id + "': extent must be finite half-sizes >= 0";
  return {};
}

namespace {

// Collects every problem of one file at its node's line, so one run shows them all.
class WorldReader {
 public:
  explicit WorldReader(std::string file) : file_(std::move(file)) {}

  void problem(const YAML::Node& at, const std::string& message) {
    const YAML::Mark mark = at.Mark();
    problems_.push_back({file_, mark.line >= 0 ? mark.line + 1 : 0,
                         mark.column >= 0 ? mark.column + 1 : 0, message});
  }
  const std::vector<text::Diagnostic>& problems() const { return problems_; }

  std::string word(const YAML::Node& node, const std::string& field) {
    if (node.IsScalar() && !node.as<std::string>().empty()) return node.as<std::string>();
    problem(node, field + " must be a non-empty word");
    return {};
  }

  // [x, y, z] of finite numbers (>= 0 when non_negative).
  Vec3 triple(const YAML::Node& node, const std::string& field, bool non_negative) {
    const std::string expected =
        field + " must be three finite numbers [x, y, z]" + (non_negative ? " >= 0" : "");
    if (!node.IsSequence() || node.size() != 3) {
      problem(node, expected);
      return {};
    }
    double v[3] = {0, 0, 0};
    for (std::size_t i = 0; i < 3; ++i) {
      try {
        v[i] = node[i].as<double>();
      } catch (const YAML::Exception&) {
        v[i] = NAN;
      }
      if (!std::isfinite(v[i]) || (non_negative && v[i] < 0)) {
        problem(node[i], expected);
        return {};
      }
    }
    return {v[0], v[1], v[2]};
  }

  void only_keys(const YAML::Node& map, std::initializer_list<std::string_view> keys,
                 const std::string& where) {
    for (const auto& entry : map) {
      const std::string key = entry.first.as<std::string>();
      if (std::find(keys.begin(), keys.end(), key) == keys.end())
        problem(entry.first, "unknown key '" + key + "' in " + where);
    }
  }

  Object object(const YAML::Node& node) {
    Object o;
    if (!node.IsMap()) {
      problem(node, "an object is a map (id, class, position, extent, attributes)");
      return o;
    }
    only_keys(node, {"id", "class", "position", "extent", "attributes"}, "an object");
    if (node["id"])
      o.id = word(node["id"], "id");
    else
      problem(node, "an object needs an id");
    const std::string where = o.id.empty() ? std::string("an object") : "object '" + o.id + "'";
    if (node["class"])
      o.cls = word(node["class"], where + ": class");
    else
      problem(node, where + " needs a class");
    if (node["position"])
      o.position = triple(node["position"], where + ": position", false);
    else
      problem(node, where + " needs a position");
    if (node["extent"]) o.extent = triple(node["extent"], where + ": extent", true);
    if (const YAML::Node attributes = node["attributes"]) {
      if (!attributes.IsMap()) {
        problem(attributes, where + ": attributes must be a map (colour: red, ...)");
      } else {
        for (const auto& entry : attributes)
          o.attributes[entry.first.as<std::string>()] =
              word(entry.second, where + ": attribute " + entry.first.as<std::string>());
      }
    }
    return o;
  }

 private:
  std::string file_;
  std::vector<text::Diagnostic> problems_;
};

}  // namespace

World parse_world(const std::string& yaml, const std::string& file_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw text::DiagnosticError({{file_name, e.mark.line + 1, e.mark.column + 1, e.msg}});
  }
  if (!root.IsMap())
    throw text::DiagnosticError({{file_name, 0, 0, "a world is a map (frame, objects)"}});
  WorldReader r(file_name);
  r.only_keys(root, {"frame", "objects"}, "the world");
  World world;
  if (root["frame"]) world.frame = r.word(root["frame"], "frame");
  const YAML::Node objects = root["objects"];
  if (objects && !objects.IsNull()) {
    if (!objects.IsSequence()) {
      r.problem(objects, "objects must be a list");
    } else {
      std::set<std::string> ids;
      for (const YAML::Node& node : objects) {
        Object o = r.object(node);
        if (!o.id.empty() && !ids.insert(o.id).second)
          r.problem(node["id"], "id '" + o.id + "' is used twice");
        world.objects.push_back(std::move(o));
      }
    }
  }
  if (!r.problems().empty()) throw text::DiagnosticError(r.problems());
  return world;
}

World load_world(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw text::DiagnosticError({{file.string(), 0, 0, "cannot read the world file"}});
  std::ostringstream text;
  text << in.rdbuf();
  return parse_world(text.str(), file.string());
}

}  // namespace beckon::deixis
