// Reading JSGF: a lexer and a recursive-descent parser per file, then linking every file's
// rules into one graph (Grammar::Compiled). Problems are collected, not thrown one by one, so a
// user sees every syntax error of a file and every undefined rule at once.
#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "internal.hpp"

namespace beckon::grammar {
namespace fs = std::filesystem;

std::string format_number(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed);
  return std::string(buffer, result.ptr);
}

namespace {

struct Location {
  int line = 1;
  int column = 1;
};

// ---------------------------------------------------------------------------------------------
// Lexer

enum class TokenKind {
  word, quoted, rule_ref, tag, weight, semicolon, equals, bar, star, plus,
  open_paren, close_paren, open_bracket, close_bracket, end
};

struct Token {
  TokenKind kind = TokenKind::end;
  std::string text;  // word/quoted: the text; rule_ref: the name without <>; tag: without {}
  double weight = 0;
  Location where;
};

std::string describe(const Token& t) {
  switch (t.kind) {
    case TokenKind::word: return "'" + t.text + "'";
    case TokenKind::quoted: return "\"" + t.text + "\"";
    case TokenKind::rule_ref: return "<" + t.text + ">";
    case TokenKind::tag: return "tag {" + t.text + "}";
    case TokenKind::weight: return "a weight";
    case TokenKind::semicolon: return "';'";
    case TokenKind::equals: return "'='";
    case TokenKind::bar: return "'|'";
    case TokenKind::star: return "'*'";
    case TokenKind::plus: return "'+'";
    case TokenKind::open_paren: return "'('";
    case TokenKind::close_paren: return "')'";
    case TokenKind::open_bracket: return "'['";
    case TokenKind::close_bracket: return "']'";
    case TokenKind::end: return "the end of the file";
  }
  return "?";
}

class Lexer {
 public:
  Lexer(std::string_view text, std::string file, std::vector<GrammarDiagnostic>& diagnostics)
      : text_(text), file_(std::move(file)), diagnostics_(diagnostics) {}

  // The `#JSGF V1.0 [encoding] [locale];` line, which must come first.
  void read_header() {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") advance(3);  // UTF-8 byte order mark
    skip_blanks_and_comments();
    const Location where = here();
    if (text_.substr(pos_, 5) != "#JSGF") {
      error(where, "expected the header '#JSGF V1.0;' at the start of the grammar");
      return;
    }
    advance(5);
    std::string header;
    while (pos_ < text_.size() && text_[pos_] != ';' && text_[pos_] != '\n') header += take();
    if (pos_ >= text_.size() || text_[pos_] != ';') {
      error(where, "the header '#JSGF V1.0 [encoding] [locale]' must end with ';'");
      return;
    }
    advance(1);
    std::istringstream fields(header);
    std::string version;
    fields >> version;
    if (version != "V1.0") error(where, "unsupported JSGF version '" + version + "' (expected V1.0)");
  }

