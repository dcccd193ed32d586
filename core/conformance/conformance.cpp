// The conformance checks. Each one drives the real host (registry, config validation, runtime,
// Cyclone DDS) against the plugin under test; nothing is simulated.
#include "beckon/conformance.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "beckon/files/files.hpp"
#include "beckon/host/config.hpp"
#include "beckon/host/registry.hpp"
#include "beckon/host/runtime.hpp"
#include "beckon/msgs.hpp"

namespace beckon::conformance {
namespace fs = std::filesystem;
using host::ConfigError;
using host::Outcome;
using host::State;
using host::Transition;

namespace {

constexpr const char* kInstance = "under_test";

// Checks run isolated (Runtime::Options::isolated), so the domain id only has to be valid.
int check_domain() { return 230; }

// Each check writes its configs into a fresh folder.
class TempDir : public files::TempDir {
 public:
  TempDir() : files::TempDir("beckon-check") {}
};

// YAML for a JSON value (JSON is YAML, strings quoted so they stay strings).
std::string yaml_of(const Json& v) { return json::dump(v); }

// The parameters a check instance runs with: defaults, and the examples of required ones.
std::map<std::string, Json> base_params(const beckon_type_desc& d) {
  std::map<std::string, Json> params;
  for (std::uint32_t i = 0; i < d.n_params; ++i) {
    const beckon_param_desc& p = d.params[i];
    if (p.required && p.example_json) params[p.name] = json::parse(p.example_json);
  }
  return params;
}

fs::path write_config(const fs::path& dir, const beckon_type_desc& d, const std::map<std::string, Json>& params,
                      const std::string& extra_param_yaml = {}) {
  const fs::path file = dir / "check.yaml";
  std::ofstream out(file);
  out << "beckon: 1\nname: conformance\ndomain: " << check_domain() << "\nclock: realtime\ninstances:\n"
      << "  - name: " << kInstance << "\n    plugin: " << d.name << "\n    params:\n";
  for (const auto& [k, v] : params) out << "      " << k << ": " << yaml_of(v) << "\n";
  if (!extra_param_yaml.empty()) out << "      " << extra_param_yaml << "\n";
  if (params.empty() && extra_param_yaml.empty()) out << "      {}\n";
  return file;
}

CheckResult check_descriptor(const beckon_type_desc& d) {
  CheckResult r{"descriptor", true, ""};
  std::vector<std::string> problems;
  static const std::regex name_re("[a-z][a-z0-9_]*\\.[a-z][a-z0-9_]*");
  static const std::regex version_re("[0-9]+\\.[0-9]+\\.[0-9]+([-+][0-9A-Za-z.-]+)?");
  if (!d.name || !std::regex_match(d.name, name_re)) problems.push_back("type name must look like 'area.name' (lower case)");
  if (static_cast<int>(d.kind) < BECKON_KIND_SENSOR || static_cast<int>(d.kind) > BECKON_KIND_OUTPUT)
    problems.push_back("kind is not one of sensor, recognizer, fusion, backend, output");
  if (!d.version || !std::regex_match(d.version, version_re)) problems.push_back("version must be MAJOR.MINOR.PATCH");
  if (!d.description || std::string(d.description).size() < 10) problems.push_back("description is missing or too short");
  if (!d.license || !*d.license) problems.push_back("licence (SPDX identifier) is missing");
  if (!d.create || !d.destroy || !d.transition) problems.push_back("create, destroy and transition must all be set");
  if (d.n_params > 0 && !d.params) problems.push_back("n_params > 0 but no parameter table");
  if (d.n_topics > 0 && !d.topics) problems.push_back("n_topics > 0 but no topic table");
  std::set<std::string> names;
  for (std::uint32_t i = 0; d.params && i < d.n_params; ++i) {
    const beckon_param_desc& p = d.params[i];
    const std::string n = p.name ? p.name : "";
    if (n.empty() || !names.insert(n).second) problems.push_back("parameter #" + std::to_string(i) + " has an empty or repeated name");
    if (static_cast<int>(p.type) < BECKON_PARAM_BOOL || static_cast<int>(p.type) > BECKON_PARAM_MAP)
      problems.push_back("parameter '" + n + "' has an unknown type");
    if (p.required && p.default_json) problems.push_back("parameter '" + n + "' is required but has a default");
    if (p.required && !p.example_json) problems.push_back("required parameter '" + n + "' has no example value");
    if (!p.required && !p.default_json) problems.push_back("optional parameter '" + n + "' has no default");
    if (!std::isnan(p.min) && !std::isnan(p.max) && p.min > p.max) problems.push_back("parameter '" + n + "' has min > max");
    if (!p.description || !*p.description) problems.push_back("parameter '" + n + "' has no description");
    for (const char* text : {p.default_json, p.example_json}) {
      if (!text) continue;
      try {
        const std::string why = host::check_param_value(p, json::parse(text));
        if (!why.empty()) problems.push_back("parameter '" + n + "': its own default/example is invalid: " + why);
      } catch (const JsonError& e) {
        problems.push_back("parameter '" + n + "': default/example is not JSON: " + e.what());
      }
    }
  }
  std::set<std::string> ports;
  for (std::uint32_t i = 0; d.topics && i < d.n_topics; ++i) {
    const beckon_topic_desc& t = d.topics[i];
    const std::string port = t.port ? t.port : "";
    if (port.empty() || !ports.insert(port).second) problems.push_back("topic #" + std::to_string(i) + " has an empty or repeated port");
    if (!t.type_name || !find_type(t.type_name))
      problems.push_back("port '" + port + "' uses type '" + (t.type_name ? t.type_name : "") + "', which the SDK does not know");
    if (!t.default_topic || !*t.default_topic || *t.default_topic == '/')
      problems.push_back("port '" + port + "' needs a default DDS topic name without a leading '/'");
    if (static_cast<int>(t.qos) < BECKON_QOS_COMMAND || static_cast<int>(t.qos) > BECKON_QOS_STATE)
      problems.push_back("port '" + port + "' has an unknown QoS class");
  }
  if (!problems.empty()) {
    r.passed = false;
    for (const std::string& p : problems) r.detail += (r.detail.empty() ? "" : "; ") + p;
  } else {
    r.detail = std::to_string(d.n_params) + " parameters, " + std::to_string(d.n_topics) + " topics";
  }
  return r;
}

// Values of the wrong type, out of range or not allowed, for one parameter.
std::vector<std::pair<std::string, std::string>> bad_values(const beckon_param_desc& p) {
  std::vector<std::pair<std::string, std::string>> out;  // yaml, what it tests
  switch (p.type) {
    case BECKON_PARAM_BOOL: out.emplace_back("'not a bool'", "mistyped"); break;
    case BECKON_PARAM_INT: out.emplace_back("1.5", "mistyped"); break;
    case BECKON_PARAM_DOUBLE: out.emplace_back("'not a number'", "mistyped"); break;
    case BECKON_PARAM_STRING:
    case BECKON_PARAM_PATH: out.emplace_back("[1, 2]", "mistyped"); break;
    case BECKON_PARAM_LIST: out.emplace_back("{a: 1}", "mistyped"); break;
    case BECKON_PARAM_MAP: out.emplace_back("[1, 2]", "mistyped"); break;
  }
  if (p.type == BECKON_PARAM_INT || p.type == BECKON_PARAM_DOUBLE) {
    const auto fmt = [&](double x) {
      if (p.type == BECKON_PARAM_INT) return std::to_string(static_cast<long long>(std::floor(x)));
      std::ostringstream s;
      s.precision(17);
      s << x;
      std::string t = s.str();
      if (t.find_first_of(".e") == std::string::npos) t += ".0";
      return t;
    };
    if (!std::isnan(p.min)) out.emplace_back(fmt(p.min - std::max(1.0, std::fabs(p.min) * 0.5)), "below range");
    if (!std::isnan(p.max)) out.emplace_back(fmt(p.max + std::max(1.0, std::fabs(p.max) * 0.5)), "above range");
  }
  if (p.allowed) out.emplace_back(p.type == BECKON_PARAM_LIST ? "['__not_allowed__']" : "'__not_allowed__'", "not allowed");
  return out;
}

CheckResult check_schema(const host::Registry& registry, const beckon_type_desc& d) {
  CheckResult r{"parameter schema", true, ""};
  TempDir dir;
  const auto base = base_params(d);
  try {
    host::load_deployment(write_config(dir.path(), d, base), registry);
  } catch (const ConfigError& e) {
    r.passed = false;
    r.detail = "defaults (and examples of required parameters) do not validate: " + std::string(e.what());
    return r;
  }
  int rejected = 0;
  for (std::uint32_t i = 0; i < d.n_params; ++i) {
    const beckon_param_desc& p = d.params[i];
    for (const auto& [yaml, what] : bad_values(p)) {
      auto params = base;
      params.erase(p.name);
      const fs::path file = write_config(dir.path(), d, params, std::string(p.name) + ": " + yaml);
      try {
        host::load_deployment(file, registry);
        r.passed = false;
        r.detail += std::string(r.detail.empty() ? "" : "; ") + "'" + p.name + ": " + yaml + "' (" + what + ") was accepted";
      } catch (const ConfigError& e) {
        const auto& diags = e.diagnostics();
        const bool named = std::any_of(diags.begin(), diags.end(), [&](const host::Diagnostic& g) {
          return g.message.find(p.name) != std::string::npos && g.line > 0;
        });
        if (!named) {
          r.passed = false;
          r.detail += std::string(r.detail.empty() ? "" : "; ") + "error for '" + p.name + "' (" + what +
                      ") does not name the parameter with a position: " + e.what();
        }
        ++rejected;
      }
    }
  }
  if (r.passed) r.detail = "defaults valid; " + std::to_string(rejected) + " bad values rejected with positions";
  return r;
}

host::Deployment base_deployment(const host::Registry& registry, const beckon_type_desc& d, const TempDir& dir) {
  return host::load_deployment(write_config(dir.path(), d, base_params(d)), registry);
}

std::string status_text(host::Runtime& rt) {
  const auto s = rt.status().front();
  return "state " + std::string(host::to_string(s.state)) + (s.error.empty() ? "" : ", error: " + s.error);
}

// The topics readers of the domain subscribe to, as the participant knows them now.
std::set<std::string> subscribed_topics(dds_entity_t participant) {
  std::set<std::string> topics;
  const host::Entity reader(dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr));
  if (reader.get() <= 0) return topics;
  constexpr int kMax = 512;
  std::vector<void*> samples(kMax, nullptr);
  std::vector<dds_sample_info_t> infos(kMax);
  const dds_return_t n = dds_read(reader.get(), samples.data(), infos.data(), kMax, kMax);
  for (dds_return_t i = 0; i < n; ++i) {
    const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[static_cast<std::size_t>(i)]);
    if (infos[static_cast<std::size_t>(i)].valid_data && e->topic_name) topics.insert(e->topic_name);
  }
  if (n > 0) dds_return_loan(reader.get(), samples.data(), n);
  return topics;
}

