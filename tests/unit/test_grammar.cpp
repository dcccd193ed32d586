// The JSGF library (lib/grammar): parser features, errors with positions, imports, matching
// with tags and slots, numbers, expansion, and the shipped grammars.
#include <fstream>
#include <map>
#include <sstream>

#include "beckon/grammar/grammar.hpp"
#include "test_util.hpp"

namespace beckon::test {
namespace {

using grammar::Grammar;
using grammar::GrammarError;
using grammar::Match;
using grammar::words_to_number;

const fs::path kShipped = fs::path(BECKON_SOURCE_DIR) / "lib/grammar/grammars";

Grammar from(const std::string& body) { return Grammar::parse("#JSGF V1.0;\ngrammar test;\n" + body, "test.gram"); }

bool accepts(const Grammar& g, const std::string& sentence) { return g.match(sentence).matched; }

// The diagnostics of a grammar that must fail, as "line:column: message" lines.
std::vector<grammar::GrammarDiagnostic> errors_of(const std::string& text) {
  try {
    Grammar::parse(text, "bad.gram");
  } catch (const GrammarError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "grammar was accepted:\n" << text;
  return {};
}

std::string slot(const Match& m, const std::string& name) {
  const grammar::Slot* s = m.slot(name);
  return s ? s->value : "<none>";
}

// --- parser features -------------------------------------------------------------------------

TEST(GrammarParse, HeaderNameAndPublicRules) {
  const Grammar g = Grammar::parse("#JSGF V1.0 UTF-8 en-US;\ngrammar com.acme.demo;\npublic <a> = yes;\n<b> = no;\npublic <c> = <b>;\n");
  EXPECT_EQ(g.name(), "com.acme.demo");
  EXPECT_EQ(g.public_rules(), (std::vector<std::string>{"com.acme.demo.a", "com.acme.demo.c"}));
  EXPECT_TRUE(accepts(g, "yes"));
  EXPECT_TRUE(accepts(g, "no"));  // through the public <c>
}

TEST(GrammarParse, AlternativesGroupsOptionals) {
  const Grammar g = from("public <r> = (go | move) [to] [the] (kitchen | hall);");
  EXPECT_TRUE(accepts(g, "go kitchen"));
  EXPECT_TRUE(accepts(g, "move to the hall"));
  EXPECT_TRUE(accepts(g, "go the kitchen"));
  EXPECT_FALSE(accepts(g, "go to"));
  EXPECT_FALSE(accepts(g, "run to the kitchen"));
}

TEST(GrammarParse, StarAndPlus) {
  const Grammar g = from("public <r> = a <b>* c+;\n<b> = b | [x];");  // <b> can match nothing
  EXPECT_TRUE(accepts(g, "a c"));
  EXPECT_TRUE(accepts(g, "a b b x b c c c"));
  EXPECT_FALSE(accepts(g, "a b"));
  EXPECT_FALSE(accepts(g, "a"));
  const Grammar nested = from("public <r> = ((a)* | b)+ end;");
  EXPECT_TRUE(accepts(nested, "end"));  // + of something that can be empty
  EXPECT_TRUE(accepts(nested, "a a b a end"));
}

TEST(GrammarParse, NullAndVoid) {
  const Grammar g = from("public <r> = go <NULL> now | go <VOID> never;");
  EXPECT_TRUE(accepts(g, "go now"));
  EXPECT_FALSE(accepts(g, "go never"));
  EXPECT_TRUE(accepts(from("public <empty> = <NULL>;"), ""));
}

TEST(GrammarParse, CommentsAndQuotedTokens) {
  const Grammar g = from(
      "// a line comment\n/* a block\n comment */ public <r> = \"New York\" /* inline */ | \"it's\" // end\n;");
  EXPECT_TRUE(accepts(g, "new york"));  // a quoted token may hold several words
  EXPECT_TRUE(accepts(g, "New York."));  // case and surrounding punctuation do not matter
  EXPECT_TRUE(accepts(g, "it's"));
  EXPECT_FALSE(accepts(g, "new"));
}

TEST(GrammarParse, Recursion) {
  // Right recursion: any number of "very".
  const Grammar g = from("public <r> = <very> good;\n<very> = very <very> | <NULL>;");
  EXPECT_TRUE(accepts(g, "good"));
  EXPECT_TRUE(accepts(g, "very very very good"));
  // Left recursion is not supported by the matcher, but must not loop.
  const Grammar left = from("public <l> = <l> x | x;");
  EXPECT_TRUE(accepts(left, "x"));
  EXPECT_FALSE(accepts(left, "y"));
}

TEST(GrammarParse, WeightsChooseAmongAmbiguousParses) {
  // "turn" matches both alternatives; the heavier one wins.
  const Grammar g = from("public <r> = /0.2/ turn {LOW} | /0.8/ turn {HIGH};");
  EXPECT_EQ(g.match("turn").tags, std::vector<std::string>{"HIGH"});
  // Without weights the first alternative wins.
  const Grammar first = from("public <r> = turn {FIRST} | turn {SECOND};");
  EXPECT_EQ(first.match("turn").tags, std::vector<std::string>{"FIRST"});
  // Weight 0: never chosen.
  const Grammar zero = from("public <r> = /0/ never | /1/ always;");
  EXPECT_FALSE(accepts(zero, "never"));
  EXPECT_TRUE(accepts(zero, "always"));
}

// --- errors ----------------------------------------------------------------------------------

struct ErrorCase {
  std::string text;
  int line;
  int column;
  std::string contains;
};

TEST(GrammarErrors, EachKindWithPosition) {
  const std::string h = "#JSGF V1.0;\ngrammar g;\n";  // rules start on line 3
  const std::vector<ErrorCase> cases = {
      {"grammar g;\npublic <a> = x;", 1, 1, "header"},
      {"#JSGF V2.0;\ngrammar g;\npublic <a> = x;", 1, 1, "version"},
      {"#JSGF V1.0\ngrammar g;", 1, 1, "must end with ';'"},
      {"#JSGF V1.0;\npublic <a> = x;", 2, 1, "grammar NAME"},
      {h + "public <a> = x", 3, 15, "expected ';'"},
      {h + "public <a> = ;", 3, 14, "empty alternative"},
      {h + "public <a> = x | ;", 3, 18, "expected a word"},
      {h + "public <a> = (x | y;", 3, 20, "expected ')'"},
      {h + "public <a> = [x;", 3, 16, "expected ']'"},
      {h + "public <a> = x y);", 3, 17, "expected ';'"},
      {h + "public <a> = * x;", 3, 14, "must follow the item"},
      {h + "public <a> = {T} x;", 3, 14, "tag must follow"},
      {h + "public <a> = x /2/ y;", 3, 16, "weight must come first"},
      {h + "public <a> = /1/ x | y;", 3, 22, "every alternative has a weight"},
      {h + "public <a> = /abc/ x;", 3, 14, "invalid weight"},
      {h + "public <a> = /-1/ x;", 3, 14, "invalid weight"},
      {h + "public <a> = \"x;\n", 3, 14, "unterminated quoted token"},
      {h + "public <a> = x {tag;\n", 3, 16, "unterminated tag"},
      {h + "public <a> = <b;\n", 3, 14, "unterminated rule name"},
      {h + "public <a> = x; /* never closed", 3, 17, "unterminated comment"},
      {h + "public <a> = <b>;", 3, 14, "undefined rule <b>"},
      {h + "public <a> = x;\n<a> = y;", 4, 1, "already defined at line 3"},
      {h + "public <NULL> = x;", 3, 8, "special rule"},
      {h + "public <a> = <other.b>;", 3, 14, "not imported"},
      {h + "public <a> = x;\nimport <x.y>;", 4, 1, "imports must come before"},
      {h + "import <nothing>;\npublic <a> = x;", 3, 8, "qualified name"},
      {h + "import <nowhere.r>;\npublic <a> = <r>;", 3, 1, "cannot import <nowhere.r>"},
      {h + "<a> = x;", 2, 9, "no public rule"},
  };
  for (const ErrorCase& c : cases) {
    const auto diagnostics = errors_of(c.text);
    ASSERT_FALSE(diagnostics.empty()) << c.text;
    const auto& d = diagnostics[0];
    EXPECT_EQ(d.file, "bad.gram");
    EXPECT_EQ(d.line, c.line) << c.text << "\n-> " << d.str();
    EXPECT_EQ(d.column, c.column) << c.text << "\n-> " << d.str();
    EXPECT_NE(d.message.find(c.contains), std::string::npos) << c.text << "\n-> " << d.str();
  }
}

TEST(GrammarErrors, SeveralAtOnceAsFileLineColumn) {
  const std::string text = "#JSGF V1.0;\ngrammar g;\npublic <a> = x |;\npublic <b> = (y;\npublic <c> = z;\n";
  try {
    Grammar::parse(text, "many.gram");
    FAIL() << "accepted";
  } catch (const GrammarError& e) {
    ASSERT_EQ(e.diagnostics().size(), 2u);
    EXPECT_EQ(e.diagnostics()[0].line, 3);
    EXPECT_EQ(e.diagnostics()[1].line, 4);
    EXPECT_NE(std::string(e.what()).find("many.gram:3:17: error:"), std::string::npos) << e.what();
  }
  // Undefined rules are all reported too.
  const auto undefined = errors_of("#JSGF V1.0;\ngrammar g;\npublic <a> = <x> <y>;\npublic <b> = <z>;\n");
  ASSERT_EQ(undefined.size(), 3u);
  EXPECT_EQ(undefined[2].line, 4);
  EXPECT_EQ(undefined[2].column, 14);
}

TEST(GrammarErrors, MissingFile) {
  try {
    Grammar::load("/nonexistent/x.gram");
    FAIL();
  } catch (const GrammarError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.gram: error: cannot read"), std::string::npos) << e.what();
  }
}

// --- imports ---------------------------------------------------------------------------------

TEST(GrammarImports, AcrossFilesFromTheImportingFolder) {
  TempDir dir;
  dir.write("colors.gram", "#JSGF V1.0;\ngrammar colors;\npublic <color> = red {COLOR(RED)} | blue {COLOR(BLUE)};\n<secret> = x;\n");
  dir.write("com/acme/shapes.gram", "#JSGF V1.0;\ngrammar com.acme.shapes;\npublic <shape> = box | ball;\n");
  const fs::path main = dir.write("main.gram",
                                  "#JSGF V1.0;\ngrammar main;\nimport <colors.*>;\nimport <com.acme.shapes.shape>;\n"
                                  "public <pick> = pick [the] <color> <com.acme.shapes.shape> {ACTION(PICK)};\n"
                                  "public <other> = <colors.color> <shape>;\n");
  const Grammar g = Grammar::load(main);
  const Match m = g.match("pick the red ball");
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.rule, "main.pick");
  EXPECT_EQ(m.rules, (std::vector<std::string>{"main.pick", "colors.color", "com.acme.shapes.shape"}));
  EXPECT_EQ(slot(m, "color"), "red");
  EXPECT_EQ(slot(m, "action"), "pick");
  EXPECT_TRUE(accepts(g, "blue box"));
  // Only the main grammar's public rules are sentence roots.
  EXPECT_FALSE(accepts(g, "red"));
}

TEST(GrammarImports, Errors) {
  TempDir dir;
  dir.write("colors.gram", "#JSGF V1.0;\ngrammar colors;\npublic <color> = red;\n<secret> = x;\n");
  dir.write("wrongname.gram", "#JSGF V1.0;\ngrammar other;\npublic <r> = x;\n");
  dir.write("broken.gram", "#JSGF V1.0;\ngrammar broken;\npublic <r> = (x;\n");
  const auto load_errors = [&](const std::string& body) {
    const fs::path file = dir.write("main.gram", "#JSGF V1.0;\ngrammar main;\n" + body);
    try {
      Grammar::load(file);
    } catch (const GrammarError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(load_errors("import <colors.secret>;\npublic <a> = <secret>;\n").find("main.gram:3:1: error: rule <secret> is private"),
            std::string::npos);
  EXPECT_NE(load_errors("import <colors.*>;\npublic <a> = <colors.secret>;\n").find("main.gram:4:14: error: rule <secret> is private"),
            std::string::npos);
  EXPECT_NE(load_errors("import <colors.nope>;\npublic <a> = x;\n").find("main.gram:3:1: error: undefined rule <colors.nope>"),
            std::string::npos);
  EXPECT_NE(load_errors("import <wrongname.r>;\npublic <a> = <r>;\n").find("declares grammar 'other'"), std::string::npos);
  // A syntax error in an imported file is reported at its own position.
  EXPECT_NE(load_errors("import <broken.*>;\npublic <a> = <r>;\n").find("broken.gram:3:16: error: expected ')'"),
            std::string::npos);
  // Two imports that both define <color>.
  dir.write("paint.gram", "#JSGF V1.0;\ngrammar paint;\npublic <color> = green;\n");
  EXPECT_NE(load_errors("import <colors.*>;\nimport <paint.*>;\npublic <a> = <color>;\n").find("ambiguous"), std::string::npos);
  // An import cycle loads each file once.
  dir.write("ping.gram", "#JSGF V1.0;\ngrammar ping;\nimport <pong.*>;\npublic <ping> = ping [<pong>];\n");
  dir.write("pong.gram", "#JSGF V1.0;\ngrammar pong;\nimport <ping.*>;\npublic <pong> = pong [<ping>];\n");
  EXPECT_TRUE(accepts(Grammar::load(dir.path() / "ping.gram"), "ping pong ping pong"));
}

TEST(GrammarImports, LastComponentAndJsgfExtension) {
  TempDir dir;
  dir.write("tools.gram", "#JSGF V1.0;\ngrammar com.acme.tools;\npublic <tool> = hammer;\n");
  dir.write("sub/fruit.jsgf", "#JSGF V1.0;\ngrammar sub.fruit;\npublic <fruit> = apple;\n");
  const fs::path main = dir.write("main.gram", "#JSGF V1.0;\ngrammar main;\nimport <com.acme.tools.tool>;\n"
                                               "import <sub.fruit.*>;\npublic <r> = <tool> <fruit>;\n");
  EXPECT_TRUE(accepts(Grammar::load(main), "hammer apple"));
}

TEST(GrammarImports, ShippedNumbersFromAnywhere) {
  TempDir dir;
  const fs::path file = dir.write("count.gram", "#JSGF V1.0;\ngrammar count;\nimport <numbers.number>;\n"
                                                "public <count> = count to <number> {TARGET(#)};\n");
  EXPECT_EQ(slot(Grammar::load(file).match("count to forty two"), "target"), "42");
}

// --- tags and slots --------------------------------------------------------------------------

TEST(GrammarTags, OrderAndSlots) {
  const Grammar g = from(
      "public <go> = (go | drive) to [the] <room> {ACTION(NAVIGATE)};\n"
      "<room> = kitchen {ROOM(KITCHEN)} | \"living room\" {ROOM(LIVING_ROOM)} {FLOOR(ground)};\n"
      "public <two> = take me to <room> { ACTION(NAVIGATE) MODE( Guide ) } {plain tag};\n");
  Match m = g.match("go to the kitchen");
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.tags, (std::vector<std::string>{"ROOM(KITCHEN)", "ACTION(NAVIGATE)"}));
  EXPECT_EQ(slot(m, "action"), "navigate");
  EXPECT_EQ(slot(m, "room"), "kitchen");
  m = g.match("take me to living room");
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.rule, "test.two");
  EXPECT_EQ(m.tags, (std::vector<std::string>{"ROOM(LIVING_ROOM)", "FLOOR(ground)", "ACTION(NAVIGATE) MODE( Guide )", "plain tag"}));
  EXPECT_EQ(slot(m, "room"), "living_room");
  EXPECT_EQ(slot(m, "floor"), "ground");
  EXPECT_EQ(slot(m, "mode"), "guide");
  EXPECT_EQ(m.slots.size(), 4u);  // "plain tag" is a tag, not a slot
}

TEST(GrammarTags, LaterSlotOverridesAndNumericValues) {
  const Grammar g = from("public <r> = turn {ROT(90)} [around {ROT(180)}];");
  Match m = g.match("turn around");
  ASSERT_TRUE(m.matched);
  ASSERT_NE(m.slot("rot"), nullptr);
  EXPECT_EQ(m.slot("rot")->value, "180");
  ASSERT_TRUE(m.slot("rot")->number.has_value());
  EXPECT_EQ(*m.slot("rot")->number, 180);
  EXPECT_EQ(m.slots.size(), 1u);
  EXPECT_EQ(m.tags.size(), 2u);
}

TEST(GrammarTags, HashIsTheNumberOfTheTaggedWords) {
  const Grammar g = Grammar::parse("#JSGF V1.0;\ngrammar move;\nimport <numbers.number>;\n"
                                   "public <m> = move <number> {DISTANCE(#)} meters;\n"
                                   "public <w> = wait <number> {T(#) LABEL(#s)} seconds;\n",
                                   "move.gram", kShipped);
  Match m = g.match("move three hundred twenty one meters");
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.tags, std::vector<std::string>{"DISTANCE(321)"});
  ASSERT_NE(m.slot("distance"), nullptr);
  EXPECT_EQ(m.slot("distance")->number, 321.0);
  m = g.match("move three hundred and twenty one meters");
  EXPECT_EQ(slot(m, "distance"), "321");
  EXPECT_EQ(slot(g.match("move two point five meters"), "distance"), "2.5");
  EXPECT_EQ(slot(g.match("move one one two meters"), "distance"), "112");
  EXPECT_EQ(slot(g.match("move a million meters"), "distance"), "1000000");
  m = g.match("wait ten seconds");
  EXPECT_EQ(slot(m, "t"), "10");
  EXPECT_EQ(slot(m, "label"), "10s");
  EXPECT_FALSE(accepts(g, "move hundred hundred meters"));
  EXPECT_FALSE(accepts(g, "move meters"));
}

TEST(GrammarTags, RulePathOutermostFirst) {
  const Grammar g = from("public <a> = <b> <c>;\n<b> = x <d>;\n<c> = y;\n<d> = z;");
  const Match m = g.match("x z y");
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.rule, "test.a");
  EXPECT_EQ(m.rules, (std::vector<std::string>{"test.a", "test.b", "test.d", "test.c"}));
}

