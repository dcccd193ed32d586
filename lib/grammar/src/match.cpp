// Matching a sentence against the rule graph, and enumerating sentences.
//
// The matcher is a memoised recursive-descent chart parser: for a node and a start word it
// computes every end word it can reach, keeping the best parse for each end. Results of rule
// references are memoised per (rule, start), which keeps the work polynomial in the sentence
// length; a rule met again at the same start while it is being computed yields nothing, which
// cuts left recursion (JSGF grammars are right-recursive in practice) instead of looping.
// `*` and `+` iterate over positions and require every repetition to consume a word, so an
// item that can match nothing cannot loop either.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <memory>
#include <iterator>
#include <set>

#include "internal.hpp"

namespace beckon::grammar {
namespace {

// How a parse was built: enough to list the rules used and the tags, in order.
struct Trace;
using TracePtr = std::shared_ptr<const Trace>;
struct Trace {
  enum class Kind { concat, rule, tagged } kind = Kind::concat;
  TracePtr first;   // concat: left part; rule/tagged: the content
  TracePtr second;  // concat: right part
  std::size_t rule = 0;
  std::vector<std::string> tags;
};

TracePtr concat(TracePtr a, TracePtr b) {
  if (!a) return b;
  if (!b) return a;
  return std::make_shared<const Trace>(Trace{Trace::Kind::concat, std::move(a), std::move(b), 0, {}});
}

// One way a node can match words[start, end).
struct Edge {
  std::size_t end = 0;
  double score = 0;
  TracePtr trace;
};
using Edges = std::vector<Edge>;  // at most one per end

// Keeps the better edge per end; on a tie the one offered first (the earlier alternative) stays.
void offer(Edges& edges, Edge candidate) {
  for (Edge& e : edges)
    if (e.end == candidate.end) {
      if (candidate.score > e.score) e = std::move(candidate);
      return;
    }
  edges.push_back(std::move(candidate));
}

class Matcher {
 public:
  Matcher(const Grammar::Compiled& grammar, const std::vector<std::string>& words)
      : grammar_(grammar), words_(words), memo_(grammar.rules.size() * (words.size() + 1)) {
    for (const std::string& w : words) word_ids_.push_back(grammar.word_id(w));
  }

  Edges match_rule(std::size_t rule, std::size_t start) {
    Memo& memo = memo_[rule * (words_.size() + 1) + start];
    if (memo.state == Memo::State::done) return memo.edges;
    if (memo.state == Memo::State::busy) return {};  // left recursion: this path adds nothing
    memo.state = Memo::State::busy;
    Edges edges = match(grammar_.rules[rule].body, start);
    for (Edge& e : edges) e.trace = std::make_shared<const Trace>(Trace{Trace::Kind::rule, e.trace, nullptr, rule, {}});
    // memo_ does not reallocate, so `memo` is still valid after the recursion.
    memo.edges = edges;
    memo.state = Memo::State::done;
    return edges;
  }

 private:
  struct Memo {
    enum class State { fresh, busy, done } state = State::fresh;
    Edges edges;
  };

  Edges match(std::size_t index, std::size_t start) {
    const Node& node = grammar_.nodes[index];
    if (!node.nullable) {  // most nodes cannot start at most words: skip them without work
      if (start == words_.size() || word_ids_[start] < 0 ||
          !std::binary_search(node.first_words.begin(), node.first_words.end(), word_ids_[start]))
        return {};
    }
    Edges edges = match_untagged(node, start);
    if (node.tags.empty()) return edges;
    Edges tagged;
    for (Edge& e : edges) {
      std::vector<std::string> tags = node.tags;
      if (node.tags_need_number) {
        const std::vector<std::string> span(words_.begin() + static_cast<std::ptrdiff_t>(start),
                                            words_.begin() + static_cast<std::ptrdiff_t>(e.end));
        const std::optional<double> value = words_to_number(span);
        if (!value) continue;  // `#` promises a number; words that are not one do not match here
        const std::string text = format_number(*value);
        for (std::string& tag : tags)
          for (std::size_t at = tag.find('#'); at != std::string::npos; at = tag.find('#', at + text.size()))
            tag.replace(at, 1, text);
      }
      e.trace = std::make_shared<const Trace>(Trace{Trace::Kind::tagged, e.trace, nullptr, 0, std::move(tags)});
      tagged.push_back(std::move(e));
    }
    return tagged;
  }

