// The command line itself: every command's help, unknown options and bad values refused with
// exit 2 naming them (a misspelt option on a robot runner must never be ignored), verbs found as
// beckon-VERB programs, and `beckon play`.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <set>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

// Every command and sub-command, built in or a beckon-VERB program.
const std::vector<std::vector<std::string>> kCommands = {
    {"run"},          {"validate"},          {"plugins"},          {"inspect"},         {"check"},
    {"topics"},       {"echo"},              {"pub"},              {"record"},          {"play"},
    {"grammar"},      {"grammar", "expand"}, {"grammar", "parse"}, {"eval"},            {"eval", "speech"},
    {"eval", "gestures"}, {"eval", "scenario"}, {"scenario"},      {"scenario", "generate"}, {"gesture"},
    {"gesture", "train"}, {"gesture", "synthetic"}, {"gesture", "info"}, {"plot"},     {"plot", "route"}};

TEST(Cli, EveryCommandsHelpExitsZeroWithItsUsage) {
  TempDir dir;
  for (const std::vector<std::string>& command : kCommands) {
    std::vector<std::string> args = command;
    args.push_back("--help");
    const RunResult r = beckon(args, dir);
    std::string name = "beckon";
    for (const std::string& word : command) name += " " + word;
    EXPECT_EQ(r.exit.code, 0) << r.description;
    EXPECT_EQ(r.out.rfind("usage: " + name, 0), 0u) << name << ":\n" << r.out;
    EXPECT_EQ(r.err, "") << r.description;
  }
  const RunResult top = beckon({"--help"}, dir);
  EXPECT_EQ(top.exit.code, 0);
  for (const char* word : {"run CONFIG", "play FILE", "eval speech", "gesture synthetic", "plot route"})
    EXPECT_TRUE(contains(top.out, word)) << word;
}

TEST(Cli, UnknownOptionsAndBadValuesExitTwoNamingThem) {
  TempDir dir;
  const std::string demo = kDemoConfig.string();
  const std::string gram = (kSourceDir / "lib/grammar/grammars/movement.gram").string();
  // Each: the arguments, and what the error must name.
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"validate", demo, "--no-such-option"}, "--no-such-option"},
      {{"run", demo, "--duraton=1"}, "--duraton"},
      {{"run", demo, "--duration", "soon"}, "--duration"},
      {{"run", demo, "--duration", "-1"}, "--duration"},
      {{"run", demo, "--log-level", "loud"}, "--log-level"},
      {{"run", demo, "extra.yaml"}, "extra.yaml"},
      {{"plugins", "--jsn"}, "--jsn"},
      {{"echo", "t", "--count", "0"}, "--count"},
      {{"echo", "t", "--domain", "233"}, "--domain"},
      {{"pub", "t", "{}", "--rate", "nan"}, "--rate"},
      {{"record", "t"}, "--output"},
      {{"play", (dir / "absent.jsonl").string()}, "absent.jsonl"},
      {{"grammar", "expand", gram, "--limit", "-1"}, "--limit"},
      {{"grammar", "expnad", gram}, "expnad"},
      {{"eval", "smells"}, "smells"},
      {{"eval", "speech", "--grammar", gram, "--labels", "x.tsv", "--treshold", "0.5"}, "--treshold"},
      {{"eval", "gestures", "--features", "toes", "--cross-subject", "d"}, "--features"},
      {{"eval", "scenario", "a.yaml", "--jobs", "0"}, "--jobs"},
      {{"gesture", "train", "--format", "photos", "d", "-o", "x.json"}, "--format"},
      {{"gesture", "synthetic", "-o", "x.json", "--variants", "0"}, "--variants"},
      {{"scenario", "generate", "--speech", "s"}, "--skeleton"},
      {{"plot", "route", "log.jsonl", "--out", "x.png"}, "--out"},
  };
  for (const auto& [args, named] : cases) {
    const RunResult r = beckon(args, dir);
    EXPECT_EQ(r.exit.code, 2) << r.description;
    EXPECT_TRUE(contains(r.err, named)) << named << " not named:\n" << r.description;
    EXPECT_EQ(r.out, "") << r.description;
  }
}

