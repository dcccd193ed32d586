// beckon: the host's command line. Exit codes: 0 ok, 1 runtime failure, 2 bad input or config.
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "beckon/conformance.hpp"
#include "beckon/host/config.hpp"
#include "beckon/host/registry.hpp"
#include "beckon/host/runtime.hpp"
#include "cli.hpp"

namespace beckon::cli {
namespace {

using host::Registry;

constexpr const char* kUsage = R"(usage: beckon COMMAND [ARGS] [--help]

Deployments
  run CONFIG [--set inst.param=value]... [--duration S] [--bus-log FILE] [--log-level L]
                         start every instance of CONFIG and run until the duration passes,
                         a source ends its input, or SIGINT/SIGTERM
  validate CONFIG [--set inst.param=value]...
                         check CONFIG completely without starting anything

Plugins
  plugins [--json]       plugin types on the search path: kind, version, library
  inspect TYPE           description, parameters (type, default, range, unit), topics
  check LIBRARY|TYPE [--json]
                         run the conformance kit on a library file or an installed type

Bus (DDS domain from --domain, default $ROS_DOMAIN_ID or 0)
  topics [--wait S]      live topics and their types
  echo TOPIC [--type T] [--count N] [--timeout S]
                         print samples as JSON lines
  pub TOPIC JSON [--type T] [--rate HZ] [--count N]
                         publish a JSON sample
  record TOPIC... -o FILE [--duration S] [--count N]
                         write the topics' samples to a recording (replay.file plays it)

Grammars (JSGF)
  grammar expand GRAMMAR [--limit N]
                         print sentences the grammar accepts, one per line
  grammar parse (GRAMMAR | --config CONFIG) SENTENCE
                         match a sentence; print rule, tags and slots as JSON

Evaluation
  eval speech --grammar GRAMMAR --labels LABELS.tsv [--root DIR] [--json] [--plot PNG]
                         decode recordings like speech.pocketsphinx and score them
                         (beckon eval speech --help for all options)
  eval gestures (--train DIR --test DIR | --cross-subject DIR) [--json]
                         classify skeleton clips by DTW (beckon eval gestures --help)
  eval scenario FILE... [--json] [--jobs N]
                         run timed speech + skeleton cases through a deployment and check
                         its commands and the robot's pose (beckon eval scenario --help)

Scenarios
  scenario gestures -o DB   the template database of the synthetic scenario gestures
  scenario generate --speech DIR --skeleton DIR -o DIR
                         a scenario set mixing recorded speech and skeleton clips
                         (beckon scenario --help)

Gestures
  gesture train --format msr-action3d DIR -o DB
  gesture train --format recording FILE... --label LABEL -o DB [--append]
                         make a template database for gesture.dtw (beckon gesture --help)
  gesture info DB        what a template database holds

Plots
  plot route BUS_LOG -o OUT.png [--map MAP.yaml]
                         the route a robot drove in a run, a marker per sentence, over its map

Plugins are found in $BECKON_PLUGIN_PATH (colon-separated), <prefix>/lib/beckon/plugins next to
this executable, and the install prefix. Exit codes: 0 ok, 1 runtime failure, 2 bad input.
)";

constexpr const char* kRunHelp = R"(usage: beckon run CONFIG [options]
  --set inst.param=value  override a parameter (repeatable; value is YAML)
  --duration S            stop after S seconds of host time
  --bus-log FILE          write every sample on the deployment's topics as JSON lines
  --log-level L           debug, info (default), warn or error
  --clock realtime|replay override the config's clock (replay: as fast as possible, deterministic)
Exit codes: 0 ran and stopped cleanly, 1 an instance failed to start, 2 bad config.
)";

constexpr const char* kValidateHelp = R"(usage: beckon validate CONFIG [--set inst.param=value]...
Checks keys, plugin types, parameters (names, types, ranges, required), instance names, remaps
and topic types; prints every error as file:line:column. Exit 0 valid, 2 invalid.
)";

Registry load_registry() {
  Registry registry;
  registry.scan(Registry::default_search_path());
  return registry;
}

std::string format_default(const beckon_param_desc& p) {
  if (p.required) return "(required)";
  return p.default_json ? p.default_json : "null";
}