// What of `changed` the type can decode: a top-level field whose changed value it refuses (a
// byte sequence is a base64 string, which 4 KB of garbage is not) keeps its value from `shape`,
// so every other field still carries the hostile value.
template <class TypeSupport>
Json decodable(const TypeSupport& type, const Json& shape, const Json& changed) {
  const auto decodes = [&](const Json& json) {
    std::vector<std::byte> storage(type.descriptor->m_size);
    bool ok = true;
    try {
      type.from_json(json, storage.data());
    } catch (const std::exception&) {
      ok = false;
    }
    dds_sample_free(storage.data(), type.descriptor, DDS_FREE_CONTENTS);
    return ok;
  };
  if (decodes(changed) || !changed.is_object() || !shape.is_object()) return changed;
  Json out = shape;
  for (const auto& [key, value] : json::to_object(changed)) {
    Json trial = out;
    trial[key] = value;
    if (decodes(trial)) out = std::move(trial);
  }
  return out;
}

// Writers for every port the plugin reads, with the QoS the plugin's reader gets.
struct InputWriters {
  struct Input {
    const TypeSupport* type;
    host::Entity topic;
    host::Entity writer;
    std::string port;
    std::string topic_name;
    bool command;
  };
  std::vector<Input> inputs;

  InputWriters(dds_entity_t participant, const host::Deployment& dep) {
    for (const host::ResolvedPort& p : dep.instances.front().ports) {
      if (p.direction != BECKON_READS) continue;
      const TypeSupport* type = find_type(p.type_name);
      if (!type) continue;
      Input in{type, host::Entity(dds_create_topic(participant, type->descriptor, p.topic.c_str(), nullptr, nullptr)), {},
               p.port, p.topic, p.qos_class == BECKON_QOS_COMMAND};
      // The port's own class (a latched port's reader matches only a latched writer).
      const host::QosPtr q = host::make_qos(p.qos_class);
      in.writer = host::Entity(dds_create_writer(participant, in.topic.get(), q.get(), nullptr));
      inputs.push_back(std::move(in));
    }
  }