  Edges match_untagged(const Node& node, std::size_t start) {
    switch (node.kind) {
      case NodeKind::token: {
        if (start + node.words.size() > words_.size()) return {};
        for (std::size_t i = 0; i < node.words.size(); ++i)
          if (words_[start + i] != node.words[i]) return {};
        return {Edge{start + node.words.size(), 0, nullptr}};
      }
      case NodeKind::null_rule: return {Edge{start, 0, nullptr}};
      case NodeKind::void_rule: return {};
      case NodeKind::rule_ref: return match_rule(node.rule, start);
      case NodeKind::sequence: {
        Edges current = {Edge{start, 0, nullptr}};
        for (const std::size_t child : node.children) {
          Edges next;
          for (const Edge& left : current)
            for (Edge& right : match(child, left.end))
              offer(next, Edge{right.end, left.score + right.score, concat(left.trace, std::move(right.trace))});
          current = std::move(next);
          if (current.empty()) break;
        }
        return current;
      }
      case NodeKind::alternatives: {
        Edges out;
        for (std::size_t i = 0; i < node.children.size(); ++i) {
          const double log_weight = node.log_weights.empty() ? 0.0 : node.log_weights[i];
          if (std::isinf(log_weight)) continue;  // weight 0: never chosen
          for (Edge& e : match(node.children[i], start)) {
            e.score += log_weight;
            offer(out, std::move(e));
          }
        }
        return out;
      }
      case NodeKind::optional: {
        Edges out = {Edge{start, 0, nullptr}};
        for (Edge& e : match(node.children[0], start)) offer(out, std::move(e));
        return out;
      }
      case NodeKind::repeat: {
        // best[p]: the best way to reach word p with zero or more repetitions. Repetitions
        // that consume nothing are skipped, so positions only grow and this terminates.
        std::vector<std::optional<Edge>> best(words_.size() + 1);
        best[start] = Edge{start, 0, nullptr};
        bool one_empty_repetition = false;
        for (std::size_t p = start; p <= words_.size(); ++p) {
          if (!best[p]) continue;
          for (Edge& e : match(node.children[0], p)) {
            if (e.end == p) {
              one_empty_repetition = true;
              continue;
            }
            Edge candidate{e.end, best[p]->score + e.score, concat(best[p]->trace, std::move(e.trace))};
            if (!best[e.end] || candidate.score > best[e.end]->score) best[e.end] = std::move(candidate);
          }
        }
        Edges out;
        if (node.min_count == 0 || one_empty_repetition) out.push_back(*best[start]);
        for (std::size_t p = start + 1; p <= words_.size(); ++p)
          if (best[p]) out.push_back(std::move(*best[p]));
        return out;
      }
    }
    return {};
  }

  const Grammar::Compiled& grammar_;
  const std::vector<std::string>& words_;
  std::vector<int> word_ids_;  // -1: a word of no token
  std::vector<Memo> memo_;
};

void flatten(const TracePtr& trace, const Grammar::Compiled& grammar, Match& out) {
  if (!trace) return;
  switch (trace->kind) {
    case Trace::Kind::concat:
      flatten(trace->first, grammar, out);
      flatten(trace->second, grammar, out);
      return;
    case Trace::Kind::rule:
      out.rules.push_back(grammar.rules[trace->rule].name);
      flatten(trace->first, grammar, out);
      return;
    case Trace::Kind::tagged:
      // A tag belongs to the item before it, so it comes after that item's own tags.
      flatten(trace->first, grammar, out);
      out.tags.insert(out.tags.end(), trace->tags.begin(), trace->tags.end());
      return;
  }
}

bool is_slot_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
}

// Every NAME(VALUE) in a tag, e.g. "ACTION(NAVIGATE) ROOM(KITCHEN)" -> two slots.
void add_slots(const std::string& tag, std::vector<Slot>& slots) {
  std::size_t i = 0;
  while (i < tag.size()) {
    const std::size_t open = tag.find('(', i);
    if (open == std::string::npos) return;
    std::size_t name_start = open;
    while (name_start > i && is_slot_name_char(tag[name_start - 1])) --name_start;
    const std::size_t close = tag.find(')', open);
    if (close == std::string::npos) return;
    if (name_start < open) {
      Slot slot;
      slot.name = lower(tag.substr(name_start, open - name_start));
      std::string value = tag.substr(open + 1, close - open - 1);
      value.erase(0, value.find_first_not_of(' '));
      value.erase(value.find_last_not_of(' ') + 1);
      slot.value = lower(value);
      double number = 0;
      const auto result = std::from_chars(slot.value.data(), slot.value.data() + slot.value.size(), number);
      if (!slot.value.empty() && result.ec == std::errc() && result.ptr == slot.value.data() + slot.value.size() &&
          std::isfinite(number))
        slot.number = number;
      const auto same = std::find_if(slots.begin(), slots.end(), [&](const Slot& s) { return s.name == slot.name; });
      if (same != slots.end()) *same = std::move(slot);
      else slots.push_back(std::move(slot));
    }
    i = close + 1;
  }
}

// ---------------------------------------------------------------------------------------------
// Expansion: sets of sentences per node, each capped at the limit so products stay small.

using Sentence = std::vector<std::string>;
using Sentences = std::vector<Sentence>;

class Expander {
 public:
  Expander(const Grammar::Compiled& grammar, const ExpandOptions& options)
      : grammar_(grammar), options_(options), entered_(grammar.rules.size(), 0) {}

