// `beckon plugins`, `inspect` and `check`: the plugin types on the search path, one type's
// parameters and topics, and the conformance kit.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "beckon/conformance.hpp"
#include "beckon/host/config.hpp"
#include "beckon/host/registry.hpp"
#include "beckon/json.hpp"
#include "commands.hpp"

namespace beckon::cli {
namespace {

std::string format_default(const beckon_param_desc& p) {
  if (p.required) return "(required)";
  return p.default_json ? p.default_json : "null";
}

int list_plugins(bool json) {
  host::Registry registry = host::Registry::on_search_path();
  registry.load_all();
  if (json) {
    Json list = Json::array();
    for (const auto& [name, t] : registry.types()) {
      Json o = Json::object();
      o["type"] = Json(name);
      o["kind"] = Json(std::string(host::kind_name(t.desc->kind)));
      o["version"] = Json(t.desc->version ? t.desc->version : "");
      o["library"] = Json(t.library->path().string());
      list.push_back(std::move(o));
    }
    std::cout << json::dump(list) << "\n";
  } else {
    std::cout << std::left << std::setw(28) << "TYPE" << std::setw(12) << "KIND" << std::setw(10) << "VERSION"
              << "LIBRARY\n";
    for (const auto& [name, t] : registry.types())
      std::cout << std::setw(28) << name << std::setw(12) << host::kind_name(t.desc->kind) << std::setw(10)
                << (t.desc->version ? t.desc->version : "") << t.library->path().string() << "\n";
  }
  for (const std::string& p : registry.problems()) std::cerr << "warning: " << p << "\n";
  return kOk;
}

int inspect(const std::string& name) {
  host::Registry registry = host::Registry::on_search_path();
  const host::PluginType* t = registry.find(name);
  if (!t) {
    std::string conflict = registry.conflict(name);
    std::cerr << "beckon inspect: " << (conflict.empty() ? "unknown plugin type '" + name + "'" : conflict);
    const auto near = registry.nearest(name);
    if (conflict.empty() && !near.empty()) std::cerr << "; did you mean '" << near[0] << "'?";
    std::cerr << "\n";
    return kBadInput;
  }
  const beckon_type_desc& d = *t->desc;
  std::cout << "Plugin type   " << d.name << "\n"
            << "Kind          " << host::kind_name(d.kind) << "\n"
            << "Version       " << (d.version ? d.version : "") << "\n"
            << "License       " << (d.license ? d.license : "") << "\n"
            << "Library       " << t->library->path().string() << "\n"
            << "ABI           " << t->library->descriptor().abi_major << "." << t->library->descriptor().abi_minor
            << " (SDK " << (t->library->descriptor().sdk_version ? t->library->descriptor().sdk_version : "?")
            << ")\n\n"
            << (d.description ? d.description : "") << "\n\nParameters:\n";
  if (d.n_params == 0) std::cout << "  (none)\n";
  for (std::uint32_t i = 0; i < d.n_params; ++i) {
    const beckon_param_desc& p = d.params[i];
    std::cout << "  " << p.name << " : " << host::param_type_name(p.type) << "\n"
              << "      " << (p.description ? p.description : "") << "\n"
              << "      default: " << format_default(p);
    if (!std::isnan(p.min) || !std::isnan(p.max)) {
      const auto bound = [](double v, const char* none) {
        std::ostringstream s;
        if (std::isnan(v)) s << none;
        else s << v;
        return s.str();
      };
      std::cout << "   range: [" << bound(p.min, "-inf") << ", " << bound(p.max, "inf") << "]";
    }
    if (p.unit && *p.unit) std::cout << "   unit: " << p.unit;
    if (p.allowed) {
      std::cout << "   one of:";
      for (const char* const* a = p.allowed; *a; ++a) std::cout << " " << *a;
    }
    std::cout << "\n";
  }
  std::cout << "\nTopics:\n";
  if (d.n_topics == 0) std::cout << "  (none)\n";
  for (std::uint32_t i = 0; i < d.n_topics; ++i) {
    const beckon_topic_desc& p = d.topics[i];
    static const char* qos_names[] = {"command", "sensor", "state"};
    std::cout << "  " << (p.direction == BECKON_READS ? "reads  " : "writes ") << std::left << std::setw(14) << p.port
              << " " << p.type_name << "\n"
              << "      default topic: " << (p.default_topic ? p.default_topic : "") << "   qos: "
              << qos_names[static_cast<int>(p.qos) % 3] << "\n";
    if (p.description && *p.description) std::cout << "      " << p.description << "\n";
  }
  return kOk;
}

int check(const std::string& target, bool json) {
  std::vector<conformance::Report> reports;
  try {
    reports = conformance::check(target);
  } catch (const std::exception& e) {
    std::cerr << "beckon check: " << e.what() << "\n";
    return kBadInput;
  }
  bool all = true;
  if (json) {
    Json out = Json::array();
    for (const auto& r : reports) {
      Json o = Json::object();
      o["type"] = Json(r.type_name);
      o["library"] = Json(r.library);
      o["passed"] = Json(r.passed());
      Json checks = Json::array();
      for (const auto& c : r.results) {
        Json j = Json::object();
        j["check"] = Json(c.check);
        j["passed"] = Json(c.passed);
        j["detail"] = Json(c.detail);
        checks.push_back(std::move(j));
      }
      o["checks"] = std::move(checks);
      out.push_back(std::move(o));
      all = all && r.passed();
    }
    std::cout << json::dump(out) << "\n";
  } else {
    for (const auto& r : reports) {
      std::cout << r.type_name << " (" << r.library << ")\n";
      for (const auto& c : r.results)
        std::cout << "  " << (c.passed ? "PASS " : "FAIL ") << std::left << std::setw(26) << c.check << " "
                  << c.detail << "\n";
      std::cout << "  => " << (r.passed() ? "conformant" : "NOT conformant") << "\n";
      all = all && r.passed();
    }
  }
  return all ? kOk : kFailed;
}

}  // namespace

void add_plugin_commands(CLI::App& beckon, Builtins& out) {
  auto json = std::make_shared<bool>(false);
  CLI::App* plugins_cmd = subcommand(beckon, "plugins", "[--json]",
                                     "Lists every plugin type on the search path: kind, version, library. Loads every\n"
                                     "plugin library to read it (a deployment loads only the ones it names).");
  plugins_cmd->add_flag("--json", *json, "one JSON array instead of a table");
  out.push_back({plugins_cmd, [json] { return list_plugins(*json); }});

  auto type = std::make_shared<std::string>();
  CLI::App* inspect_cmd = subcommand(beckon, "inspect", "TYPE",
                                     "Shows a plugin type's description, parameters (type, default, range, unit) and topics.");
  inspect_cmd->add_option("TYPE", *type, "plugin type, e.g. backend.turtlebot")->required();
  out.push_back({inspect_cmd, [type] { return inspect(*type); }});

  auto target = std::make_shared<std::string>();
  auto check_json = std::make_shared<bool>(false);
  CLI::App* check_cmd = subcommand(beckon, "check", "LIBRARY|TYPE [--json]",
                                   "Runs the conformance kit: descriptor, parameter schema, lifecycle x10, deactivate\n"
                                   "with pending input, robustness against hostile input. Exit 0 pass, 1 fail, 2 bad input.");
  check_cmd->add_option("TARGET", *target, "a plugin library file, or a plugin type on the search path")->required();
  check_cmd->add_flag("--json", *check_json, "the reports as one JSON array");
  out.push_back({check_cmd, [target, check_json] { return check(*target, *check_json); }});
}

}  // namespace beckon::cli