  // Spins rt until every writer of a topic the instance subscribes to has matched its reader
  // (discovery is asynchronous, within a participant too), at most timeout_s; returns the ports
  // still unmatched. A plugin need not read every port it declares (an optional input), so which
  // topics have readers comes from the DCPSSubscription built-in topic.
  std::vector<std::string> wait_matched(host::Runtime& rt, double timeout_s) {
    const std::set<std::string> subscribed = subscribed_topics(rt.participant());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      std::vector<std::string> unmatched;
      for (const Input& in : inputs) {
        dds_publication_matched_status_t m{};
        if (subscribed.count(in.topic_name) &&
            (dds_get_publication_matched_status(in.writer.get(), &m) != DDS_RETCODE_OK || m.current_count == 0))
          unmatched.push_back(in.port + " (" + in.topic_name + ")");
      }
      if (unmatched.empty() || std::chrono::steady_clock::now() >= deadline) return unmatched;
      rt.spin(0.005);
    }
  }

  // Publish `count` samples made from json (a function of the type's zero sample as JSON).
  template <class MakeJson>
  void publish(int count, MakeJson&& make_json) {
    for (Input& in : inputs) {
      std::vector<std::byte> zero(in.type->descriptor->m_size);
      const Json shape = in.type->to_json(zero.data());
      const Json json = decodable(*in.type, shape, make_json(shape));
      for (int i = 0; i < count; ++i) {
        std::vector<std::byte> storage(in.type->descriptor->m_size);
        in.type->from_json(json, storage.data());
        dds_write(in.writer.get(), storage.data());
        dds_sample_free(storage.data(), in.type->descriptor, DDS_FREE_CONTENTS);
      }
    }
  }
};

