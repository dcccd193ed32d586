// The built-in commands of `beckon` (the others are beckon-VERB programs, see main.cpp). Each
// file adds its commands to the top-level app with their own options; main runs the one given.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "beckon/cli/cli.hpp"

namespace beckon::cli {

// A built-in command: its CLI11 sub-command and what runs when it was given (an exit code).
struct Builtin {
  CLI::App* app;
  std::function<int()> run;
};
using Builtins = std::vector<Builtin>;

void add_deployment_commands(CLI::App& beckon, Builtins& out);  // run, validate      (cli_deploy.cpp)
void add_plugin_commands(CLI::App& beckon, Builtins& out);      // plugins, inspect, check (cli_plugins.cpp)
void add_bus_commands(CLI::App& beckon, Builtins& out);         // topics, echo, pub, record, play (cli_bus.cpp)

}  // namespace beckon::cli
