// beckon: the host's command line. Built-in commands run here; any other `beckon VERB ...` runs
// the program beckon-VERB, git-style, so evaluators and tools (and a third party's own verbs)
// live in programs of their own and the host never loads their decoders. Exit codes: 0 ok,
// 1 runtime failure, 2 bad input or config.
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <algorithm>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"

#ifndef BECKON_INSTALL_LIBEXEC_DIR
#define BECKON_INSTALL_LIBEXEC_DIR "/usr/local/libexec/beckon"
#endif

namespace beckon::cli {
namespace {
namespace fs = std::filesystem;

constexpr const char* kUsage = R"(usage: beckon COMMAND [ARGS] [--help]

Deployments
  run CONFIG [--set inst.param=value]... [--duration S] [--bus-log FILE [--bus-log-topic T]...] [--log-level L] [--clock C]
                         start every instance of CONFIG and run until the duration passes,
                         every source has ended its input, or SIGINT/SIGTERM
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
                         write the topics' samples to a recording
  play FILE [--topic T]... [--speed X] [--loop]
                         publish a recording back onto its topics, with its timing

Grammars (JSGF; the beckon-grammar program)
  grammar expand GRAMMAR [--limit N]
                         print sentences the grammar accepts, one per line
  grammar parse (GRAMMAR | --config CONFIG) SENTENCE
                         match a sentence; print rule, tags and slots as JSON

Evaluation (beckon-eval)
  eval speech --grammar GRAMMAR --labels LABELS.tsv [--root DIR] [--json] [--plot PNG]
                         decode recordings like speech.pocketsphinx and score them
  eval gestures (--train DIR --test DIR | --cross-subject DIR) [--json]
                         classify skeleton clips by DTW
  eval scenario FILE... [--json] [--jobs N]
                         run timed speech + skeleton cases through a deployment and check
                         its commands and the robot's pose

Scenarios (beckon-scenario)
  scenario generate --speech DIR --skeleton DIR -o DIR
                         a scenario set mixing recorded speech and skeleton clips

Gestures (beckon-gesture)
  gesture train --format msr-action3d DIR -o DB
  gesture train --format recording FILE... --label LABEL -o DB [--append]
                         make a template database for gesture.dtw
  gesture synthetic -o DB [--variants N]
                         the template database of the scenarios' synthetic gestures
  gesture info DB        what a template database holds

Plots (beckon-plot)
  plot route BUS_LOG -o OUT.png [--map MAP.yaml]
                         the route a robot drove in a run, a marker per sentence, over its map

`beckon COMMAND --help` shows every option of a command. Any other `beckon VERB` runs the
program beckon-VERB found next to this executable, in <prefix>/libexec/beckon or on PATH.
Plugins are found in $BECKON_PLUGIN_PATH (colon-separated), <prefix>/lib/beckon/plugins next to
this executable, and the install prefix. Exit codes: 0 ok, 1 runtime failure, 2 bad input.
)";

// Where beckon-VERB programs are looked for, in order.
std::vector<fs::path> program_dirs() {
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(self.parent_path());
    dirs.push_back(self.parent_path().parent_path() / "libexec" / "beckon");
  }
  dirs.emplace_back(BECKON_INSTALL_LIBEXEC_DIR);
  if (const char* path = std::getenv("PATH")) {
    std::stringstream s(path);
    for (std::string dir; std::getline(s, dir, ':');)
      if (!dir.empty()) dirs.emplace_back(dir);
  }
  return dirs;
}

std::optional<fs::path> find_program(const std::string& verb) {
  for (const fs::path& dir : program_dirs()) {
    const fs::path candidate = dir / ("beckon-" + verb);
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

// beckon-* programs found that this help does not describe (a third party's verbs).
std::set<std::string> other_verbs() {
  static const std::set<std::string> described = {"grammar", "eval", "scenario", "gesture", "plot"};
  std::set<std::string> verbs;
  for (const fs::path& dir : program_dirs()) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("beckon-", 0) != 0 || ::access(entry.path().c_str(), X_OK) != 0) continue;
      const std::string verb = name.substr(7);
      if (!described.count(verb)) verbs.insert(verb);
    }
  }
  return verbs;
}

void print_usage(std::ostream& out) {
  out << kUsage;
  const std::set<std::string> others = other_verbs();
  if (others.empty()) return;
  out << "\nOther commands (beckon-VERB programs found):";
  for (const std::string& verb : others) out << " " << verb;
  out << "\n";
}

// Replaces this process with beckon-VERB and the rest of the arguments; returns only on failure.
int run_program(const std::string& verb, int argc, char** argv) {
  const std::optional<fs::path> program = find_program(verb);
  if (!program) {
    std::cerr << "beckon: unknown command '" << verb << "' (no built-in command and no beckon-" << verb
              << " program; see beckon --help)\n";
    return kBadInput;
  }
  std::vector<char*> args{const_cast<char*>(program->c_str())};
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execv(program->c_str(), args.data());
  std::cerr << "beckon: cannot run " << program->string() << ": " << std::strerror(errno) << "\n";
  return kBadInput;
}

}  // namespace
}  // namespace beckon::cli

int main(int argc, char** argv) {
  using namespace beckon::cli;
  if (argc < 2) {
    print_usage(std::cerr);
    return kBadInput;
  }
  const std::string first = argv[1];
  if (first == "--help" || first == "-h" || first == "help") {
    print_usage(std::cout);
    return kOk;
  }

  Command beckon("beckon", "COMMAND [ARGS] [--help]", "");
  beckon.require_subcommand(1);
  Builtins builtins;
  add_deployment_commands(beckon, builtins);
  add_plugin_commands(beckon, builtins);
  add_bus_commands(beckon, builtins);

  const bool builtin = std::any_of(builtins.begin(), builtins.end(), [&](const Builtin& b) { return b.app->get_name() == first; });
  if (!builtin) {
    if (first.rfind('-', 0) == 0) {
      std::cerr << "beckon: unknown option '" << first << "' (see beckon --help)\n";
      return kBadInput;
    }
    return run_program(first, argc, argv);
  }
  if (const auto done = parse(beckon, argc, argv)) return *done;
  for (const Builtin& b : builtins) {
    if (!b.app->parsed()) continue;
    try {
      return b.run();
    } catch (const std::exception& e) {
      std::cerr << "beckon " << b.app->get_name() << ": " << e.what() << "\n";
      return kFailed;
    }
  }
  return kBadInput;  // not reached: one sub-command is required
}