// One instance of the type under test, alone in an isolated runtime, with writers for every
// port it reads.
struct KitRun {
  TempDir dir;
  host::Deployment dep;
  host::Runtime rt;
  InputWriters writers;

  KitRun(const host::Registry& registry, const beckon_type_desc& d)
      : dep(base_deployment(registry, d, dir)), rt(dep, options()), writers(rt.participant(), dep) {
    rt.start_executor(kInstance);
  }
  static host::Runtime::Options options() {
    host::Runtime::Options o;
    o.log_level = BECKON_LOG_ERROR;
    o.isolated = true;
    return o;
  }
  // Configures and activates the instance and waits until its readers hear the writers; on
  // failure says why in r.
  bool bring_up(CheckResult& r) {
    if (rt.transition(kInstance, Transition::configure) != Outcome::success ||
        rt.transition(kInstance, Transition::activate) != Outcome::success) {
      r.passed = false;
      r.detail = "could not bring the instance up (" + status_text(rt) + ")";
      return false;
    }
    if (const std::vector<std::string> unmatched = writers.wait_matched(rt, 10.0); !unmatched.empty()) {
      r.passed = false;
      r.detail = "no reader of the instance matched a writer with the port's QoS within 10 s:";
      for (const std::string& port : unmatched) r.detail += " " + port;
      return false;
    }
    return true;
  }
};

