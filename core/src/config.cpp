#include "beckon/host/config.hpp"

#include "beckon/text/format.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <set>
#include <sstream>

namespace beckon::host {
namespace fs = std::filesystem;

namespace {

// Where a YAML node came from: its file (or the --set argument) and its mark.
struct Source {
  std::string file;
  fs::path dir;  // relative paths in this file resolve against it
  bool has_marks = true;
};

class Collector {
 public:
  void error(const Source& src, const YAML::Node& node, const std::string& message) {
    Diagnostic d{src.file, 0, 0, message};
    if (src.has_marks && node.IsDefined()) {
      d.line = node.Mark().line + 1;
      d.column = node.Mark().column + 1;
    }
    diags_.push_back(std::move(d));
  }
  void error(Diagnostic d) { diags_.push_back(std::move(d)); }
  const std::vector<Diagnostic>& diagnostics() const { return diags_; }
  bool empty() const { return diags_.empty(); }

 private:
  std::vector<Diagnostic> diags_;
};

Diagnostic position(const Source& src, const YAML::Node& node) {
  Diagnostic d{src.file, 0, 0, {}};
  if (src.has_marks && node.IsDefined()) {
    d.line = node.Mark().line + 1;
    d.column = node.Mark().column + 1;
  }
  return d;
}

std::string suggestion(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = text::edit_distance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best.empty() ? std::string() : "; did you mean '" + best + "'?";
}

// ${VAR} and ${VAR:-default}; an unset variable without a default is an error.
std::optional<std::string> substitute(const std::string& text, const Source& src,
                                      const YAML::Node& node, Collector& errors) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t start = text.find("${", i);
    if (start == std::string::npos) {
      out += text.substr(i);
      break;
    }
    out += text.substr(i, start - i);
    const std::size_t end = text.find('}', start);
    if (end == std::string::npos) {
      errors.error(src, node, "unterminated '${' in '" + text + "'");
      return std::nullopt;
    }
    std::string name = text.substr(start + 2, end - start - 2);
    std::optional<std::string> fallback;
    if (const std::size_t dash = name.find(":-"); dash != std::string::npos) {
      fallback = name.substr(dash + 2);
      name = name.substr(0, dash);
    }
    const char* value = std::getenv(name.c_str());
    if (value && (*value || !fallback)) {  // like the shell: ${VAR:-x} also replaces an empty VAR
      out += value;
    } else if (fallback) {
      out += *fallback;
    } else {
      errors.error(src, node, "environment variable '" + name + "' is not set (use ${" + name +
                                  ":-default} for a default)");
      return std::nullopt;
    }
    i = end + 1;
  }
  return out;
}

// Plain YAML scalars become bool, integer, number or string; quoted ones stay strings.
std::optional<Json> to_json(const YAML::Node& node, const Source& src, Collector& errors) {
  if (node.IsNull()) return Json();
  if (node.IsScalar()) {
    const auto text = substitute(node.Scalar(), src, node, errors);
    if (!text) return std::nullopt;
    if (node.Tag() == "!") return Json(*text);
    if (*text == "true" || *text == "True") return Json(true);
    if (*text == "false" || *text == "False") return Json(false);
    if (*text == "null" || *text == "~") return Json();
    std::int64_t i = 0;
    auto r = std::from_chars(text->data(), text->data() + text->size(), i);
    if (r.ec == std::errc() && r.ptr == text->data() + text->size()) return Json(static_cast<long long>(i));
    double d = 0;
    auto rd = std::from_chars(text->data(), text->data() + text->size(), d);
    if (rd.ec == std::errc() && rd.ptr == text->data() + text->size()) return Json(d);
    return Json(*text);
  }
  if (node.IsSequence()) {
    Json arr = Json::array();
    for (const auto& item : node) {
      auto v = to_json(item, src, errors);
      if (!v) return std::nullopt;
      arr.push_back(std::move(*v));
    }
    return arr;
  }
  Json obj = Json::object();
  for (const auto& kv : node) {
    auto v = to_json(kv.second, src, errors);
    if (!v) return std::nullopt;
    obj[kv.first.Scalar()] = std::move(*v);
  }
  return obj;
}

std::optional<std::string> scalar_string(const YAML::Node& node, const Source& src, Collector& errors,
                                         const std::string& what) {
  if (!node.IsScalar()) {
    errors.error(src, node, what + " must be a single value");
    return std::nullopt;
  }
  return substitute(node.Scalar(), src, node, errors);
}

