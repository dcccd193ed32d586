// beckon-grammar (`beckon grammar expand|parse`): try a JSGF grammar from the command line.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "beckon/cli/cli.hpp"
#include "beckon/grammar/grammar.hpp"
#include "beckon/host/config.hpp"
#include "beckon/host/registry.hpp"
#include "beckon/json.hpp"

namespace beckon {
namespace {

int grammar_error(const std::string& what, const grammar::GrammarError& e) {
  std::cerr << e.what();
  std::cerr << e.diagnostics().size() << " error" << (e.diagnostics().size() == 1 ? "" : "s") << " in " << what << "\n";
  return 2;
}

// The grammar file of a deployment's recognizer: the first instance with a `grammar` parameter.
std::optional<std::string> grammar_of_config(const std::string& config) {
  const host::Registry registry = host::Registry::on_search_path();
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
    if (!it->second.is_string() || json::to_string(it->second).empty()) {
      std::cerr << "beckon grammar parse: instance '" << instance.name << "' in " << config
                << " has no grammar file set\n";
      return std::nullopt;
    }
    // Path parameters arrive resolved against the config's folder; a plain string parameter
    // may not, so a relative name that is not found here is taken from the config's folder.
    const std::filesystem::path file = json::to_string(it->second);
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

int expand(const std::string& file, std::size_t limit) {
  grammar::ExpandOptions options;
  options.limit = limit;
  try {
    const grammar::Grammar g = grammar::Grammar::load(file);
    for (const std::string& sentence : g.expand(options)) std::cout << sentence << "\n";
  } catch (const grammar::GrammarError& e) {
    return grammar_error(file, e);
  }
  return cli::kOk;
}

// words: GRAMMAR SENTENCE, or SENTENCE alone with --config.
int parse(const std::optional<std::string>& config, const std::vector<std::string>& words) {
  const std::size_t expected = config ? 1 : 2;
  if (words.size() != expected) {
    std::cerr << "beckon grammar parse: expected " << (config ? "SENTENCE" : "GRAMMAR and SENTENCE")
              << " (quote the sentence; see --help)\n";
    return cli::kBadInput;
  }
  std::string file;
  if (config) {
    const std::optional<std::string> found = grammar_of_config(*config);
    if (!found) return cli::kBadInput;
    file = *found;
  } else {
    file = words.front();
  }
  try {
    const grammar::Grammar g = grammar::Grammar::load(file);
    const grammar::Match m = g.match(words.back());
    std::cout << json::dump(match_json(m)) << "\n";
    return m.matched ? cli::kOk : cli::kFailed;
  } catch (const grammar::GrammarError& e) {
    return grammar_error(file, e);
  }
}

}  // namespace
}  // namespace beckon

int main(int argc, char** argv) {
  using namespace beckon;
  cli::Command app("beckon grammar", "(expand | parse) ...",
                   "Tries a JSGF grammar. GRAMMAR is a JSGF file; imports resolve next to it (lib/grammar/README.md).\n"
                   "Exit codes: 0 ok / matched, 1 not matched, 2 bad input (grammar errors as file:line:column).");
  app.require_subcommand(1);

  CLI::App* expand_cmd = cli::subcommand(app, "expand", "GRAMMAR [--limit N]",
                                         "Prints sentences GRAMMAR accepts, one per line. `*` and `+` expand to at most two\n"
                                         "copies and a rule is entered at most three times on one path.");
  std::string grammar_file;
  long long limit = 100;  // signed, so "-1" is refused rather than wrapped
  expand_cmd->add_option("GRAMMAR", grammar_file, "JSGF file")->required();
  expand_cmd->add_option("--limit", limit, "print at most N sentences")->check(cli::at_least(0));

  CLI::App* parse_cmd = cli::subcommand(app, "parse", "(GRAMMAR | --config CONFIG) SENTENCE",
                                        "Matches SENTENCE against the public rules and prints one JSON object:\n"
                                        "  {\"matched\":true,\"rule\":\"g.r\",\"rules\":[...],\"tags\":[...],\"slots\":{...}}\n"
                                        "or {\"matched\":false}. With --config, the grammar is the `grammar` parameter of the\n"
                                        "first instance in CONFIG that has one. Exit 0 matched, 1 not matched, 2 bad input.");
  std::optional<std::string> config;
  std::vector<std::string> words;
  parse_cmd->add_option("--config", config, "take the grammar of this deployment");
  parse_cmd->add_option("WORDS", words, "GRAMMAR and SENTENCE (quoted), or SENTENCE with --config")->required();

  if (const auto done = cli::parse(app, argc, argv)) return *done;
  if (expand_cmd->parsed()) return expand(grammar_file, static_cast<std::size_t>(limit));
  return parse(config, words);
}