  std::vector<Token> tokens() {
    std::vector<Token> out;
    for (;;) {
      skip_blanks_and_comments();
      Token t;
      t.where = here();
      if (pos_ >= text_.size()) {
        out.push_back(t);
        return out;
      }
      const char c = text_[pos_];
      switch (c) {
        case ';': t.kind = TokenKind::semicolon; break;
        case '=': t.kind = TokenKind::equals; break;
        case '|': t.kind = TokenKind::bar; break;
        case '*': t.kind = TokenKind::star; break;
        case '+': t.kind = TokenKind::plus; break;
        case '(': t.kind = TokenKind::open_paren; break;
        case ')': t.kind = TokenKind::close_paren; break;
        case '[': t.kind = TokenKind::open_bracket; break;
        case ']': t.kind = TokenKind::close_bracket; break;
        default: break;
      }
      if (t.kind != TokenKind::end) {
        advance(1);
        out.push_back(t);
        continue;
      }
      if (c == '"') {
        if (read_delimited('"', '"', t)) t.kind = TokenKind::quoted;
      } else if (c == '{') {
        if (read_delimited('{', '}', t)) {
          t.kind = TokenKind::tag;
          t.text.erase(0, t.text.find_first_not_of(" \t\r\n"));
          t.text.erase(t.text.find_last_not_of(" \t\r\n") + 1);
        }
      } else if (c == '<') {
        if (read_delimited('<', '>', t)) {
          t.kind = TokenKind::rule_ref;
          if (t.text.empty() || std::any_of(t.text.begin(), t.text.end(), [](char ch) {
                return std::isspace(static_cast<unsigned char>(ch)) != 0;
              }))
            error(t.where, "invalid rule name <" + t.text + ">");
        }
      } else if (c == '/') {
        if (read_delimited('/', '/', t)) {
          t.kind = TokenKind::weight;
          const std::string& w = t.text;
          const char* first = w.data();
          while (first < w.data() + w.size() && *first == ' ') ++first;
          const auto result = std::from_chars(first, w.data() + w.size(), t.weight);
          const bool trailing_blank_only = std::all_of(result.ptr, w.data() + w.size(), [](char ch) { return ch == ' '; });
          if (result.ec != std::errc() || !trailing_blank_only || !std::isfinite(t.weight) || t.weight < 0) {
            error(t.where, "invalid weight /" + w + "/: expected a non-negative number");
            t.weight = 1;
          }
        }
      } else {
        t.kind = TokenKind::word;
        while (pos_ < text_.size() && !is_special(text_[pos_])) t.text += take();
      }
      if (t.kind != TokenKind::end) out.push_back(t);
    }
  }

 private:
  static bool is_special(char c) {
    return std::isspace(static_cast<unsigned char>(c)) || std::string_view(";=|*+<>()[]{}/\"").find(c) != std::string_view::npos;
  }
  Location here() const { return {line_, column_}; }
  char take() {
    const char c = text_[pos_];
    advance(1);
    return c;
  }
  void advance(std::size_t n) {
    for (; n > 0 && pos_ < text_.size(); --n, ++pos_) {
      if (text_[pos_] == '\n') {
        ++line_;
        column_ = 1;
      } else {
        ++column_;
      }
    }
  }
  void error(Location where, std::string message) {
    diagnostics_.push_back({file_, where.line, where.column, std::move(message)});
  }

  void skip_blanks_and_comments() {
    for (;;) {
      while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) advance(1);
      if (text_.substr(pos_, 2) == "//") {
        while (pos_ < text_.size() && text_[pos_] != '\n') advance(1);
      } else if (text_.substr(pos_, 2) == "/*") {
        const Location where = here();
        const std::size_t close = text_.find("*/", pos_ + 2);
        if (close == std::string_view::npos) {
          error(where, "unterminated comment /* ...");
          advance(text_.size() - pos_);
          return;
        }
        advance(close + 2 - pos_);
      } else {
        return;
      }
    }
  }

  // Reads open ... close with backslash escapes (so `{a \} b}` holds "a } b"). False and an
  // error when the closing character is missing (rest of the line skipped).
  bool read_delimited(char open, char close, Token& t) {
    advance(1);
    while (pos_ < text_.size() && text_[pos_] != close) {
      if (text_[pos_] == '\\' && pos_ + 1 < text_.size()) advance(1);
      if (open != '{' && open != '"' && text_[pos_] == '\n') break;  // rule names and weights are one line
      t.text += take();
    }
    if (pos_ >= text_.size() || text_[pos_] != close) {
      const std::string what = open == '"' ? "quoted token" : open == '{' ? "tag" : open == '<' ? "rule name" : "weight";
      error(t.where, "unterminated " + what + ": missing '" + std::string(1, close) + "'");
      return false;
    }
    advance(1);
    return true;
  }

  std::string_view text_;
  std::string file_;
  std::vector<GrammarDiagnostic>& diagnostics_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
};

// ---------------------------------------------------------------------------------------------
// Parser: one file -> its declarations, with expansions as trees.

struct Expansion {
  NodeKind kind = NodeKind::null_rule;
  std::vector<std::string> words;
  std::string rule_name;  // rule_ref, as written
  std::vector<Expansion> children;
  std::vector<double> weights;  // alternatives; empty when unweighted
  std::vector<std::string> tags;
  int min_count = 0;
  Location where;
};