TEST(GrammarTags, EscapesAndTagsOnGroups) {
  const Grammar g = from("public <r> = (a b) {GROUP(AB) X(\\}y)} {SECOND} | [c {C}] {OPT};");
  Match m = g.match("a b");
  EXPECT_EQ(m.tags, (std::vector<std::string>{"GROUP(AB) X(}y)", "SECOND"}));
  EXPECT_EQ(slot(m, "x"), "}y");
  m = g.match("c");
  EXPECT_EQ(m.tags, (std::vector<std::string>{"C", "OPT"}));
  EXPECT_EQ(g.match("").tags, std::vector<std::string>{"OPT"});
}

// Every prefix of a real grammar either loads or throws GrammarError: never crashes or hangs.
TEST(GrammarErrors, EveryTruncationFailsCleanly) {
  std::ifstream in(kShipped / "movement.gram");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(text.size(), 500u);
  std::size_t failures = 0;
  for (std::size_t n = 0; n < text.size(); ++n) {
    try {
      Grammar::parse(text.substr(0, n), "cut.gram", kShipped);
    } catch (const GrammarError& e) {
      ++failures;
      ASSERT_FALSE(e.diagnostics().empty());
      EXPECT_GT(e.diagnostics()[0].line, 0) << e.what();
    }
  }
  EXPECT_GT(failures, text.size() / 2);
}