  Sentences expand_rule(std::size_t rule) {
    if (entered_[rule] >= options_.max_recursion) return {};
    ++entered_[rule];
    Sentences out = expand(grammar_.rules[rule].body);
    --entered_[rule];
    return out;
  }

 private:
  // Every left+right, walked by diagonals (i + j = 0, 1, 2, ...) so that a capped result still
  // varies both parts instead of repeating the first left sentence `limit` times.
  Sentences product(const Sentences& left, const Sentences& right) const {
    Sentences out;
    if (left.empty() || right.empty()) return out;
    for (std::size_t d = 0; d + 2 <= left.size() + right.size(); ++d)
      for (std::size_t i = d + 1 > right.size() ? d + 1 - right.size() : 0; i <= std::min(d, left.size() - 1); ++i) {
        if (out.size() >= options_.limit) return out;
        Sentence s = left[i];
        s.insert(s.end(), right[d - i].begin(), right[d - i].end());
        out.push_back(std::move(s));
      }
    return out;
  }

  void append(Sentences& out, Sentences more) const {
    for (Sentence& s : more) {
      if (out.size() >= options_.limit) return;
      out.push_back(std::move(s));
    }
  }

  Sentences expand(std::size_t index) {
    const Node& node = grammar_.nodes[index];
    switch (node.kind) {
      case NodeKind::token: return {node.words};
      case NodeKind::null_rule: return {Sentence{}};
      case NodeKind::void_rule: return {};
      case NodeKind::rule_ref: return expand_rule(node.rule);
      case NodeKind::sequence: {
        Sentences acc = {Sentence{}};
        for (const std::size_t child : node.children) {
          acc = product(acc, expand(child));
          if (acc.empty()) break;
        }
        return acc;
      }
      case NodeKind::alternatives: {
        Sentences out;
        for (std::size_t i = 0; i < node.children.size(); ++i)
          if (node.log_weights.empty() || !std::isinf(node.log_weights[i])) append(out, expand(node.children[i]));
        return out;
      }
      case NodeKind::optional: {
        Sentences out = {Sentence{}};
        append(out, expand(node.children[0]));
        return out;
      }
      case NodeKind::repeat: {
        const Sentences once = expand(node.children[0]);
        Sentences out;
        Sentences copies = {Sentence{}};
        for (int count = 0; count <= options_.max_repeats; ++count) {
          if (count >= node.min_count) append(out, copies);
          copies = product(copies, once);
          if (copies.empty()) break;
        }
        return out;
      }
    }
    return {};
  }

  const Grammar::Compiled& grammar_;
  const ExpandOptions& options_;
  std::vector<int> entered_;
};

std::string join(const Sentence& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : " ") + w;
  return out;
}

}  // namespace

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

int Grammar::Compiled::word_id(const std::string& word) const {
  const auto it = std::lower_bound(vocabulary.begin(), vocabulary.end(), word);
  return it != vocabulary.end() && *it == word ? static_cast<int>(it - vocabulary.begin()) : -1;
}