struct RuleDefinition {
  std::string name;
  bool is_public = false;
  Expansion body;
  Location where;
};

struct Import {
  std::string grammar;  // a.b of <a.b.rule>
  std::string rule;     // "*" for all public rules
  Location where;
};

struct GrammarFile {
  std::string file;  // as shown in messages
  fs::path dir;      // imports resolve against it
  std::string name;
  Location name_where;
  std::vector<Import> imports;
  std::vector<RuleDefinition> rules;
};

struct SyntaxError {
  Location where;
  std::string message;
};

class Parser {
 public:
  Parser(std::vector<Token> tokens, GrammarFile& out, std::vector<GrammarDiagnostic>& diagnostics)
      : tokens_(std::move(tokens)), out_(out), diagnostics_(diagnostics) {}

  void parse_file() {
    try {
      expect_word("grammar", "expected 'grammar NAME;' after the header");
      const Token& name = expect(TokenKind::word, "expected the grammar's name after 'grammar'");
      out_.name = name.text;
      out_.name_where = name.where;
      expect(TokenKind::semicolon, "expected ';' after the grammar name");
    } catch (const SyntaxError& e) {
      report(e);
      return;  // without a name nothing else can be linked sensibly
    }
    while (at_word("import")) statement([&] { parse_import(); });
    while (peek().kind != TokenKind::end) statement([&] { parse_rule(); });
  }

 private:
  // Runs one statement; on a syntax error records it and skips past the next ';'.
  template <class F>
  void statement(F&& body) {
    try {
      body();
    } catch (const SyntaxError& e) {
      report(e);
      while (peek().kind != TokenKind::end && peek().kind != TokenKind::semicolon) ++pos_;
      if (peek().kind == TokenKind::semicolon) ++pos_;
    }
  }