// --- numbers ---------------------------------------------------------------------------------

TEST(GrammarNumbers, WordsToNumber) {
  const std::vector<std::pair<std::string, double>> good = {
      {"zero", 0}, {"oh", 0}, {"one", 1}, {"ten", 10}, {"nineteen", 19}, {"twenty", 20}, {"ninety nine", 99},
      {"one hundred", 100}, {"a hundred", 100}, {"one hundred and five", 105}, {"three hundred twenty one", 321},
      {"three hundred and twenty one", 321}, {"one thousand two hundred", 1200}, {"a thousand", 1000},
      {"two thousand and one", 2001}, {"twelve thousand", 12000}, {"one hundred thousand", 100000},
      {"nine hundred ninety nine thousand nine hundred ninety nine", 999999}, {"one million", 1000000},
      {"a million", 1000000}, {"two point five", 2.5}, {"zero point zero five", 0.05}, {"one one two", 112},
      {"oh seven", 7}, {"one two three four five six seven eight nine", 123456789}, {"twenty one point oh", 21},
      {"Two Point Five", 2.5}};
  for (const auto& [words, value] : good) {
    const auto n = words_to_number(std::string_view(words));
    ASSERT_TRUE(n.has_value()) << words;
    EXPECT_DOUBLE_EQ(*n, value) << words;
  }
  const std::vector<std::string> bad = {"", "hundred", "hundred hundred", "one hundred hundred", "twenty ten",
                                        "ten one", "one hundred and", "and five", "a", "million", "two million",
                                        "one thousand thousand", "point five", "two point", "two point five point one",
                                        "two point twenty", "one zero hundred", "zero zero thousand", "five and",
                                        "meters", "one hundred one hundred"};
  for (const std::string& words : bad) EXPECT_FALSE(words_to_number(std::string_view(words)).has_value()) << words;
}

