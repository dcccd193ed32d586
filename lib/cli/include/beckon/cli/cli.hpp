// The command lines of `beckon` and every beckon-* program, on CLI11: each command has its own
// option list; an unknown option, a missing value or a bad one is an error that names it (exit
// 2); --help prints the command's usage and exits 0.
//
//   beckon::cli::Command app("beckon validate", "CONFIG [--set inst.param=value]...",
//                            "Checks CONFIG completely without starting anything.");
//   app.add_option("config", config, "deployment file")->required();
//   if (const auto done = beckon::cli::parse(app, argc, argv)) return *done;
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace beckon::cli {

// Exit codes of every beckon command.
inline constexpr int kOk = 0;
inline constexpr int kFailed = 1;    // ran, and what it checked or ran failed
inline constexpr int kBadInput = 2;  // bad arguments, files or configs: nothing was done

// A command: `name` as the user types it ("beckon grammar"), its arguments for the usage line and
// what it does. Its help starts "usage: NAME USAGE".
class Command : public CLI::App {
 public:
  Command(const std::string& name, const std::string& usage, const std::string& summary);
};
// A sub-command of parent, set up the same way; its name is the last word of `name`.
CLI::App* subcommand(CLI::App& parent, const std::string& word, const std::string& usage, const std::string& summary);

// Parses argv (argv[0] is skipped). nullopt: go on and run the command. Otherwise the exit code:
// kOk after --help (printed on stdout), kBadInput after a parse error (printed on stderr as
// "NAME: what (see NAME --help)").
std::optional<int> parse(CLI::App& app, int argc, const char* const* argv);

// The user-facing name of a (sub-)command: "beckon grammar parse".
std::string full_name(const CLI::App& app);

// Number checks with messages people read (CLI11's ranges print DBL_MAX and let NaN through).
extern const CLI::Validator kFinite;  // a finite number
CLI::Validator at_least(double minimum);  // a finite number >= minimum
CLI::Validator between(double minimum, double maximum);  // a finite number in [minimum, maximum]

}  // namespace beckon::cli