  void parse_import() {
    const Token& keyword = next();
    const Token& target = expect(TokenKind::rule_ref, "expected <grammar.rule> or <grammar.*> after 'import'");
    const std::size_t dot = target.text.rfind('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == target.text.size())
      throw SyntaxError{target.where, "import needs a qualified name <grammar.rule> or <grammar.*>, got <" +
                                          target.text + ">"};
    expect(TokenKind::semicolon, "expected ';' after the import");
    out_.imports.push_back({target.text.substr(0, dot), target.text.substr(dot + 1), keyword.where});
  }

  void parse_rule() {
    RuleDefinition rule;
    rule.where = peek().where;
    if (at_word("public")) {
      rule.is_public = true;
      ++pos_;
    } else if (at_word("import")) {
      throw SyntaxError{peek().where, "imports must come before the first rule"};
    }
    const Token& name = expect(TokenKind::rule_ref, "expected a rule definition '<name> = ...;'");
    if (name.text == "NULL" || name.text == "VOID")
      throw SyntaxError{name.where, "<" + name.text + "> is a special rule and cannot be defined"};
    if (name.text.find('.') != std::string::npos)
      throw SyntaxError{name.where, "a rule definition takes a simple name, not <" + name.text + ">"};
    rule.name = name.text;
    expect(TokenKind::equals, "expected '=' after <" + rule.name + ">");
    rule.body = parse_alternatives();
    expect(TokenKind::semicolon, "expected ';' at the end of rule <" + rule.name + ">, found " + describe(peek()));
    out_.rules.push_back(std::move(rule));
  }

  // alternatives := [weight] sequence ( '|' [weight] sequence )*
  Expansion parse_alternatives() {
    Expansion alternatives;
    alternatives.kind = NodeKind::alternatives;
    alternatives.where = peek().where;
    std::size_t weighted = 0;
    for (;;) {
      const Location where = peek().where;
      if (peek().kind == TokenKind::weight) {
        alternatives.weights.push_back(next().weight);
        ++weighted;
      } else {
        alternatives.weights.push_back(1);
      }
      alternatives.children.push_back(parse_sequence());
      if (weighted != 0 && weighted != alternatives.children.size())
        throw SyntaxError{where, "either every alternative has a weight or none has"};
      if (peek().kind != TokenKind::bar) break;
      ++pos_;
    }
    if (weighted == 0) alternatives.weights.clear();
    if (alternatives.children.size() == 1 && alternatives.weights.empty()) return std::move(alternatives.children[0]);
    return alternatives;
  }

  bool starts_item() const {
    const TokenKind k = peek().kind;
    return k == TokenKind::word || k == TokenKind::quoted || k == TokenKind::rule_ref ||
           k == TokenKind::open_paren || k == TokenKind::open_bracket;
  }

  Expansion parse_sequence() {
    Expansion sequence;
    sequence.kind = NodeKind::sequence;
    sequence.where = peek().where;
    while (starts_item()) {
      sequence.children.push_back(parse_item());
      if (peek().kind == TokenKind::weight) throw SyntaxError{peek().where, "a weight must come first in an alternative"};
    }
    if (sequence.children.empty()) {
      const Token& t = peek();
      if (t.kind == TokenKind::weight) throw SyntaxError{t.where, "a weight must come first in an alternative"};
      if (t.kind == TokenKind::tag) throw SyntaxError{t.where, "a tag must follow the item it belongs to"};
      if (t.kind == TokenKind::star || t.kind == TokenKind::plus)
        throw SyntaxError{t.where, describe(t) + " must follow the item it repeats"};
      throw SyntaxError{t.where, "expected a word, a quoted token, a <rule>, '(' or '[', found " + describe(t) +
                                     " (an empty alternative is written <NULL>)"};
    }
    if (sequence.children.size() == 1) return std::move(sequence.children[0]);
    return sequence;
  }

  // item := primary ( '*' | '+' | tag )*
  Expansion parse_item() {
    Expansion item = parse_primary();
    for (;;) {
      const Token& t = peek();
      if (t.kind == TokenKind::star || t.kind == TokenKind::plus) {
        Expansion repeat;
        repeat.kind = NodeKind::repeat;
        repeat.min_count = t.kind == TokenKind::plus ? 1 : 0;
        repeat.where = item.where;
        repeat.children.push_back(std::move(item));
        item = std::move(repeat);
        ++pos_;
      } else if (t.kind == TokenKind::tag) {
        item.tags.push_back(t.text);
        ++pos_;
      } else {
        return item;
      }
    }
  }

  Expansion parse_primary() {
    const Token& t = next();
    Expansion e;
    e.where = t.where;
    switch (t.kind) {
      case TokenKind::word:
        e.kind = NodeKind::token;
        e.words.push_back(lower(t.text));
        return e;
      case TokenKind::quoted: {
        e.kind = NodeKind::token;
        std::istringstream words(lower(t.text));
        for (std::string w; words >> w;) e.words.push_back(w);
        if (e.words.empty()) throw SyntaxError{t.where, "empty quoted token"};
        return e;
      }
      case TokenKind::rule_ref:
        if (t.text == "NULL") e.kind = NodeKind::null_rule;
        else if (t.text == "VOID") e.kind = NodeKind::void_rule;
        else {
          e.kind = NodeKind::rule_ref;
          e.rule_name = t.text;
        }
        return e;
      case TokenKind::open_paren:
      case TokenKind::open_bracket: {
        const bool optional = t.kind == TokenKind::open_bracket;
        Expansion inner = parse_alternatives();
        if (optional) {
          expect(TokenKind::close_bracket, "expected ']' to close the '[' at line " + std::to_string(t.where.line) +
                                               ", column " + std::to_string(t.where.column) + ", found " + describe(peek()));
          e.kind = NodeKind::optional;
          e.children.push_back(std::move(inner));
          return e;
        }
        expect(TokenKind::close_paren, "expected ')' to close the '(' at line " + std::to_string(t.where.line) +
                                           ", column " + std::to_string(t.where.column) + ", found " + describe(peek()));
        // A group is its content; keeping a separate node would only matter for tags, and
        // tags on the content node mean the same thing.
        return inner;
      }
      default: --pos_; throw SyntaxError{t.where, "unexpected " + describe(t)};
    }
  }

  const Token& peek() const { return tokens_[pos_]; }
  const Token& next() {
    const Token& t = tokens_[pos_];
    if (t.kind != TokenKind::end) ++pos_;
    return t;
  }
  bool at_word(std::string_view word) const { return peek().kind == TokenKind::word && peek().text == word; }
  const Token& expect(TokenKind kind, const std::string& message) {
    if (peek().kind != kind) throw SyntaxError{peek().where, message};
    return next();
  }
  void expect_word(std::string_view word, const std::string& message) {
    if (!at_word(word)) throw SyntaxError{peek().where, message};
    ++pos_;
  }
  void report(const SyntaxError& e) { diagnostics_.push_back({out_.file, e.where.line, e.where.column, e.message}); }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  GrammarFile& out_;
  std::vector<GrammarDiagnostic>& diagnostics_;
};

GrammarFile parse_file(std::string_view text, const std::string& file, const fs::path& dir,
                       std::vector<GrammarDiagnostic>& diagnostics) {
  GrammarFile out;
  out.file = file;
  out.dir = dir;
  Lexer lexer(text, file, diagnostics);
  lexer.read_header();
  Parser(lexer.tokens(), out, diagnostics).parse_file();
  return out;
}

std::optional<std::string> read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// Linker: load imported files, resolve every rule reference, build the graph.

class Linker {
 public:
  explicit Linker(std::vector<GrammarDiagnostic>& diagnostics) : diagnostics_(diagnostics) {}