// numbers.gram and words_to_number agree: every sentence the grammar expands to has a value.
TEST(GrammarNumbers, GrammarMatchesFunction) {
  const Grammar g = Grammar::load(kShipped / "numbers.gram");
  grammar::ExpandOptions options;
  options.limit = 2000;
  const auto sentences = g.expand(options);
  EXPECT_GT(sentences.size(), 500u);
  for (const std::string& s : sentences) EXPECT_TRUE(words_to_number(std::string_view(s)).has_value()) << s;
  for (const std::string s : {"zero", "oh", "nineteen", "one hundred and five", "two thousand and one", "a million",
                              "nine hundred ninety nine thousand nine hundred ninety nine", "zero point zero five"})
    EXPECT_TRUE(accepts(g, s)) << s;
  for (const std::string s : {"hundred hundred", "twenty ten", "one hundred and", "two million"})
    EXPECT_FALSE(accepts(g, s)) << s;
}

// --- expansion -------------------------------------------------------------------------------

TEST(GrammarExpand, EnumeratesBounded) {
  const Grammar g = from("public <r> = (go | move) [now];");
  EXPECT_EQ(g.expand(), (std::vector<std::string>{"go", "go now", "move", "move now"}));
  grammar::ExpandOptions two;
  two.limit = 2;
  EXPECT_EQ(g.expand(two).size(), 2u);

  const Grammar repeat = from("public <r> = a b* c+;");
  const auto out = repeat.expand();
  EXPECT_EQ(out, (std::vector<std::string>{"a c", "a c c", "a b c", "a b c c", "a b b c", "a b b c c"}));

  // Recursion is cut: the result is finite and every sentence is accepted.
  const Grammar recursive = from("public <r> = <very> good;\n<very> = very <very> | <NULL>;");
  const auto sentences = recursive.expand();
  EXPECT_FALSE(sentences.empty());
  EXPECT_LE(sentences.size(), 5u);
  for (const std::string& s : sentences) EXPECT_TRUE(accepts(recursive, s)) << s;

  EXPECT_TRUE(from("public <r> = <VOID>;").expand().empty());
  EXPECT_TRUE(from("public <r> = /0/ x | /1/ y;").expand() == std::vector<std::string>{"y"});
}