struct RawParam {
  YAML::Node node;
  Source src;
  YAML::Node key;  // undefined for --set overrides
};

struct RawInstance {
  YAML::Node node;
  Source src;
  std::map<std::string, RawParam> params;
  std::vector<std::string> param_order;
};

struct RawQos {
  YAML::Node key;
  YAML::Node value;
  Source src;
};

struct RawConfig {
  std::vector<RawInstance> instances;
  std::vector<RawQos> qos;
};

void check_keys(const YAML::Node& map, const Source& src, const std::vector<std::string>& known,
                const std::string& where, Collector& errors) {
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (std::find(known.begin(), known.end(), key) == known.end())
      errors.error(src, kv.first, "unknown key '" + key + "' in " + where + suggestion(key, known));
  }
}

void read_file(const fs::path& file, bool is_main, RawConfig& raw, Deployment& out,
               std::vector<fs::path>& stack, Collector& errors, const Source* includer,
               const YAML::Node& include_node) {
  const Source src{file.string(), file.parent_path(), true};
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    if (includer)
      errors.error(*includer, include_node, "cannot read included file '" + file.string() + "'");
    else
      errors.error(Diagnostic{file.string(), 0, 0, "cannot read config file"});
    return;
  } catch (const YAML::ParserException& e) {
    errors.error(Diagnostic{file.string(), e.mark.line + 1, e.mark.column + 1, "YAML: " + e.msg});
    return;
  }
  if (!root.IsMap()) {
    errors.error(src, root, "a config must be a YAML mapping (beckon:, name:, instances: ...)");
    return;
  }
  static const std::vector<std::string> top_keys = {"beckon", "name",    "domain", "clock",
                                                    "linger", "include", "qos",    "instances"};
  check_keys(root, src, top_keys, "config", errors);

  if (const YAML::Node v = root["beckon"]) {
    if (!v.IsScalar() || v.Scalar() != "1")
      errors.error(src, v, "unsupported config format version '" + (v.IsScalar() ? v.Scalar() : "?") +
                               "' (this beckon reads version 1)");
  } else if (is_main) {
    errors.error(Diagnostic{src.file, 1, 1, "missing format version: add 'beckon: 1'"});
  }

  if (is_main) {
    if (const YAML::Node v = root["name"]) {
      if (auto s = scalar_string(v, src, errors, "name")) out.name = *s;
    }
    if (const YAML::Node v = root["domain"]) {
      const auto j = to_json(v, src, errors);
      if (j && (!j->is_number_integer() || json::to_int(*j) < 0 || json::to_int(*j) > 232))
        errors.error(src, v, "domain must be an integer from 0 to 232");
      else if (j)
        out.domain = static_cast<int>(json::to_int(*j));
    }
    if (const YAML::Node v = root["clock"]) {
      const auto s = scalar_string(v, src, errors, "clock");
      if (s && *s == "realtime") out.clock = ClockMode::realtime;
      else if (s && *s == "replay") out.clock = ClockMode::replay;
      else if (s) errors.error(src, v, "clock must be 'realtime' or 'replay', not '" + *s + "'");
    }
    if (const YAML::Node v = root["linger"]) {
      const auto j = to_json(v, src, errors);
      if (j && (!j->is_number() || json::to_double(*j) < 0 || json::to_double(*j) > 3600))
        errors.error(src, v, "linger must be a number of seconds from 0 to 3600");
      else if (j)
        out.linger_s = json::to_double(*j);
    }
  } else {
    for (const char* key : {"name", "domain", "clock", "linger"})
      if (const YAML::Node v = root[key])
        errors.error(src, v, std::string("'") + key + "' belongs in the main config, not an included file");
  }

  if (const YAML::Node inc = root["include"]) {
    const YAML::Node list = inc.IsSequence() ? inc : YAML::Node(YAML::NodeType::Sequence);
    if (!inc.IsSequence() && !inc.IsScalar()) errors.error(src, inc, "include must be a file or a list of files");
    std::vector<YAML::Node> items;
    if (inc.IsScalar()) items.push_back(inc);
    else
      for (const auto& item : inc) items.push_back(item);
    for (const YAML::Node& item : items) {
      const auto name = scalar_string(item, src, errors, "an include");
      if (!name) continue;
      fs::path target = fs::path(*name).is_absolute() ? fs::path(*name) : src.dir / *name;
      std::error_code ec;
      const fs::path canonical = fs::weakly_canonical(target, ec);
      if (std::find(stack.begin(), stack.end(), canonical) != stack.end()) {
        errors.error(src, item, "include cycle: '" + *name + "' includes itself");
        continue;
      }
      stack.push_back(canonical);
      read_file(target, false, raw, out, stack, errors, &src, item);
      stack.pop_back();
    }
  }

  if (const YAML::Node qos = root["qos"]) {
    if (!qos.IsMap()) errors.error(src, qos, "qos must map topic names to settings");
    else
      for (const auto& kv : qos) raw.qos.push_back(RawQos{kv.first, kv.second, src});
  }

  if (const YAML::Node list = root["instances"]) {
    if (!list.IsSequence()) {
      errors.error(src, list, "instances must be a list (each item: name, plugin, params, remap)");
      return;
    }
    for (const auto& item : list) {
      if (!item.IsMap()) {
        errors.error(src, item, "an instance must be a mapping with name and plugin");
        continue;
      }
      check_keys(item, src, {"name", "plugin", "params", "remap", "dispatch"}, "instance", errors);
      RawInstance inst{item, src, {}, {}};
      if (const YAML::Node params = item["params"]) {
        if (!params.IsMap() && !params.IsNull()) {
          errors.error(src, params, "params must be a mapping of parameter names to values");
        } else if (params.IsMap()) {
          for (const auto& kv : params) {
            const std::string key = kv.first.Scalar();
            if (!inst.params.count(key)) inst.param_order.push_back(key);
            inst.params[key] = RawParam{kv.second, src, kv.first};
          }
        }
      }
      raw.instances.push_back(std::move(inst));
    }
  }
}

