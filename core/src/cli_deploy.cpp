// `beckon run` and `beckon validate`: a deployment config, checked completely, then run.
#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "beckon/host/config.hpp"
#include "beckon/host/registry.hpp"
#include "beckon/host/runtime.hpp"
#include "commands.hpp"

namespace beckon::cli {
namespace {

struct DeploymentOptions {
  std::string config;
  std::vector<std::string> overrides;  // --set instance.param=value
  std::optional<std::string> clock;    // --clock realtime|replay
  // run only
  std::optional<double> duration_s;
  std::string bus_log;
  std::vector<std::string> bus_log_topics;
  std::string log_level = "info";
};

// Loads and validates; prints every error and returns nullopt when the config is not valid.
std::optional<host::Deployment> load(const DeploymentOptions& o, host::Registry& registry) {
  try {
    std::vector<host::ParamOverride> overrides;
    for (const std::string& s : o.overrides) overrides.push_back(host::parse_override(s));
    host::Deployment deployment = host::load_deployment(o.config, registry, overrides);
    if (o.clock) deployment.clock = *o.clock == "replay" ? host::ClockMode::replay : host::ClockMode::realtime;
    return deployment;
  } catch (const host::ConfigError& e) {
    std::cerr << e.what() << e.diagnostics().size() << " error" << (e.diagnostics().size() == 1 ? "" : "s") << " in "
              << o.config << "; nothing was started\n";
    return std::nullopt;
  }
}

int validate(const DeploymentOptions& o) {
  host::Registry registry = host::Registry::on_search_path();
  const std::optional<host::Deployment> d = load(o, registry);
  if (!d) return kBadInput;
  std::cout << o.config << ": ok (" << d->instances.size() << " instances, clock "
            << (d->clock == host::ClockMode::replay ? "replay" : "realtime") << ", domain " << d->domain << ")\n";
  return kOk;
}

int run(const DeploymentOptions& o) {
  host::Registry registry = host::Registry::on_search_path();
  std::optional<host::Deployment> d = load(o, registry);
  if (!d) return kBadInput;
  host::Runtime::Options options;
  options.bus_log = o.bus_log;
  options.bus_log_topics = o.bus_log_topics;
  const std::vector<std::string> levels = {"debug", "info", "warn", "error"};
  options.log_level = static_cast<beckon_log_level>(std::find(levels.begin(), levels.end(), o.log_level) - levels.begin());
  try {
    host::Runtime::install_signal_handlers();
    host::Runtime runtime(std::move(*d), options);
    if (!runtime.start()) {
      runtime.stop();
      return kFailed;
    }
    runtime.run(o.duration_s);
    runtime.stop();
    for (const host::InstanceStatus& s : runtime.status())
      if (!s.error.empty()) {
        std::cerr << "instance '" << s.name << "' reported an error: " << s.error << "\n";
        return kFailed;
      }
  } catch (const std::exception& e) {
    std::cerr << "beckon run: " << e.what() << "\n";
    return kFailed;
  }
  return kOk;
}

void add_config_options(CLI::App& cmd, DeploymentOptions& o) {
  cmd.add_option("CONFIG", o.config, "deployment file (YAML)")->required();
  cmd.add_option("--set", o.overrides, "override a parameter: instance.param=value (value is YAML); repeatable")
      ->type_name("INST.PARAM=VALUE");
  cmd.add_option("--clock", o.clock, "override the config's clock (replay: as fast as possible, deterministic)")
      ->check(CLI::IsMember({"realtime", "replay"}));
}

}  // namespace

void add_deployment_commands(CLI::App& beckon, Builtins& out) {
  auto run_options = std::make_shared<DeploymentOptions>();
  CLI::App* run_cmd = subcommand(beckon, "run", "CONFIG [options]",
                                 "Starts every instance of CONFIG and runs until the duration passes, every source has\n"
                                 "ended its input, or SIGINT/SIGTERM. Exit 0 ran and stopped cleanly, 1 an instance\n"
                                 "failed, 2 bad arguments or config (nothing was started).");
  add_config_options(*run_cmd, *run_options);
  run_cmd->add_option("--duration", run_options->duration_s, "stop after S seconds of host time")
      ->type_name("S")
      ->check(at_least(0));
  run_cmd->add_option("--bus-log", run_options->bus_log, "write every sample on the deployment's topics as JSON lines")
      ->type_name("FILE");
  run_cmd->add_option("--bus-log-topic", run_options->bus_log_topics,
                      "log only this topic (repeat for more; default: every topic; a topic no instance uses is ignored)")
      ->type_name("TOPIC");
  run_cmd->add_option("--log-level", run_options->log_level, "debug, info, warn or error")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}));
  out.push_back({run_cmd, [run_options] { return run(*run_options); }});

  auto validate_options = std::make_shared<DeploymentOptions>();
  CLI::App* validate_cmd = subcommand(beckon, "validate", "CONFIG [--set inst.param=value]...",
                                      "Checks keys, plugin types, parameters (names, types, ranges, required), instance\n"
                                      "names, remaps and topic types without starting anything; prints every error as\n"
                                      "file:line:column. Exit 0 valid, 2 invalid.");
  add_config_options(*validate_cmd, *validate_options);
  out.push_back({validate_cmd, [validate_options] { return validate(*validate_options); }});
}

}  // namespace beckon::cli