  std::unique_ptr<Grammar::Compiled> link(GrammarFile main) {
    auto compiled = std::make_unique<Grammar::Compiled>();
    compiled->name = main.name;
    files_.push_back(std::move(main));
    load_imports();
    index_rules(*compiled);
    check_imported_rules();
    for (std::size_t f = 0; f < files_.size(); ++f)
      for (const RuleDefinition& rule : files_[f].rules) {
        const auto it = rule_index_.find(files_[f].name + "." + rule.name);
        if (it == rule_index_.end() || defined_at_[it->second] != &rule) continue;  // a duplicate
        const std::size_t body = build(*compiled, files_[f], rule.body);
        compiled->rules[it->second].body = body;
      }
    for (const RuleDefinition& rule : files_[0].rules)
      if (rule.is_public) {
        const std::size_t index = rule_index_.at(files_[0].name + "." + rule.name);
        if (std::find(compiled->roots.begin(), compiled->roots.end(), index) == compiled->roots.end())
          compiled->roots.push_back(index);
      }
    if (compiled->roots.empty() && !files_[0].name.empty())
      error(files_[0], files_[0].name_where, "grammar '" + files_[0].name + "' has no public rule to match");
    return compiled;
  }

 private:
  void error(const GrammarFile& file, Location where, std::string message) {
    diagnostics_.push_back({file.file, where.line, where.column, std::move(message)});
  }

  // Grammar a.b is looked for in the importing file's folder as a/b.gram, then b.gram, then
  // a.b.gram (each also with .jsgf), then in the same places under the shipped grammar folder.
  std::vector<fs::path> candidates(const fs::path& dir, const std::string& grammar) const {
    std::string nested = grammar;
    std::replace(nested.begin(), nested.end(), '.', '/');
    const std::string last = grammar.substr(grammar.rfind('.') == std::string::npos ? 0 : grammar.rfind('.') + 1);
    std::vector<fs::path> out;
    std::vector<fs::path> dirs = {dir};
    if (const fs::path shipped = shipped_grammar_dir(); !shipped.empty() && shipped != dir) dirs.push_back(shipped);
    for (const fs::path& d : dirs)
      for (const std::string& stem : {nested, last, grammar})
        for (const char* ext : {".gram", ".jsgf"}) {
          const fs::path p = d / (stem + ext);
          if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
        }
    return out;
  }