// Resolve a path parameter against the directory of the file that set it.
std::string resolve_path(const std::string& value, const Source& src) {
  if (value.empty() || fs::path(value).is_absolute()) return value;
  return (src.dir / value).lexically_normal().string();
}

std::optional<Json> convert_param(const beckon_param_desc& desc, const RawParam& raw, Collector& errors) {
  std::optional<Json> value;
  if ((desc.type == BECKON_PARAM_STRING || desc.type == BECKON_PARAM_PATH) && raw.node.IsNull()) {
    value = Json("");  // `file:` or `--set console.file=`: the empty string
  } else if (desc.type == BECKON_PARAM_STRING || desc.type == BECKON_PARAM_PATH) {
    if (!raw.node.IsScalar()) {
      errors.error(raw.src, raw.node,
                   std::string("parameter '") + desc.name + "' must be a " +
                       std::string(param_type_name(desc.type)) + ", not a " +
                       (raw.node.IsSequence() ? "list" : raw.node.IsMap() ? "map" : "null"));
      return std::nullopt;
    }
    const auto text = substitute(raw.node.Scalar(), raw.src, raw.node, errors);
    if (!text) return std::nullopt;
    value = Json(desc.type == BECKON_PARAM_PATH ? resolve_path(*text, raw.src) : *text);
  } else {
    value = to_json(raw.node, raw.src, errors);
    if (!value) return std::nullopt;
  }
  const std::string problem = check_param_value(desc, *value);
  if (!problem.empty()) {
    errors.error(raw.src, raw.node, "parameter '" + std::string(desc.name) + "': " + problem);
    return std::nullopt;
  }
  if (desc.type == BECKON_PARAM_DOUBLE && value->is_number_integer()) value = Json(json::to_double(*value));
  return value;
}

bool valid_topic_name(const std::string& t) {
  static const std::regex pattern("[A-Za-z0-9_/]+");
  return !t.empty() && t.front() != '/' && std::regex_match(t, pattern);
}