// --- the shipped sample grammars -------------------------------------------------------------

TEST(GrammarSamples, Movement) {
  const Grammar g = Grammar::load(kShipped / "movement.gram");
  Match m = g.match("go forward ten meters");
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.rule, "movement.move");
  EXPECT_EQ(slot(m, "action"), "move");
  EXPECT_EQ(slot(m, "direction"), "forward");
  EXPECT_EQ(slot(m, "distance"), "10");
  EXPECT_EQ(slot(m, "unit"), "meters");
  m = g.match("turn left");
  EXPECT_EQ(slot(m, "action"), "turn");
  EXPECT_EQ(slot(m, "direction"), "left");
  EXPECT_EQ(m.slot("angle"), nullptr);
  m = g.match("please rotate right by ninety degrees");
  EXPECT_EQ(slot(m, "direction"), "right");
  EXPECT_EQ(slot(m, "angle"), "90");
  EXPECT_EQ(slot(m, "unit"), "degrees");
  m = g.match("Stop!");
  EXPECT_EQ(m.rule, "movement.stop");
  EXPECT_EQ(slot(m, "action"), "stop");
  EXPECT_FALSE(accepts(g, "go sideways"));
  EXPECT_FALSE(accepts(g, "go forward ten"));
  EXPECT_FALSE(accepts(g, "turn left by ninety"));
  EXPECT_FALSE(accepts(g, "make me a sandwich"));
  for (const std::string& s : g.expand()) EXPECT_TRUE(accepts(g, s)) << s;
}