// `beckon VERB` runs beckon-VERB (git-style): a third party adds a verb by installing a program.
TEST(Cli, AVerbIsAProgramFoundOnThePath) {
  TempDir dir;
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  const fs::path program = dir.write("bin/beckon-hello", "#!/bin/sh\necho \"hello $*\"\nexit 3\n");
  ::chmod(program.c_str(), 0755);
  SpawnOptions options;
  options.env = {"PATH=" + bin.string() + ":/usr/bin:/bin"};
  const RunResult r = beckon({"hello", "world", "--loud"}, dir, 30, options);
  EXPECT_EQ(r.exit.code, 3) << r.description;  // its exit code is beckon's
  EXPECT_EQ(r.out, "hello world --loud\n") << r.description;
  EXPECT_TRUE(contains(beckon({"--help"}, dir, 30, options).out, "hello")) << "the help lists the verb";
  const RunResult missing = beckon({"goodbye"}, dir, 30, options);
  EXPECT_EQ(missing.exit.code, 2);
  EXPECT_TRUE(contains(missing.err, "unknown command 'goodbye'")) << missing.description;
}

// `beckon play` publishes a recording onto its topics with the recorded gaps.
TEST(Play, ARecordingPlaysBackOntoItsTopicsWithItsGaps) {
  TempDir dir;
  const std::string domain = std::to_string(domain::kPlay);
  std::string recording =
      R"({"format":"beckon-recording","version":1,"topics":[{"topic":"itest/play","type":"beckon::msg::Intent","reliable":true,"latched":false}]})"
      "\n";
  const char* actions[] = {"forward", "left", "stop"};
  for (int i = 0; i < 3; ++i)
    recording += R"({"t":)" + std::to_string(1'000'000'000LL + i * 400'000'000LL) +
                 R"(,"topic":"itest/play","type":"beckon::msg::Intent","data":{"action":")" + actions[i] + "\"}}\n";
  const fs::path file = dir.write("intents.jsonl", recording);
  Process echo(beckon_argv({"echo", "itest/play", "--type", "beckon::msg::Intent", "--count", "3", "--timeout", "30",
                            "--domain", domain}),
               dir.path());
  const auto started = std::chrono::steady_clock::now();
  const RunResult play = beckon({"play", file.string(), "--domain", domain, "--wait", "20"}, dir, 60);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_EQ(play.exit.code, 0) << play.description;
  EXPECT_TRUE(contains(play.err, "3 of 3 sample(s)")) << play.description;
  EXPECT_GE(took_s, 0.8) << "the recorded gaps (0.4 s each) were not kept";
  const auto e = echo.wait(40);
  ASSERT_TRUE(e) << echo.describe();
  EXPECT_EQ(e->code, 0) << echo.describe() << play.description;
  const std::vector<Json> got = json_lines(echo.out());
  ASSERT_EQ(got.size(), 3u) << echo.describe();
  for (int i = 0; i < 3; ++i) EXPECT_EQ(string_at(got[i], "action"), actions[i]) << json::dump(got[i]);

  // A broken line is named, and nothing is sent.
  const fs::path broken = dir.write("broken.jsonl", recording + "{\"t\": 5, \"topic\": \n");
  const RunResult bad = beckon({"play", broken.string(), "--domain", domain}, dir);
  EXPECT_EQ(bad.exit.code, 2) << bad.description;
  EXPECT_TRUE(contains(bad.err, broken.string() + ":5:")) << bad.description;
}

// The demo names three plugin types: a run maps those three plugin libraries and no other (the
// registry's cache says where each type is; only a new or changed library is opened to index it).
TEST(Registry, ADeploymentLoadsOnlyThePluginsItNames) {
  TempDir dir;
  SpawnOptions options;
  options.env = {"BECKON_REGISTRY=" + (dir / "registry.json").string(), "LD_DEBUG=files"};
  const auto plugins_loaded = [&] {
    const RunResult r = beckon({"run", kDemoConfig.string(), "--clock", "replay", "--duration", "0"}, dir, 60, options);
    EXPECT_EQ(r.exit.code, 0) << r.description;
    std::set<std::string> loaded;
    for (const std::string& line : lines(r.err)) {
      const auto at = line.find("calling init: ");
      if (at != std::string::npos && contains(line, "/beckon/plugins/")) loaded.insert(fs::path(line.substr(at + 14)).filename());
    }
    return loaded;
  };
  const std::set<std::string> cold = plugins_loaded();  // indexes every library once
  EXPECT_GT(cold.size(), 3u) << "the first run had to open every plugin library to index it";
  const std::set<std::string> warm = plugins_loaded();
  EXPECT_EQ(warm, (std::set<std::string>{"libbeckon_diffdrive_sim.so", "libbeckon_intent_keywords.so", "libbeckon_text_console.so"}));
}

}  // namespace
}  // namespace beckon::itest
