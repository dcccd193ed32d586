// `beckon grammar expand|parse`: try a JSGF grammar from the command line.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include "beckon/grammar.hpp"
#include "beckon/host/config.hpp"
#include "beckon/host/registry.hpp"
#include "beckon/json.hpp"
#include "cli.hpp"

namespace beckon::cli {
namespace {

constexpr const char* kGrammarHelp = R"(usage: beckon grammar COMMAND ...
  expand GRAMMAR [--limit N]          print accepted sentences, one per line (default limit 100)
  parse (GRAMMAR | --config CONFIG) SENTENCE
                                      match SENTENCE; print one JSON object
                                      {"matched":true,"rule":...,"rules":[...],"tags":[...],"slots":{...}}
GRAMMAR is a JSGF file; imports resolve next to it (see sdk/grammar/README.md). With --config,
the grammar is the `grammar` parameter of the first instance in CONFIG that has one.
Exit codes: 0 ok / matched, 1 not matched, 2 bad input (grammar errors as file:line:column).
)";

constexpr const char* kExpandHelp = R"(usage: beckon grammar expand GRAMMAR [--limit N]
Prints sentences GRAMMAR accepts, one per line, at most N (default 100). `*` and `+` expand to
at most two copies and a rule is entered at most three times on one path.
)";

constexpr const char* kParseHelp = R"(usage: beckon grammar parse (GRAMMAR | --config CONFIG) SENTENCE
Matches SENTENCE against the public rules and prints one JSON object:
  {"matched":true,"rule":"g.r","rules":[...],"tags":[...],"slots":{"action":"move","distance":10}}
or {"matched":false}. Exit 0 matched, 1 not matched, 2 bad input.
)";

int grammar_error(const std::string& what, const grammar::GrammarError& e) {
  std::cerr << e.what();
  std::cerr << e.diagnostics().size() << " error" << (e.diagnostics().size() == 1 ? "" : "s") << " in " << what << "\n";
  return 2;
}

int cmd_expand(const Args& args) {
  if (args.has("--help")) {
    std::cout << kExpandHelp;
    return 0;
  }
  if (args.positional.size() != 2) {
    std::cerr << "beckon grammar expand: expected one GRAMMAR file (see --help)\n";
    return 2;
  }
  grammar::ExpandOptions options;
  if (const auto limit = args.value("--limit")) {
    const std::optional<double> n = parse_number(*limit, "--limit");
    if (!n) return 2;  // parse_number said why
    if (*n < 0 || *n != static_cast<double>(static_cast<std::size_t>(*n))) {
      std::cerr << "beckon grammar expand: --limit must be a whole number >= 0\n";
      return 2;
    }
    options.limit = static_cast<std::size_t>(*n);
  }
  const std::string file = args.positional[1];
  try {
    const grammar::Grammar g = grammar::Grammar::load(file);
    for (const std::string& sentence : g.expand(options)) std::cout << sentence << "\n";
  } catch (const grammar::GrammarError& e) {
    return grammar_error(file, e);
  }
  return 0;
}

// The grammar file of a deployment's recognizer: the first instance with a `grammar` parameter.
std::optional<std::string> grammar_of_config(const std::string& config) {
  host::Registry registry;
  registry.scan(host::Registry::default_search_path());
  host::Deployment deployment;
  try {
    deployment = host::load_deployment(config, registry);
  } catch (const host::ConfigError& e) {
    std::cerr << e.what();
    return std::nullopt;
  }
  for (const host::ResolvedInstance& instance : deployment.instances) {
    const auto it = instance.params.find("grammar");
    if (it == instance.params.end()) continue;
    if (!it->second.is_string() || it->second.as_string().empty()) {
      std::cerr << "beckon grammar parse: instance '" << instance.name << "' in " << config
                << " has no grammar file set\n";
      return std::nullopt;
    }
    // Path parameters arrive resolved against the config's folder; a plain string parameter
    // may not, so a relative name that is not found here is taken from the config's folder.
    const std::filesystem::path file = it->second.as_string();
    std::error_code ec;
    if (file.is_relative() && !std::filesystem::exists(file, ec))
      return (std::filesystem::path(config).parent_path() / file).string();
    return file.string();
  }
  std::cerr << "beckon grammar parse: no instance in " << config << " has a 'grammar' parameter\n";
  return std::nullopt;
}

Json match_json(const grammar::Match& m) {
  Json out = Json::object();
  out["matched"] = Json(m.matched);
  if (!m.matched) return out;
  out["rule"] = Json(m.rule);
  Json rules = Json::array();
  for (const std::string& r : m.rules) rules.push_back(Json(r));
  out["rules"] = std::move(rules);
  Json tags = Json::array();
  for (const std::string& t : m.tags) tags.push_back(Json(t));
  out["tags"] = std::move(tags);
  Json slots = Json::object();
  for (const grammar::Slot& s : m.slots) {
    if (!s.number) slots[s.name] = Json(s.value);
    else if (*s.number == std::floor(*s.number) && std::abs(*s.number) < 9e15) slots[s.name] = Json(static_cast<long long>(*s.number));
    else slots[s.name] = Json(*s.number);
  }
  out["slots"] = std::move(slots);
  return out;
}

int cmd_parse(const Args& args) {
  if (args.has("--help")) {
    std::cout << kParseHelp;
    return 0;
  }
  const std::optional<std::string> config = args.value("--config");
  const std::size_t expected = config ? 2 : 3;  // "parse" [GRAMMAR] SENTENCE
  if (args.positional.size() != expected) {
    std::cerr << "beckon grammar parse: expected " << (config ? "SENTENCE" : "GRAMMAR and SENTENCE")
              << " (quote the sentence; see --help)\n";
    return 2;
  }
  std::string file;
  if (config) {
    const std::optional<std::string> found = grammar_of_config(*config);
    if (!found) return 2;
    file = *found;
  } else {
    file = args.positional[1];
  }
  try {
    const grammar::Grammar g = grammar::Grammar::load(file);
    const grammar::Match m = g.match(args.positional.back());
    std::cout << match_json(m).dump() << "\n";
    return m.matched ? 0 : 1;
  } catch (const grammar::GrammarError& e) {
    return grammar_error(file, e);
  }
}

}  // namespace

int cmd_grammar(const Args& args) {
  const std::string sub = args.positional.empty() ? "" : args.positional[0];
  if (sub == "expand") return cmd_expand(args);
  if (sub == "parse") return cmd_parse(args);
  if (args.has("--help") || sub == "help") {
    std::cout << kGrammarHelp;
    return 0;
  }
  std::cerr << "beckon grammar: " << (sub.empty() ? "expected expand or parse" : "unknown command '" + sub + "'")
            << " (see beckon grammar --help)\n";
  return 2;
}

}  // namespace beckon::cli
