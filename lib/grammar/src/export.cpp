// Grammar::to_jsgf and vocabulary: the compiled graph written back as one flat JSGF grammar,
// for decoders (pocketsphinx) that have their own JSGF reader but know nothing of beckon's
// import fallback or tag conventions.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <sstream>

#include "internal.hpp"

namespace beckon::grammar {
namespace {

// Decoders accept only plain rule names; qualified names (grammar.rule) lose the dot.
std::string flat_rule_name(const std::string& qualified) {
  std::string out;
  for (const char c : qualified)
    out += (std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_') ? c : '_';
  return out;
}

class Writer {
 public:
  explicit Writer(const Grammar::Compiled& compiled) : c_(compiled) {}

  std::string write() {
    std::ostringstream body;
    for (const std::size_t root : c_.roots) reach(root);
    for (const std::size_t r : reached_) {
      body << '<' << flat_rule_name(c_.rules[r].name) << "> = ";
      node(body, c_.rules[r].body);
      body << ";\n";
    }
    std::ostringstream out;
    out << "#JSGF V1.0;\ngrammar beckon_flat;\n";
    // One public rule: decoders such as pocketsphinx search only the first public rule.
    out << "public <beckon_root> = ";
    for (std::size_t i = 0; i < c_.roots.size(); ++i)
      out << (i ? " | " : "") << '<' << flat_rule_name(c_.rules[c_.roots[i]].name) << '>';
    if (c_.roots.empty()) out << "<VOID>";
    out << ";\n" << body.str();
    return out.str();
  }

 private:
  void reach(std::size_t rule) {
    if (!reached_.insert(rule).second) return;
    visit_refs(c_.rules[rule].body);
  }
  void visit_refs(std::size_t n) {
    const Node& node = c_.nodes[n];
    if (node.kind == NodeKind::rule_ref) reach(node.rule);
    for (const std::size_t child : node.children) visit_refs(child);
  }

  void node(std::ostringstream& out, std::size_t n) const {
    const Node& x = c_.nodes[n];
    switch (x.kind) {
      case NodeKind::token:
        for (std::size_t i = 0; i < x.words.size(); ++i) out << (i ? " " : "") << lower(x.words[i]);
        break;
      case NodeKind::rule_ref: out << '<' << flat_rule_name(c_.rules[x.rule].name) << '>'; break;
      case NodeKind::null_rule: out << "<NULL>"; break;
      case NodeKind::void_rule: out << "<VOID>"; break;
      case NodeKind::sequence:
        out << '(';
        for (std::size_t i = 0; i < x.children.size(); ++i) {
          if (i) out << ' ';
          node(out, x.children[i]);
        }
        out << ')';
        break;
      case NodeKind::alternatives:
        out << '(';
        for (std::size_t i = 0; i < x.children.size(); ++i) {
          if (i) out << " | ";
          if (!x.log_weights.empty()) {
            char weight[32];
            std::snprintf(weight, sizeof weight, "/%.6g/ ", std::exp(x.log_weights[i]));
            out << weight;
          }
          node(out, x.children[i]);
        }
        out << ')';
        break;
      case NodeKind::optional:
        out << '[';
        node(out, x.children.at(0));
        out << ']';
        break;
      case NodeKind::repeat:
        out << '(';
        node(out, x.children.at(0));
        out << (x.min_count == 0 ? ")*" : ")+");
        break;
    }
  }

  const Grammar::Compiled& c_;
  std::set<std::size_t> reached_;
};

}  // namespace

std::filesystem::path grammar_file_or_shipped(const std::string& configured, const std::string& shipped_name) {
  if (!configured.empty()) return configured;
  const std::filesystem::path shipped = shipped_grammar_dir();
  if (shipped.empty())
    throw std::runtime_error("parameter 'grammar' is empty and the shipped grammar folder was not found");
  return shipped / shipped_name;
}

std::string Slot::text() const { return number ? format_number(*number) : value; }

std::string Grammar::to_jsgf() const { return Writer(*compiled_).write(); }

const std::vector<std::string>& Grammar::vocabulary() const { return compiled_->vocabulary; }

}  // namespace beckon::grammar