  void load_imports() {
    // files_ grows while we walk it; index, not iterator.
    for (std::size_t f = 0; f < files_.size(); ++f)
      for (std::size_t i = 0; i < files_[f].imports.size(); ++i) {
        const Import import = files_[f].imports[i];
        if (find_file(import.grammar)) continue;
        const std::vector<fs::path> paths = candidates(files_[f].dir, import.grammar);
        bool found = false;
        for (const fs::path& path : paths) {
          const std::optional<std::string> text = read_text(path);
          if (!text) continue;
          found = true;
          GrammarFile imported = parse_file(*text, path.string(), path.parent_path(), diagnostics_);
          if (!imported.name.empty() && imported.name != import.grammar) {
            error(files_[f], import.where, "import <" + import.grammar + "." + import.rule + ">: " + path.string() +
                                               " declares grammar '" + imported.name + "', not '" + import.grammar + "'");
            break;
          }
          if (!imported.name.empty()) files_.push_back(std::move(imported));
          break;
        }
        if (!found) {
          std::string looked;
          for (const fs::path& p : paths) looked += (looked.empty() ? "" : ", ") + p.string();
          error(files_[f], import.where, "cannot import <" + import.grammar + "." + import.rule + ">: no file for grammar '" +
                                             import.grammar + "' (looked for " + looked + ")");
        }
      }
  }

  const GrammarFile* find_file(const std::string& grammar) const {
    for (const GrammarFile& f : files_)
      if (f.name == grammar) return &f;
    return nullptr;
  }

  void index_rules(Grammar::Compiled& compiled) {
    for (const GrammarFile& file : files_)
      for (const RuleDefinition& rule : file.rules) {
        const std::string qualified = file.name + "." + rule.name;
        if (const auto it = rule_index_.find(qualified); it != rule_index_.end()) {
          const Location first = defined_at_[it->second]->where;
          error(file, rule.where, "rule <" + rule.name + "> is already defined at line " + std::to_string(first.line));
          continue;
        }
        rule_index_[qualified] = compiled.rules.size();
        defined_at_.push_back(&rule);
        compiled.rules.push_back({qualified, rule.is_public, 0});
      }
  }

  // `import <g.r>;` must name a public rule of g, whether or not it is used.
  void check_imported_rules() {
    for (const GrammarFile& file : files_)
      for (const Import& i : file.imports)
        if (i.rule != "*" && find_file(i.grammar)) public_rule(file, i.where, i.grammar, i.rule);
  }

  // A public rule `name` of grammar `grammar`, or nullopt (with an error) when it is missing/private.
  std::optional<std::size_t> public_rule(const GrammarFile& from, Location where, const std::string& grammar,
                                         const std::string& name) {
    const auto it = rule_index_.find(grammar + "." + name);
    if (it == rule_index_.end()) {
      error(from, where, "undefined rule <" + grammar + "." + name + ">");
      return std::nullopt;
    }
    if (!defined_at_[it->second]->is_public) {
      error(from, where, "rule <" + name + "> is private to grammar '" + grammar + "'");
      return std::nullopt;
    }
    return it->second;
  }

  std::optional<std::size_t> resolve(const GrammarFile& from, Location where, const std::string& name) {
    if (const std::size_t dot = name.rfind('.'); dot != std::string::npos) {
      const std::string grammar = name.substr(0, dot);
      const std::string rule = name.substr(dot + 1);
      if (grammar == from.name) {
        if (const auto it = rule_index_.find(name); it != rule_index_.end()) return it->second;
        error(from, where, "undefined rule <" + name + ">");
        return std::nullopt;
      }
      const bool imported = std::any_of(from.imports.begin(), from.imports.end(), [&](const Import& i) {
        return i.grammar == grammar && (i.rule == "*" || i.rule == rule);
      });
      if (!imported) {
        error(from, where, "rule <" + name + "> is not imported (add 'import <" + name + ">;')");
        return std::nullopt;
      }
      if (!find_file(grammar)) return std::nullopt;  // the failed import was reported already
      return public_rule(from, where, grammar, rule);
    }
    if (const auto it = rule_index_.find(from.name + "." + name); it != rule_index_.end()) return it->second;
    std::set<std::size_t> found;
    bool import_failed = false;
    for (const Import& i : from.imports) {
      if (i.rule != "*" && i.rule != name) continue;
      if (!find_file(i.grammar)) {
        import_failed = true;
        continue;
      }
      const auto it = rule_index_.find(i.grammar + "." + name);
      if (it != rule_index_.end() && defined_at_[it->second]->is_public) found.insert(it->second);
      else if (i.rule == name) import_failed = true;  // check_imported_rules reported it
    }
    if (found.size() == 1) return *found.begin();
    if (found.size() > 1) {
      error(from, where, "rule <" + name + "> is ambiguous: imported from several grammars; qualify it");
      return std::nullopt;
    }
    if (!import_failed) error(from, where, "undefined rule <" + name + ">");
    return std::nullopt;
  }

