// `beckon grammar expand|parse` as users run it: output, JSON and exit codes.
#include <gtest/gtest.h>

#include <algorithm>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

const std::string kGrammars = (kSourceDir / "lib/grammar/grammars").string();

TEST(Grammar, ParsePrintsOneJsonObjectAndExitCodes) {
  TempDir dir;
  const RunResult ok = beckon({"grammar", "parse", kGrammars + "/movement.gram", "go forward ten meters"}, dir);
  EXPECT_EQ(ok.exit.code, 0) << ok.description;
  const std::vector<std::string> out = lines(ok.out);
  ASSERT_EQ(out.size(), 1u) << ok.out;
  const Json j = json::parse(out[0]);
  EXPECT_TRUE(json::to_bool(j.at("matched")));
  EXPECT_EQ(json::to_string(j.at("rule")), "movement.move");
  EXPECT_EQ(json::to_string(json::to_array(j.at("rules"))[0]), "movement.move");
  EXPECT_EQ(json::to_array(j.at("tags")).size(), 4u);
  EXPECT_EQ(json::to_string(j.at("slots").at("action")), "move");
  EXPECT_EQ(json::to_string(j.at("slots").at("direction")), "forward");
  EXPECT_EQ(json::to_int(j.at("slots").at("distance")), 10);  // a JSON number
  EXPECT_EQ(json::to_string(j.at("slots").at("unit")), "meters");

  const RunResult no = beckon({"grammar", "parse", kGrammars + "/movement.gram", "make me a sandwich"}, dir);
  EXPECT_EQ(no.exit.code, 1) << no.description;
  EXPECT_EQ(no.out, "{\"matched\":false}\n");

  // --config: the `grammar` parameter of the demo's intent.grammar instance (a relative path).
  const RunResult config = beckon({"grammar", "parse", "--config", (kSourceDir / "configs/grammar-demo.yaml").string(),
                                   "go forward ten meters"}, dir);
  EXPECT_EQ(config.exit.code, 0) << config.description;
  const Json demo = json::parse(config.out);
  EXPECT_EQ(json::to_string(demo.at("slots").at("action")), "forward");
  EXPECT_EQ(json::to_int(demo.at("slots").at("distance")), 10);
}

TEST(Grammar, BadInputExitsTwoWithPositions) {
  TempDir dir;
  const std::string bad = dir.write("bad.gram", "#JSGF V1.0;\ngrammar bad;\npublic <a> = (x;\npublic <b> = <c>;\n").string();
  const RunResult r = beckon({"grammar", "parse", bad, "x"}, dir);
  EXPECT_EQ(r.exit.code, 2) << r.description;
  EXPECT_TRUE(contains(r.err, bad + ":3:16: error: expected ')'")) << r.err;
  const RunResult undefined = beckon({"grammar", "expand", dir.write("u.gram", "#JSGF V1.0;\ngrammar u;\npublic <b> = <c>;\n").string()}, dir);
  EXPECT_EQ(undefined.exit.code, 2);
  EXPECT_TRUE(contains(undefined.err, "u.gram:3:14: error: undefined rule <c>")) << undefined.err;
  EXPECT_EQ(beckon({"grammar", "parse", kGrammars + "/movement.gram"}, dir).exit.code, 2);  // no sentence
  EXPECT_EQ(beckon({"grammar", "frobnicate"}, dir).exit.code, 2);
  EXPECT_EQ(beckon({"grammar", "expand", kGrammars + "/movement.gram", "--limit", "-1"}, dir).exit.code, 2);
  // --config without any instance that has a grammar parameter.
  const RunResult config = beckon({"grammar", "parse", "--config", (kSourceDir / "configs/demo.yaml").string(), "stop"}, dir);
  EXPECT_EQ(config.exit.code, 2) << config.description;
  EXPECT_TRUE(contains(config.err, "has a 'grammar' parameter")) << config.err;
}

TEST(Grammar, ExpandAndHelp) {
  TempDir dir;
  const RunResult r = beckon({"grammar", "expand", kGrammars + "/movement.gram", "--limit", "12"}, dir);
  EXPECT_EQ(r.exit.code, 0) << r.description;
  const std::vector<std::string> out = lines(r.out);
  EXPECT_EQ(out.size(), 12u) << r.out;
  // Every public rule shows up even under a small limit.
  for (const std::string_view start : {"go ", "turn ", "stop"})
    EXPECT_TRUE(std::any_of(out.begin(), out.end(), [&](const std::string& l) { return l.rfind(start, 0) == 0; })) << start;
  for (const std::string& sentence : out) {
    const RunResult again = beckon({"grammar", "parse", kGrammars + "/movement.gram", sentence}, dir);
    EXPECT_EQ(again.exit.code, 0) << sentence;
  }
  const std::vector<std::vector<std::string>> helps = {
      {"grammar", "--help"}, {"grammar", "parse", "--help"}, {"grammar", "expand", "--help"}};
  for (const std::vector<std::string>& help : helps) {
    const RunResult h = beckon(help, dir);
    EXPECT_EQ(h.exit.code, 0);
    EXPECT_TRUE(contains(h.out, "usage: beckon grammar")) << h.out;
  }
  EXPECT_TRUE(contains(beckon({"--help"}, dir).out, "grammar parse"));
}

}  // namespace
}  // namespace beckon::itest