CheckResult check_lifecycle(const host::Registry& registry, const beckon_type_desc& d) {
  CheckResult r{"lifecycle x10", true, ""};
  KitRun run(registry, d);
  host::Runtime& rt = run.rt;
  const Transition cycle[] = {Transition::configure, Transition::activate, Transition::deactivate, Transition::cleanup};
  for (int round = 1; round <= 10 && r.passed; ++round) {
    for (const Transition t : cycle) {
      if (rt.transition(kInstance, t) != Outcome::success) {
        r.passed = false;
        r.detail = "round " + std::to_string(round) + ": " + std::string(host::to_string(t)) + " did not succeed (" +
                   status_text(rt) + ")";
        break;
      }
      if (t == Transition::activate) rt.spin(0.02);
    }
  }
  if (r.passed) {
    rt.transition(kInstance, Transition::configure);
    rt.transition(kInstance, Transition::shutdown);
    if (rt.status().front().state != State::finalized) {
      r.passed = false;
      r.detail = "shutdown from inactive did not finalize (" + status_text(rt) + ")";
    } else {
      r.detail = "configure/activate/deactivate/cleanup x10, then shutdown -> finalized";
    }
  }
  return r;
}

// Zero numbers become NaN, strings become long garbage: what a broken sender might send.
Json hostile(const Json& shape) {
  switch (shape.type()) {
    case Json::value_t::number_float: return Json("NaN");
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned: return shape;
    case Json::value_t::string: return Json(std::string(4096, '\x7f') + "\"\\{}");
    case Json::value_t::array: {
      Json out = Json::array();
      for (const Json& item : json::to_array(shape)) out.push_back(hostile(item));
      return out;
    }
    case Json::value_t::object: {
      Json out = Json::object();
      for (const auto& [k, v] : json::to_object(shape)) out[k] = hostile(v);
      return out;
    }
    default: return shape;
  }
}

CheckResult check_pending_input(const host::Registry& registry, const beckon_type_desc& d) {
  CheckResult r{"deactivate with pending input", true, ""};
  KitRun run(registry, d);
  host::Runtime& rt = run.rt;
  InputWriters& writers = run.writers;
  if (!run.bring_up(r)) return r;
  writers.publish(20, [](const Json& shape) { return shape; });
  const Outcome down = rt.transition(kInstance, Transition::deactivate);
  rt.spin(0.05);
  const Outcome up = rt.transition(kInstance, Transition::activate);
  rt.spin(0.1);
  const Outcome down2 = rt.transition(kInstance, Transition::deactivate);
  const Outcome clean = rt.transition(kInstance, Transition::cleanup);
  const Outcome shut = rt.transition(kInstance, Transition::shutdown);
  const auto s = rt.status().front();
  if (down != Outcome::success || up != Outcome::success || down2 != Outcome::success || clean != Outcome::success ||
      shut != Outcome::success || !s.error.empty()) {
    r.passed = false;
    r.detail = "transitions with " + std::to_string(writers.inputs.size()) + " input ports x20 pending samples: " +
               status_text(rt);
  } else {
    r.detail = std::to_string(writers.inputs.size()) + " input ports, 20 samples each pending at deactivate";
  }
  return r;
}