void compute_first_words(Grammar::Compiled& compiled) {
  std::set<std::string> words;
  for (const Node& node : compiled.nodes) words.insert(node.words.begin(), node.words.end());
  compiled.vocabulary.assign(words.begin(), words.end());
  const auto merge = [](std::vector<int>& into, const std::vector<int>& more) {
    std::vector<int> merged;
    std::set_union(into.begin(), into.end(), more.begin(), more.end(), std::back_inserter(merged));
    into = std::move(merged);
  };
  // Grow the sets until nothing changes; each pass only adds, so this ends.
  for (bool changed = true; changed;) {
    changed = false;
    for (Node& node : compiled.nodes) {
      bool nullable = false;
      std::vector<int> first;
      switch (node.kind) {
        case NodeKind::token: first = {compiled.word_id(node.words[0])}; break;
        case NodeKind::null_rule: nullable = true; break;
        case NodeKind::void_rule: break;
        case NodeKind::rule_ref: {
          const Node& body = compiled.nodes[compiled.rules[node.rule].body];
          nullable = body.nullable;
          first = body.first_words;
          break;
        }
        case NodeKind::sequence:
          nullable = true;
          for (const std::size_t child : node.children) {
            merge(first, compiled.nodes[child].first_words);
            if (!compiled.nodes[child].nullable) {
              nullable = false;
              break;
            }
          }
          break;
        case NodeKind::alternatives:
          for (std::size_t i = 0; i < node.children.size(); ++i) {
            if (!node.log_weights.empty() && std::isinf(node.log_weights[i])) continue;
            merge(first, compiled.nodes[node.children[i]].first_words);
            nullable = nullable || compiled.nodes[node.children[i]].nullable;
          }
          break;
        case NodeKind::optional:
        case NodeKind::repeat:
          first = compiled.nodes[node.children[0]].first_words;
          nullable = node.kind == NodeKind::optional || node.min_count == 0 || compiled.nodes[node.children[0]].nullable;
          break;
      }
      if (nullable != node.nullable || first != node.first_words) {
        node.nullable = nullable;
        node.first_words = std::move(first);
        changed = true;
      }
    }
  }
}

const Slot* Match::slot(std::string_view name) const {
  for (const Slot& s : slots)
    if (s.name == name) return &s;
  return nullptr;
}

std::vector<std::string> normalize_words(std::string_view sentence) {
  static constexpr std::string_view punctuation = ".,!?;:\"";
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < sentence.size()) {
    while (i < sentence.size() && std::isspace(static_cast<unsigned char>(sentence[i]))) ++i;
    std::size_t end = i;
    while (end < sentence.size() && !std::isspace(static_cast<unsigned char>(sentence[end]))) ++end;
    std::string_view word = sentence.substr(i, end - i);
    while (!word.empty() && punctuation.find(word.front()) != std::string_view::npos) word.remove_prefix(1);
    while (!word.empty() && punctuation.find(word.back()) != std::string_view::npos) word.remove_suffix(1);
    if (!word.empty()) words.push_back(lower(word));
    i = end;
  }
  return words;
}

Match Grammar::match(std::string_view sentence) const {
  Match out;
  out.words = normalize_words(sentence);
  Matcher matcher(*compiled_, out.words);
  std::optional<Edge> best;
  std::size_t best_root = 0;
  for (const std::size_t root : compiled_->roots)
    for (Edge& e : matcher.match_rule(root, 0))
      if (e.end == out.words.size() && (!best || e.score > best->score)) {
        best = std::move(e);
        best_root = root;
      }
  if (!best) return out;
  out.matched = true;
  out.score = best->score;
  out.rule = compiled_->rules[best_root].name;
  flatten(best->trace, *compiled_, out);
  for (const std::string& tag : out.tags) add_slots(tag, out.slots);
  return out;
}

std::vector<std::string> Grammar::expand(const ExpandOptions& options) const {
  // Sentences of the public rules taken in turns, so a small limit still shows every rule.
  Expander expander(*compiled_, options);
  std::vector<Sentences> per_root;
  std::size_t longest = 0;
  for (const std::size_t root : compiled_->roots) {
    per_root.push_back(expander.expand_rule(root));
    longest = std::max(longest, per_root.back().size());
  }
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < longest; ++i)
    for (const Sentences& sentences : per_root) {
      if (out.size() >= options.limit) return out;
      if (i >= sentences.size()) continue;
      std::string text = join(sentences[i]);
      if (seen.insert(text).second) out.push_back(std::move(text));
    }
  return out;
}

}  // namespace beckon::grammar