std::optional<QosOverride> convert_qos(const RawQos& raw, Collector& errors) {
  if (!raw.value.IsMap()) {
    errors.error(raw.src, raw.value, "qos settings must be a mapping (reliability, durability, depth, lifespan_ms, liveliness_ms)");
    return std::nullopt;
  }
  check_keys(raw.value, raw.src, {"reliability", "durability", "depth", "lifespan_ms", "liveliness_ms"}, "qos settings", errors);
  QosOverride q;
  bool ok = true;
  if (const YAML::Node v = raw.value["reliability"]) {
    const auto s = scalar_string(v, raw.src, errors, "reliability");
    if (s && (*s == "reliable" || *s == "best_effort")) q.reliable = (*s == "reliable");
    else if (s) { errors.error(raw.src, v, "reliability must be 'reliable' or 'best_effort'"); ok = false; }
  }
  if (const YAML::Node v = raw.value["durability"]) {
    const auto s = scalar_string(v, raw.src, errors, "durability");
    if (s && (*s == "volatile" || *s == "transient_local")) q.transient_local = (*s == "transient_local");
    else if (s) { errors.error(raw.src, v, "durability must be 'volatile' or 'transient_local'"); ok = false; }
  }
  if (const YAML::Node v = raw.value["depth"]) {
    const auto j = to_json(v, raw.src, errors);
    if (j && j->is_number_integer() && json::to_int(*j) >= 1 && json::to_int(*j) <= 100000) q.depth = static_cast<int>(json::to_int(*j));
    else if (j) { errors.error(raw.src, v, "depth must be an integer from 1 to 100000"); ok = false; }
  }
  if (const YAML::Node v = raw.value["lifespan_ms"]) {
    const auto j = to_json(v, raw.src, errors);
    if (j && j->is_number() && json::to_double(*j) >= 0) q.lifespan_ms = json::to_double(*j);
    else if (j) { errors.error(raw.src, v, "lifespan_ms must be a number >= 0 (0 = no lifespan)"); ok = false; }
  }
  if (const YAML::Node v = raw.value["liveliness_ms"]) {
    const auto j = to_json(v, raw.src, errors);
    if (j && j->is_number() && json::to_double(*j) >= 0 && json::to_double(*j) <= 3.6e6) q.liveliness_ms = json::to_double(*j);
    else if (j) { errors.error(raw.src, v, "liveliness_ms must be a number from 0 to 3600000 (0 = no lease)"); ok = false; }
  }
  return ok ? std::optional<QosOverride>(q) : std::nullopt;
}

struct Endpoint {
  std::string instance;
  std::string port;
  std::string type_name;
  beckon_direction direction;
  Diagnostic where;
};

}  // namespace

std::string check_param_value(const beckon_param_desc& desc, const Json& value) {
  const auto type_error = [&] {
    return "expected " + std::string(param_type_name(desc.type)) + ", got " +
           std::string(json::kind_name(value)) + (value.is_string() ? " '" + json::to_string(value) + "'" : "");
  };
  const bool has_range = !std::isnan(desc.min) || !std::isnan(desc.max);
  const auto range_error = [&](double x) -> std::string {
    if ((!std::isnan(desc.min) && x < desc.min) || (!std::isnan(desc.max) && x > desc.max)) {
      std::ostringstream s;
      s << "value " << x << " is out of range [" << desc.min << ", " << desc.max << "]";
      if (desc.unit && *desc.unit) s << " " << desc.unit;
      return s.str();
    }
    return {};
  };
  const auto allowed_error = [&](const std::string& s) -> std::string {
    if (!desc.allowed) return {};
    std::string list;
    for (const char* const* a = desc.allowed; *a; ++a) {
      if (s == *a) return {};
      list += (list.empty() ? "" : ", ") + std::string(*a);
    }
    return "'" + s + "' is not one of: " + list;
  };
  switch (desc.type) {
    case BECKON_PARAM_BOOL:
      return value.is_boolean() ? std::string() : type_error();
    case BECKON_PARAM_INT:
      if (!value.is_number_integer()) return type_error();
      return has_range ? range_error(static_cast<double>(json::to_int(value))) : std::string();
    case BECKON_PARAM_DOUBLE:
      if (!value.is_number()) return type_error();
      if (!std::isfinite(json::to_double(value))) return "value must be finite";
      return has_range ? range_error(json::to_double(value)) : std::string();
    case BECKON_PARAM_STRING:
    case BECKON_PARAM_PATH:
      if (!value.is_string()) return type_error();
      return allowed_error(json::to_string(value));
    case BECKON_PARAM_LIST:
      if (!value.is_array()) return type_error();
      if (desc.allowed)
        for (const Json& item : json::to_array(value)) {
          if (!item.is_string()) return "list items must be strings";
          if (auto e = allowed_error(json::to_string(item)); !e.empty()) return e;
        }
      return {};
    case BECKON_PARAM_MAP:
      return value.is_object() ? std::string() : type_error();
  }
  return "unknown parameter type";
}

ParamOverride parse_override(const std::string& argument) {
  const std::size_t eq = argument.find('=');
  const std::size_t dot = argument.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq)
    throw ConfigError({Diagnostic{"--set " + argument, 0, 0, "expected --set instance.param=value"}});
  return ParamOverride{argument.substr(0, dot), argument.substr(dot + 1, eq - dot - 1),
                       argument.substr(eq + 1), argument};
}