int cmd_validate_or_run(const Args& args, bool run) {
  if (args.has("--help")) {
    std::cout << (run ? kRunHelp : kValidateHelp);
    return 0;
  }
  if (args.positional.size() != 1) {
    std::cerr << "beckon " << (run ? "run" : "validate") << ": expected one CONFIG file (see --help)\n";
    return 2;
  }
  const std::string config = args.positional[0];
  Registry registry = load_registry();
  host::Deployment deployment;
  try {
    std::vector<host::ParamOverride> overrides;
    for (const std::string& s : args.all("--set")) overrides.push_back(host::parse_override(s));
    deployment = host::load_deployment(config, registry, overrides);
  } catch (const host::ConfigError& e) {
    std::cerr << e.what();
    std::cerr << e.diagnostics().size() << " error" << (e.diagnostics().size() == 1 ? "" : "s")
              << " in " << config << "; nothing was started\n";
    return 2;
  }
  if (const auto clock = args.value("--clock")) {
    if (*clock == "replay") deployment.clock = host::ClockMode::replay;
    else if (*clock == "realtime") deployment.clock = host::ClockMode::realtime;
    else {
      std::cerr << "beckon: --clock must be realtime or replay\n";
      return 2;
    }
  }
  if (!run) {
    std::cout << config << ": ok (" << deployment.instances.size() << " instances, clock "
              << (deployment.clock == host::ClockMode::replay ? "replay" : "realtime") << ", domain "
              << deployment.domain << ")\n";
    return 0;
  }
  host::Runtime::Options options;
  options.bus_log = args.value("--bus-log").value_or("");
  if (const auto level = args.value("--log-level")) {
    static const std::vector<std::string> names = {"debug", "info", "warn", "error"};
    auto it = std::find(names.begin(), names.end(), *level);
    if (it == names.end()) {
      std::cerr << "beckon run: --log-level must be debug, info, warn or error\n";
      return 2;
    }
    options.log_level = static_cast<beckon_log_level>(it - names.begin());
  }
  std::optional<double> duration;
  if (const auto d = args.value("--duration")) {
    duration = parse_number(*d, "--duration");
    if (!duration || *duration < 0) return 2;
  }
  try {
    host::Runtime::install_signal_handlers();
    host::Runtime runtime(std::move(deployment), options);
    if (!runtime.start()) {
      runtime.stop();
      return 1;
    }
    runtime.run(duration);
    runtime.stop();
    for (const host::InstanceStatus& s : runtime.status())
      if (!s.error.empty()) {
        std::cerr << "instance '" << s.name << "' reported an error: " << s.error << "\n";
        return 1;
      }
  } catch (const std::exception& e) {
    std::cerr << "beckon run: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int cmd_plugins(const Args& args) {
  if (args.has("--help")) {
    std::cout << "usage: beckon plugins [--json]\nLists every plugin type on the search path.\n";
    return 0;
  }
  const Registry registry = load_registry();
  if (args.has("--json")) {
    Json list = Json::array();
    for (const auto& [name, t] : registry.types()) {
      Json o = Json::object();
      o["type"] = Json(name);
      o["kind"] = Json(std::string(host::kind_name(t.desc->kind)));
      o["version"] = Json(t.desc->version ? t.desc->version : "");
      o["library"] = Json(t.library->path().string());
      list.push_back(std::move(o));
    }
    std::cout << list.dump() << "\n";
  } else {
    std::cout << std::left << std::setw(28) << "TYPE" << std::setw(12) << "KIND" << std::setw(10) << "VERSION"
              << "LIBRARY\n";
    for (const auto& [name, t] : registry.types())
      std::cout << std::setw(28) << name << std::setw(12) << host::kind_name(t.desc->kind) << std::setw(10)
                << (t.desc->version ? t.desc->version : "") << t.library->path().string() << "\n";
  }
  for (const std::string& p : registry.problems()) std::cerr << "warning: " << p << "\n";
  return 0;
}

int cmd_inspect(const Args& args) {
  if (args.has("--help") || args.positional.size() != 1) {
    std::cout << "usage: beckon inspect TYPE\nShows a plugin type's description, parameters and topics.\n";
    return args.has("--help") ? 0 : 2;
  }
  const Registry registry = load_registry();
  const std::string name = args.positional[0];
  const host::PluginType* t = registry.find(name);
  if (!t) {
    std::string conflict = registry.conflict(name);
    std::cerr << "beckon inspect: " << (conflict.empty() ? "unknown plugin type '" + name + "'" : conflict);
    const auto near = registry.nearest(name);
    if (conflict.empty() && !near.empty()) std::cerr << "; did you mean '" << near[0] << "'?";
    std::cerr << "\n";
    return 2;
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
  return 0;
}

int cmd_check(const Args& args) {
  if (args.has("--help") || args.positional.size() != 1) {
    std::cout << "usage: beckon check LIBRARY|TYPE [--json]\n"
                 "Runs the conformance kit: descriptor, parameter schema, lifecycle x10, deactivate\n"
                 "with pending input, robustness against hostile input. Exit 0 pass, 1 fail, 2 bad input.\n";
    return args.has("--help") ? 0 : 2;
  }
  const std::string target = args.positional[0];
  std::vector<conformance::Report> reports;
  try {
    reports = conformance::check(target);
  } catch (const std::exception& e) {
    std::cerr << "beckon check: " << e.what() << "\n";
    return 2;
  }
  bool all = true;
  if (args.has("--json")) {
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
    std::cout << out.dump() << "\n";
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
  return all ? 0 : 1;
}

}  // namespace

std::optional<double> parse_number(const std::string& text, const std::string& what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  std::cerr << "beckon: " << what << " expects a number, got '" << text << "'\n";
  return std::nullopt;
}

Args parse_args(int argc, char** argv, int first, const std::vector<std::string>& valued) {
  Args a;
  for (int i = first; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "-o") s = "--output";  // the one short option (beckon record -o FILE)
    if (s.rfind("--", 0) == 0) {
      std::string value;
      bool has_value = false;
      if (const auto eq = s.find('='); eq != std::string::npos && s != "--set") {
        value = s.substr(eq + 1);
        s = s.substr(0, eq);
        has_value = true;
      }
      if (std::find(valued.begin(), valued.end(), s) != valued.end()) {
        if (!has_value) {
          if (i + 1 >= argc) {
            a.errors.push_back("option " + s + " needs a value");
            continue;
          }
          value = argv[++i];
        }
        a.options.emplace_back(s, value);
      } else {
        a.options.emplace_back(s, "");
      }
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

// Runs the tool `name` from this executable's folder with argv[first...].
int exec_tool(const std::string& name, int argc, char** argv, int first) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path program = self.parent_path() / name;
  std::vector<char*> args{const_cast<char*>(program.c_str())};
  for (int i = first; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execv(program.c_str(), args.data());
  std::cerr << "beckon: cannot run " << program.string() << ": " << std::strerror(errno) << "\n";
  return 2;
}

// `beckon eval KIND ...` runs beckon-eval-KIND with the rest of the arguments.
int exec_evaluator(int argc, char** argv) {
  if (argc < 3 || std::string(argv[2]).rfind('-', 0) == 0) {
    std::cerr << "usage: beckon eval speech --grammar GRAMMAR --labels LABELS.tsv [...]\n";
    return 2;
  }
  const std::string kind = argv[2];
  if (kind != "speech" && kind != "gestures" && kind != "scenario") {
    std::cerr << "beckon eval: unknown evaluation '" << kind << "' (known: speech, gestures, scenario)\n";
    return 2;
  }
  return exec_tool("beckon-eval-" + kind, argc, argv, 3);
}

}  // namespace beckon::cli

int main(int argc, char** argv) {
  using namespace beckon::cli;
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" ||
      std::string(argv[1]) == "help") {
    std::cout << kUsage;
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  // Evaluators are separate programs next to this one, so the host does not load decoders.
  if (command == "eval") return exec_evaluator(argc, argv);
  if (command == "gesture") return exec_tool("beckon-gesture", argc, argv, 2);
  if (command == "scenario") return exec_tool("beckon-scenario", argc, argv, 2);
  if (command == "plot") return exec_tool("beckon-plot", argc, argv, 2);
  if (command == "grammar") return exec_tool("beckon-grammar", argc, argv, 2);
  const Args args = parse_args(argc, argv, 2,
                               {"--set", "--duration", "--bus-log", "--log-level", "--type", "--count",
                                "--timeout", "--rate", "--domain", "--wait", "--clock", "--limit", "--config", "--output"});
  for (const std::string& e : args.errors) {
    std::cerr << "beckon " << command << ": " << e << "\n";
    return 2;
  }
  try {
    if (command == "run") return cmd_validate_or_run(args, true);
    if (command == "validate") return cmd_validate_or_run(args, false);
    if (command == "plugins") return cmd_plugins(args);
    if (command == "inspect") return cmd_inspect(args);
    if (command == "check") return cmd_check(args);
    if (command == "topics") return cmd_topics(args);
    if (command == "echo") return cmd_echo(args);
    if (command == "pub") return cmd_pub(args);
    if (command == "record") return cmd_record(args);
  } catch (const std::exception& e) {
    std::cerr << "beckon " << command << ": " << e.what() << "\n";
    return 1;
  }
  std::cerr << "beckon: unknown command '" << command << "' (see beckon --help)\n";
  return 2;
}