CheckResult check_hostile_input(const host::Registry& registry, const beckon_type_desc& d) {
  CheckResult r{"hostile input contained", true, ""};
  KitRun run(registry, d);
  host::Runtime& rt = run.rt;
  InputWriters& writers = run.writers;
  // Watch the health topic as any monitoring tool would.
  host::Entity health_topic(dds_create_topic(rt.participant(), &beckon_msg_Health_desc, host::kHealthTopic, nullptr, nullptr));
  const host::QosPtr hq = host::make_qos(BECKON_QOS_STATE);
  dds_qset_history(hq.get(), DDS_HISTORY_KEEP_LAST, 100);
  host::Entity health_reader(dds_create_reader(rt.participant(), health_topic.get(), hq.get(), nullptr));
  if (!run.bring_up(r)) return r;
  const int kSamples = 5;
  writers.publish(kSamples, hostile);
  rt.spin(0.2);
  const auto s = rt.status().front();
  // Only types with a floating-point field can carry the NaN that command ports must reject.
  const auto carries_nan = [](const InputWriters::Input& in) {
    std::vector<std::byte> zero(in.type->descriptor->m_size);
    std::vector<std::byte> sample(in.type->descriptor->m_size);
    const Json shape = in.type->to_json(zero.data());
    in.type->from_json(decodable(*in.type, shape, hostile(shape)), sample.data());
    const bool finite = in.type->all_finite(sample.data());
    dds_sample_free(sample.data(), in.type->descriptor, DDS_FREE_CONTENTS);
    return !finite;
  };
  std::size_t command_inputs = 0;
  for (const auto& in : writers.inputs) command_inputs += in.command && carries_nan(in) ? 1 : 0;
  if (!s.error.empty()) {
    // The plugin threw: the check is that the host contained it and said so on beckon/health.
    bool reported = false;
    void* samples[100] = {};
    dds_sample_info_t infos[100];
    const dds_return_t n = dds_take(health_reader.get(), samples, infos, 100, 100);
    for (dds_return_t i = 0; i < n; ++i) {
      const auto* h = static_cast<const beckon_msg_Health*>(samples[i]);
      if (infos[i].valid_data && str(h->instance) == kInstance && !str(h->error).empty()) reported = true;
    }
    if (n > 0) dds_return_loan(health_reader.get(), samples, n);
    r.passed = reported && s.state != State::active;
    r.detail = std::string(reported ? "plugin failed and was contained, health reported: " : "plugin failed but no health message: ") + s.error;
  } else if (command_inputs > 0 && s.rejected < command_inputs * kSamples) {
    r.passed = false;
    r.detail = "only " + std::to_string(s.rejected) + " of " + std::to_string(command_inputs * kSamples) +
               " NaN samples on command ports were rejected before the plugin saw them";
  } else {
    r.detail = std::to_string(writers.inputs.size()) + " input ports fed NaN and oversized strings; " +
               std::to_string(s.rejected) + " rejected; instance still " + std::string(host::to_string(s.state));
    if (s.state != State::active) {
      r.passed = false;
      r.detail += " (expected active)";
    }
  }
  rt.stop();
  return r;
}

Report check_type(const host::Registry& registry, const host::PluginType& type) {
  const beckon_type_desc& d = *type.desc;
  Report report{d.name ? d.name : "?", type.library->path().string(), {}};
  report.results.push_back(check_descriptor(d));
  if (!report.results.back().passed) return report;  // the rest would read garbage
  report.results.push_back(check_schema(registry, d));
  if (!report.results.back().passed) return report;
  for (auto* fn : {&check_lifecycle, &check_pending_input, &check_hostile_input}) {
    try {
      report.results.push_back(fn(registry, d));
    } catch (const std::exception& e) {
      report.results.push_back(CheckResult{"runtime", false, e.what()});
    }
  }
  return report;
}

}  // namespace

std::vector<std::string> check_names() {
  return {"descriptor", "parameter schema", "lifecycle x10", "deactivate with pending input", "hostile input contained"};
}

std::vector<Report> check(const std::string& target) {
  host::Registry registry;
  std::vector<std::string> names;
  std::error_code ec;
  if (fs::is_regular_file(target, ec)) {
    try {
      registry.add_library(target);
    } catch (const host::LoadError& e) {
      throw std::runtime_error(e.what());
    }
    for (const auto& [name, unused] : registry.types()) names.push_back(name);
    if (names.empty() && registry.problems().empty()) throw std::runtime_error(target + ": library provides no plugin types");
    if (!registry.problems().empty()) throw std::runtime_error(registry.problems().front());
  } else {
    registry = host::Registry::on_search_path();
    if (!registry.find(target)) {
      const std::string conflict = registry.conflict(target);
      throw std::runtime_error(conflict.empty() ? "'" + target + "' is neither a library file nor a known plugin type" : conflict);
    }
    names.push_back(target);
  }
  std::vector<Report> reports;
  for (const std::string& name : names) reports.push_back(check_type(registry, *registry.find(name)));
  return reports;
}

}  // namespace beckon::conformance
