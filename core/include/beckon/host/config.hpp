// Deployment configs: YAML in, a fully validated deployment out, or every error at once.
//
//   beckon: 1                 # format version
//   name: demo
//   domain: 0                 # DDS domain (ROS_DOMAIN_ID)
//   clock: realtime           # or replay
//   linger: 1.0               # s to keep running after a source reports the end of its input
//   include: [common.yaml]    # instances and qos of other files, before this file's
//   qos:                      # per-topic overrides of the class defaults
//     rt/cmd_vel: {reliability: reliable, durability: volatile, depth: 10, lifespan_ms: 500}
//     beckon/command: {liveliness_ms: 400}   # writers assert AUTOMATIC liveliness, 400 ms lease
//   instances:
//     - name: console
//       plugin: text.console
//       params: {file: commands.txt}
//       remap: {utterance: beckon/utterance}
//       dispatch: executor     # or inline (realtime only): see ResolvedInstance::inline_dispatch
//
// Scalars may use ${VAR} or ${VAR:-default}. `--set instance.param=value` overrides a parameter.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "beckon/host/registry.hpp"
#include "beckon/json.hpp"
#include "beckon/text/diagnostic.hpp"

namespace beckon::host {

using text::Diagnostic;

// Thrown with every problem found; nothing has been started.
class ConfigError : public text::DiagnosticError {
 public:
  using DiagnosticError::DiagnosticError;
};

enum class ClockMode { realtime, replay };

struct QosOverride {
  std::optional<bool> reliable;
  std::optional<bool> transient_local;
  std::optional<int> depth;
  std::optional<double> lifespan_ms;  // <= 0: no lifespan
  // Writers on the topic offer an AUTOMATIC liveliness lease of this many ms, so readers learn
  // within it that a writer's process died. Readers keep the default (infinite) request, so they
  // still match writers without a lease; see make_qos.
  std::optional<double> liveliness_ms;
};

// One port of an instance after remapping.
struct ResolvedPort {
  std::string port;
  std::string topic;
  std::string type_name;
  beckon_direction direction;
  beckon_qos_class qos_class;
};

struct ResolvedInstance {
  std::string name;
  std::string plugin;
  // `dispatch: inline`: under the realtime clock, reader callbacks may run on the DDS receive
  // thread when the instance is idle, saving a thread wake-up per sample (lowest latency; a slow
  // callback then delays other readers of the process). Default: the instance's own thread.
  bool inline_dispatch = false;
  PluginType type;
  std::map<std::string, Json> params;  // every declared parameter, defaults applied
  std::vector<ResolvedPort> ports;
  Diagnostic where;  // position of the instance in its file
};

struct Deployment {
  std::string file;
  std::string name;
  int domain = 0;
  ClockMode clock = ClockMode::realtime;
  double linger_s = 1.0;
  std::map<std::string, QosOverride> qos;  // by DDS topic name
  std::vector<ResolvedInstance> instances;
};

// A `--set instance.param=value` override.
struct ParamOverride {
  std::string instance;
  std::string param;
  std::string value_yaml;
  std::string origin;  // the argument as typed, for messages
};
// Parses "instance.param=value"; throws ConfigError for a malformed argument.
ParamOverride parse_override(const std::string& argument);

// Reads, substitutes, includes, overrides and validates; throws ConfigError with all problems.
Deployment load_deployment(const std::filesystem::path& file, const Registry& registry,
                           const std::vector<ParamOverride>& overrides = {});

// Validates one parameter value against its schema entry; returns an error message or "".
// Exposed for the conformance kit, which feeds it out-of-range and mistyped values.
std::string check_param_value(const beckon_param_desc& desc, const Json& value);

}  // namespace beckon::host
