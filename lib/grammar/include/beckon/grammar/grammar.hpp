// JSGF (W3C JSpeech Grammar Format 1.0) grammars: load, match sentences, expand.
//
//   const auto g = beckon::grammar::Grammar::load("movement.gram");
//   const beckon::grammar::Match m = g.match("go forward ten meters");
//   if (m.matched) use(m.slot("distance")->number);   // 10
//
// Tags of the form PREDICATE(VALUE) become slots (lower-cased); a `#` inside a tag is replaced
// by the numeric value of the words matched by the item the tag is attached to. See
// lib/grammar/README.md for the supported format and the conventions.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "beckon/text/diagnostic.hpp"

namespace beckon::grammar {

// One problem in a grammar file, with its position (1-based line and column).
using GrammarDiagnostic = text::Diagnostic;

// Thrown by Grammar::load/parse; carries every problem found, not only the first.
class GrammarError : public text::DiagnosticError {
 public:
  using DiagnosticError::DiagnosticError;
};

// A slot is one PREDICATE(VALUE) of a tag, lower-cased. `number` is set when VALUE is a number
// (for example after `#` substitution).
struct Slot {
  std::string name;
  std::string value;
  std::optional<double> number;

  // The value as a slot carries it on the bus: the number in shortest form ("10", "2.5")
  // when there is one, otherwise the text.
  std::string text() const;
};

struct Match {
  bool matched = false;
  std::string rule;                 // the public rule that matched (qualified: grammar.rule)
  std::vector<std::string> rules;   // every rule used, outermost first (pre-order)
  std::vector<std::string> tags;    // tag texts in sentence order, `#` substituted
  std::vector<Slot> slots;          // from the tags; a later predicate overrides an earlier one
  double score = 0;                 // sum of log(normalised weight) over weighted choices
  std::vector<std::string> words;   // the sentence as it was matched

  const Slot* slot(std::string_view name) const;
};

struct ExpandOptions {
  std::size_t limit = 100;     // at most this many sentences
  int max_repeats = 2;         // `*` expands to 0..max_repeats copies, `+` to 1..max_repeats
  int max_recursion = 3;       // a rule may be entered at most this many times on one path
};

class Grammar {
 public:
  // Reads a grammar file and everything it imports (see README: import resolution).
  static Grammar load(const std::filesystem::path& file);
  // Parses grammar text; imports resolve against `import_dir`. `file_name` names it in errors.
  static Grammar parse(std::string_view text, const std::string& file_name = "<string>",
                       const std::filesystem::path& import_dir = {});

  const std::string& name() const;
  // Public rules of the main grammar (qualified names), in file order: the sentence roots.
  std::vector<std::string> public_rules() const;

  // Matches a sentence (split on blanks, lower-cased, surrounding punctuation dropped) against
  // the public rules. The best parse wins: highest score, then the earlier alternative / rule.
  Match match(std::string_view sentence) const;

  // The whole grammar (imports resolved) as one self-contained JSGF text without tags, with a
  // single public rule <beckon_root> over the public rules: what a speech decoder is given.
  std::string to_jsgf() const;
  // Every word the grammar can produce, lower-cased and sorted.
  const std::vector<std::string>& vocabulary() const;

  // Accepted sentences, each as space-separated words, without duplicates.
  std::vector<std::string> expand(const ExpandOptions& options = {}) const;

  Grammar(Grammar&&) noexcept;
  Grammar& operator=(Grammar&&) noexcept;
  Grammar(const Grammar&) = delete;
  Grammar& operator=(const Grammar&) = delete;
  ~Grammar();

  struct Compiled;  // the rule graph; defined in grammar.cpp

 private:
  explicit Grammar(std::unique_ptr<const Compiled> compiled);
  std::unique_ptr<const Compiled> compiled_;
};

// Spoken English number words -> value, the same language as grammars/numbers.gram:
// zero/oh, cardinals up to a million ("three hundred and twenty one", "a thousand",
// "one million"), digit sequences ("one one two" = 112) and decimals ("two point five").
// Returns nullopt for anything else ("hundred hundred", "twenty ten", "").
std::optional<double> words_to_number(const std::vector<std::string>& words);
std::optional<double> words_to_number(std::string_view words);

// The sentence as Grammar::match sees it.
std::vector<std::string> normalize_words(std::string_view sentence);

// Folder of the grammars shipped with beckon (share/beckon/grammars), for `import <numbers.*>`
// from anywhere: used as a last import fallback. Empty path when unknown.
std::filesystem::path shipped_grammar_dir();

// The grammar file a plugin's `grammar` parameter names; empty = the shipped grammar
// `shipped_name`, found at run time. Throws std::runtime_error when that is not found.
std::filesystem::path grammar_file_or_shipped(const std::string& configured,
                                              const std::string& shipped_name = "movement.gram");

}  // namespace beckon::grammar