Deployment load_deployment(const fs::path& file, const Registry& registry,
                           const std::vector<ParamOverride>& overrides) {
  Collector errors;
  Deployment out;
  out.file = file.string();
  out.name = file.stem().string();
  RawConfig raw;
  std::error_code ec;
  std::vector<fs::path> stack{fs::weakly_canonical(file, ec)};
  read_file(file, true, raw, out, stack, errors, nullptr, YAML::Node());

  // --set overrides replace (or add) raw parameters before validation, so they are checked too.
  for (const ParamOverride& o : overrides) {
    auto it = std::find_if(raw.instances.begin(), raw.instances.end(), [&](const RawInstance& r) {
      return r.node["name"] && r.node["name"].IsScalar() && r.node["name"].Scalar() == o.instance;
    });
    const Source src{"--set " + o.origin, fs::current_path(ec), false};
    if (it == raw.instances.end()) {
      std::vector<std::string> names;
      for (const RawInstance& r : raw.instances)
        if (r.node["name"] && r.node["name"].IsScalar()) names.push_back(r.node["name"].Scalar());
      errors.error(Diagnostic{src.file, 0, 0, "no instance named '" + o.instance + "'" + suggestion(o.instance, names)});
      continue;
    }
    YAML::Node value;
    try {
      value = YAML::Load(o.value_yaml);
    } catch (const YAML::Exception& e) {
      errors.error(Diagnostic{src.file, 0, 0, "value is not valid YAML: " + e.msg});
      continue;
    }
    if (!it->params.count(o.param)) it->param_order.push_back(o.param);
    it->params[o.param] = RawParam{value, src, YAML::Node()};
  }

  std::map<std::string, Diagnostic> seen_names;
  std::map<std::string, std::vector<Endpoint>> endpoints;  // by DDS topic
  for (RawInstance& r : raw.instances) {
    ResolvedInstance inst;
    inst.where = position(r.src, r.node);
    const YAML::Node name_node = r.node["name"];
    const YAML::Node plugin_node = r.node["plugin"];
    if (!name_node) errors.error(r.src, r.node, "instance has no 'name'");
    if (!plugin_node) errors.error(r.src, r.node, "instance has no 'plugin'");
    if (!name_node || !plugin_node) continue;
    const auto name = scalar_string(name_node, r.src, errors, "name");
    const auto plugin = scalar_string(plugin_node, r.src, errors, "plugin");
    if (!name || !plugin) continue;
    static const std::regex name_pattern("[A-Za-z][A-Za-z0-9_-]*");
    if (!std::regex_match(*name, name_pattern))
      errors.error(r.src, name_node, "instance name '" + *name + "' must start with a letter and use letters, digits, '_' or '-'");
    if (auto it = seen_names.find(*name); it != seen_names.end())
      errors.error(r.src, name_node, "duplicate instance name '" + *name + "' (first defined at " +
                                         it->second.file + ":" + std::to_string(it->second.line) + ")");
    else
      seen_names[*name] = position(r.src, name_node);
    inst.name = *name;
    inst.plugin = *plugin;
    if (const YAML::Node d = r.node["dispatch"]) {
      const auto mode = scalar_string(d, r.src, errors, "dispatch");
      if (mode && (*mode == "executor" || *mode == "inline")) inst.inline_dispatch = *mode == "inline";
      else if (mode) errors.error(r.src, d, "dispatch must be 'executor' or 'inline', not '" + *mode + "'");
    }

    const PluginType* type = registry.find(*plugin);
    if (!type) {
      const std::string conflict = registry.conflict(*plugin);
      if (!conflict.empty()) {
        errors.error(r.src, plugin_node, conflict);
      } else {
        std::string msg = "unknown plugin type '" + *plugin + "'";
        const auto near = registry.nearest(*plugin);
        if (!near.empty()) {
          msg += "; did you mean ";
          for (std::size_t i = 0; i < near.size(); ++i) msg += (i ? ", '" : "'") + near[i] + "'";
          msg += "?";
        }
        msg += " (see `beckon plugins`)";
        errors.error(r.src, plugin_node, msg);
      }
      continue;
    }
    inst.type = *type;
    const beckon_type_desc& desc = *type->desc;

    // Parameters: every given one must be declared and valid; every required one given.
    std::vector<std::string> declared;
    for (std::uint32_t i = 0; i < desc.n_params; ++i) declared.emplace_back(desc.params[i].name);
    for (const std::string& key : r.param_order) {
      if (std::find(declared.begin(), declared.end(), key) == declared.end()) {
        const RawParam& p = r.params[key];
        errors.error(p.src, p.key.IsDefined() ? p.key : p.node, "plugin '" + *plugin + "' has no parameter '" + key + "'" +
                                          suggestion(key, declared) + " (see `beckon inspect " + *plugin + "`)");
      }
    }
    for (std::uint32_t i = 0; i < desc.n_params; ++i) {
      const beckon_param_desc& pd = desc.params[i];
      if (auto it = r.params.find(pd.name); it != r.params.end()) {
        if (auto v = convert_param(pd, it->second, errors)) inst.params[pd.name] = std::move(*v);
      } else if (pd.required) {
        errors.error(r.src, r.node["params"] ? r.node["params"] : name_node,
                     "instance '" + *name + "' must set required parameter '" + pd.name + "' (" +
                         std::string(param_type_name(pd.type)) + ": " + (pd.description ? pd.description : "") + ")");
      } else if (pd.default_json) {
        inst.params[pd.name] = json::parse(pd.default_json);
      } else {
        inst.params[pd.name] = Json();
      }
    }

    // Ports: remapped or default topic names.
    std::map<std::string, std::pair<std::string, YAML::Node>> remap;
    if (const YAML::Node rm = r.node["remap"]) {
      if (!rm.IsMap()) {
        errors.error(r.src, rm, "remap must map port names to topic names");
      } else {
        std::vector<std::string> ports;
        for (std::uint32_t i = 0; i < desc.n_topics; ++i) ports.emplace_back(desc.topics[i].port);
        for (const auto& kv : rm) {
          const std::string port = kv.first.Scalar();
          if (std::find(ports.begin(), ports.end(), port) == ports.end()) {
            errors.error(r.src, kv.first, "plugin '" + *plugin + "' has no port '" + port + "'" + suggestion(port, ports));
            continue;
          }
          const auto topic = scalar_string(kv.second, r.src, errors, "a topic name");
          if (!topic) continue;
          if (!valid_topic_name(*topic)) {
            errors.error(r.src, kv.second, "'" + *topic + "' is not a valid DDS topic name (letters, digits, '_' and '/', no leading '/'; ROS topic /x is rt/x)");
            continue;
          }
          remap[port] = {*topic, kv.second};
        }
      }
    }
    for (std::uint32_t i = 0; i < desc.n_topics; ++i) {
      const beckon_topic_desc& td = desc.topics[i];
      ResolvedPort port{td.port, td.default_topic ? td.default_topic : td.port, td.type_name, td.direction, td.qos};
      Diagnostic where = inst.where;
      if (auto it = remap.find(td.port); it != remap.end()) {
        port.topic = it->second.first;
        where = position(r.src, it->second.second);
      }
      endpoints[port.topic].push_back(Endpoint{*name, td.port, td.type_name, td.direction, where});
      inst.ports.push_back(std::move(port));
    }
    out.instances.push_back(std::move(inst));
  }

  // One topic, one type: a remap that joins a writer and a reader of different types is an error.
  for (const auto& [topic, list] : endpoints) {
    for (std::size_t i = 1; i < list.size(); ++i) {
      if (list[i].type_name == list[0].type_name) continue;
      Diagnostic d = list[i].where;
      d.message = "topic '" + topic + "' has two types: " + list[0].instance + "." + list[0].port + " " +
                  (list[0].direction == BECKON_WRITES ? "writes " : "reads ") + list[0].type_name + " but " +
                  list[i].instance + "." + list[i].port + " " + (list[i].direction == BECKON_WRITES ? "writes " : "reads ") +
                  list[i].type_name;
      errors.error(std::move(d));
      break;
    }
  }

  for (const RawQos& q : raw.qos) {
    const auto topic = scalar_string(q.key, q.src, errors, "a topic name");
    if (!topic) continue;
    if (!endpoints.count(*topic)) {
      std::vector<std::string> topics;
      for (const auto& [t, unused] : endpoints) topics.push_back(t);
      errors.error(q.src, q.key, "qos for topic '" + *topic + "', which no instance reads or writes" + suggestion(*topic, topics));
      continue;
    }
    if (auto o = convert_qos(q, errors)) out.qos[*topic] = *o;
  }

  if (!errors.empty()) throw ConfigError(errors.diagnostics());
  return out;
}

}  // namespace beckon::host
