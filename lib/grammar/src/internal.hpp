// The compiled rule graph shared by the parser (parse.cpp), the matcher and the expander
// (match.cpp). Not installed.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "beckon/grammar/grammar.hpp"

namespace beckon::grammar {

enum class NodeKind { token, rule_ref, null_rule, void_rule, sequence, alternatives, optional, repeat };

// One node of the graph. Nodes refer to each other by index into Compiled::nodes, and rule
// references by index into Compiled::rules, so recursion is just a cycle of indices.
struct Node {
  NodeKind kind = NodeKind::null_rule;
  std::vector<std::string> words;     // token: one or more words (a quoted token may hold several)
  std::size_t rule = 0;               // rule_ref: the rule it names
  std::vector<std::size_t> children;  // sequence, alternatives, optional (1), repeat (1)
  std::vector<double> log_weights;    // alternatives: log of the normalised weight; empty = unweighted
  std::vector<std::string> tags;      // tags attached to this item, in order
  bool tags_need_number = false;      // a tag holds `#`: replaced by the value of the words matched
  int min_count = 0;                  // repeat: 0 for `*`, 1 for `+`
  // For skipping quickly: can this node match no words, and which words can it start with
  // (ids into Compiled::vocabulary, sorted).
  bool nullable = false;
  std::vector<int> first_words;
};

struct CompiledRule {
  std::string name;  // qualified: grammar.rule
  bool is_public = false;
  std::size_t body = 0;
};

struct Grammar::Compiled {
  std::string name;                 // the main grammar's name
  std::vector<Node> nodes;
  std::vector<CompiledRule> rules;
  std::vector<std::size_t> roots;   // public rules of the main grammar, in file order
  std::vector<std::string> vocabulary;  // every word of every token, sorted; index = word id
  int word_id(const std::string& word) const;  // -1 for a word no token has
};

// Fills Node::nullable and Node::first_words (a fixpoint, because rules may recurse).
void compute_first_words(Grammar::Compiled& compiled);

// ASCII lower case: tokens and sentence words are compared this way.
std::string lower(std::string_view text);

// Formats a number for a tag or slot: fixed notation, shortest round-trip ("321", "2.5").
std::string format_number(double value);

}  // namespace beckon::grammar