  std::size_t build(Grammar::Compiled& compiled, const GrammarFile& file, const Expansion& e) {
    Node node;
    node.kind = e.kind;
    node.words = e.words;
    node.tags = e.tags;
    node.min_count = e.min_count;
    for (const std::string& tag : node.tags)
      if (tag.find('#') != std::string::npos) node.tags_need_number = true;
    if (e.kind == NodeKind::rule_ref) {
      if (const auto target = resolve(file, e.where, e.rule_name)) node.rule = *target;
      else node.kind = NodeKind::void_rule;  // already reported; keeps the graph well formed
    }
    if (!e.weights.empty()) {
      double total = 0;
      for (const double w : e.weights) total += w;
      if (total <= 0) error(file, e.where, "every alternative has weight 0");
      for (const double w : e.weights)
        node.log_weights.push_back(w > 0 && total > 0 ? std::log(w / total) : -std::numeric_limits<double>::infinity());
    }
    for (const Expansion& child : e.children) node.children.push_back(build(compiled, file, child));
    compiled.nodes.push_back(std::move(node));
    return compiled.nodes.size() - 1;
  }

  std::vector<GrammarDiagnostic>& diagnostics_;
  std::vector<GrammarFile> files_;
  std::map<std::string, std::size_t> rule_index_;     // qualified name -> index in compiled.rules
  std::vector<const RuleDefinition*> defined_at_;     // by rule index
};

}  // namespace

Grammar::Grammar(std::unique_ptr<const Compiled> compiled) : compiled_(std::move(compiled)) {}
Grammar::Grammar(Grammar&&) noexcept = default;
Grammar& Grammar::operator=(Grammar&&) noexcept = default;
Grammar::~Grammar() = default;

const std::string& Grammar::name() const { return compiled_->name; }

std::vector<std::string> Grammar::public_rules() const {
  std::vector<std::string> out;
  for (const std::size_t r : compiled_->roots) out.push_back(compiled_->rules[r].name);
  return out;
}

Grammar Grammar::parse(std::string_view text, const std::string& file_name, const fs::path& import_dir) {
  std::vector<GrammarDiagnostic> diagnostics;
  GrammarFile main = parse_file(text, file_name, import_dir, diagnostics);
  // Linking a file whose own syntax is broken would mostly report follow-on errors.
  if (!diagnostics.empty()) throw GrammarError(std::move(diagnostics));
  // Linker keeps pointers into its own files_, so it lives until the graph is built.
  Linker linker(diagnostics);
  std::unique_ptr<Compiled> compiled = linker.link(std::move(main));
  if (!diagnostics.empty()) throw GrammarError(std::move(diagnostics));
  compute_first_words(*compiled);
  return Grammar(std::move(compiled));
}

Grammar Grammar::load(const fs::path& file) {
  const std::optional<std::string> text = read_text(file);
  if (!text) throw GrammarError({{file.string(), 0, 0, "cannot read the grammar file"}});
  return parse(*text, file.string(), file.parent_path());
}

fs::path shipped_grammar_dir() {
  std::vector<fs::path> places;
  // Installed: <prefix>/lib/libbeckon_grammar.so -> <prefix>/share/beckon/grammars, wherever the
  // prefix was moved to; then the configured prefix; then the source tree (uninstalled builds).
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&shipped_grammar_dir), &info) != 0 && info.dli_fname)
    places.push_back(fs::path(info.dli_fname).parent_path().parent_path() / "share/beckon/grammars");
  places.emplace_back(BECKON_GRAMMAR_INSTALL_DIR);
  places.emplace_back(BECKON_GRAMMAR_SOURCE_DIR);
  for (const fs::path& dir : places) {
    std::error_code ec;
    if (fs::is_directory(dir, ec)) return dir;
  }
  return {};
}

}  // namespace beckon::grammar