TEST(GrammarSamples, Rooms) {
  const Grammar g = Grammar::load(kShipped / "rooms.gram");
  Match m = g.match("go to the kitchen");
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.tags, (std::vector<std::string>{"ROOM(KITCHEN)", "ACTION(NAVIGATE)"}));
  EXPECT_EQ(slot(m, "room"), "kitchen");
  EXPECT_EQ(slot(m, "action"), "navigate");
  m = g.match("take me to the living room");
  EXPECT_EQ(slot(m, "room"), "living_room");
  EXPECT_EQ(slot(m, "mode"), "guide");
  EXPECT_FALSE(accepts(g, "go to the garage"));
}

// A large grammar and a long sentence still match (bench/grammar_bench times the same cases).
TEST(GrammarScale, ThirtyWordsFewHundredRules) {
  std::ostringstream text;
  text << "#JSGF V1.0;\ngrammar big;\nimport <numbers.number>;\n";
  for (int i = 0; i < 300; ++i) text << "<w" << i << "> = word" << i << " | alt" << i << " [<number>];\n";
  text << "public <s> = (<w0> | <w1> | <w2> | <w3> | <thing>)+ <number> {N(#)} end;\n<thing> = ";
  for (int i = 0; i < 300; ++i) text << (i ? " | " : "") << "<w" << i << ">";
  text << ";\n";
  const Grammar g = Grammar::parse(text.str(), "big.gram", kShipped);
  std::string sentence;
  for (int i = 0; i < 24; ++i) sentence += "word" + std::to_string(i * 11) + " ";
  sentence += "three hundred and twenty one end";  // 30 words
  ASSERT_TRUE(g.match(sentence).matched);
  EXPECT_EQ(slot(g.match(sentence), "n"), "321");
}

// Highly ambiguous grammars stay polynomial: the chart keeps one parse per (rule, start, end)
// (bench/grammar_bench times it).
TEST(GrammarScale, AmbiguousNestedRepeats) {
  const Grammar g = from("public <r> = ((a | a a | <pair>)+ [<r>])* end;\n<pair> = a a | <pair> a;");
  std::string sentence;
  for (int i = 0; i < 29; ++i) sentence += "a ";
  EXPECT_TRUE(accepts(g, sentence + "end"));
  EXPECT_FALSE(accepts(g, sentence + "a"));
}

// The Scitos grammars (seed 001, issue 6): every sentence of the seed's Appendix A (its gaps
// filled), the variants, and the sentences that must not parse, from
// configs/grammars/scitos-sentences.tsv — each exactly its slots, nothing missing or extra.
TEST(ScitosGrammar, EveryListedSentenceGivesExactlyItsSlots) {
  const fs::path dir = fs::path(BECKON_SOURCE_DIR) / "configs/grammars";
  const Grammar g = Grammar::load(dir / "scitos.gram");
  std::ifstream in(dir / "scitos-sentences.tsv");
  ASSERT_TRUE(in) << "cannot read scitos-sentences.tsv";
  int accepted = 0, rejected = 0, line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    ASSERT_NE(tab, std::string::npos) << "line " << line_number << ": no tab";
    const std::string sentence = line.substr(0, tab), expected = line.substr(tab + 1);
    const Match m = g.match(sentence);
    if (expected == "-") {
      EXPECT_FALSE(m.matched) << "line " << line_number << ": '" << sentence << "' should not parse";
      ++rejected;
      continue;
    }
    ASSERT_TRUE(m.matched) << "line " << line_number << ": '" << sentence << "' does not parse";
    std::map<std::string, std::string> want, got;
    std::istringstream pairs(expected);
    for (std::string pair; pairs >> pair;) want[pair.substr(0, pair.find('='))] = pair.substr(pair.find('=') + 1);
    for (const grammar::Slot& slot : m.slots) got[slot.name] = slot.text();
    EXPECT_EQ(got, want) << "line " << line_number << ": '" << sentence << "'";
    ++accepted;
  }
  EXPECT_GE(accepted, 90);
  EXPECT_GE(rejected, 8);
}

}  // namespace
}  // namespace beckon::test
