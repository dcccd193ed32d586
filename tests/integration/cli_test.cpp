// The beckon CLI without a bus: validate, run of a bad config, plugins, inspect, pub's input checks.
#include <cstdlib>

#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

// "file:line:column: error: message" lines of a diagnostic dump, for the given file.
std::vector<std::smatch> diagnostics_for(const std::string& text, const std::string& file,
                                         std::vector<std::string>& storage) {
  storage = lines(text);
  std::vector<std::smatch> out;
  const std::regex re("^" + std::regex_replace(file, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
                      R"(:([0-9]+):([0-9]+): error: (.+)$)");
  for (const std::string& l : storage) {
    std::smatch m;
    if (std::regex_match(l, m, re)) out.push_back(m);
  }
  return out;
}

bool has_diag(const std::vector<std::smatch>& diags, int line, int column, const std::string& part) {
  for (const auto& m : diags)
    if (std::stoi(m[1]) == line && std::stoi(m[2]) == column && contains(m[3], part)) return true;
  return false;
}

// 1-based column of `needle` in line `line` (1-based) of text, so expectations need no counting.
int column_of(const std::string& text, int line, const std::string& needle) {
  const std::vector<std::string> ls = lines(text);
  const std::size_t at = ls.at(static_cast<std::size_t>(line - 1)).find(needle);
  if (at == std::string::npos) throw std::logic_error("'" + needle + "' is not on line " + std::to_string(line));
  return static_cast<int>(at) + 1;
}

// Errors the host finds without any plugin: keys, format version, clock, domain, linger,
// instance shape and names, unknown plugin types.
constexpr const char* kBadConfig =
    "beckon: 1\n"                        // 1
    "name: broken\n"                     // 2
    "domian: 3\n"                        // 3  unknown key, did you mean 'domain'
    "clock: sometimes\n"                 // 4  bad clock
    "linger: -2\n"                       // 5  bad linger
    "instances:\n"                       // 6
    "  - name: first\n"                  // 7
    "    plugin: no.such_plugin\n"       // 8  unknown plugin type
    "  - name: 9lives\n"                 // 9  bad instance name
    "    plugin: also.missing\n"         // 10 unknown plugin type
    "  - name: first\n"                  // 11 duplicate instance name
    "    plugin: no.such_plugin\n"       // 12
    "    colour: blue\n";                // 13 unknown instance key

TEST(Validate, BadConfigReportsEveryErrorWithPosition) {
  TempDir dir;
  const std::string cfg = dir.write("broken.yaml", kBadConfig).string();
  const RunResult r = beckon({"validate", cfg}, dir);
  ASSERT_FALSE(r.timed_out) << r.description;
  EXPECT_EQ(r.exit.code, 2) << r.description;
  EXPECT_EQ(r.out, "") << "validate of a bad config printed on stdout\n" << r.description;

  std::vector<std::string> storage;
  const auto diags = diagnostics_for(r.err, cfg, storage);
  EXPECT_GE(diags.size(), 7u) << "several errors must be reported at once\n" << r.description;
  const auto at = [&](int line, const std::string& needle, const std::string& message) {
    return has_diag(diags, line, column_of(kBadConfig, line, needle), message);
  };
  EXPECT_TRUE(at(3, "domian", "unknown key 'domian'")) << r.description;
  EXPECT_TRUE(at(3, "domian", "did you mean 'domain'")) << r.description;
  EXPECT_TRUE(at(4, "sometimes", "clock")) << r.description;
  EXPECT_TRUE(at(5, "-2", "linger")) << r.description;
  EXPECT_TRUE(at(8, "no.such_plugin", "unknown plugin type 'no.such_plugin'")) << r.description;
  EXPECT_TRUE(at(9, "9lives", "9lives")) << r.description;
  EXPECT_TRUE(at(10, "also.missing", "unknown plugin type 'also.missing'")) << r.description;
  EXPECT_TRUE(at(11, "first", "duplicate instance name 'first'")) << r.description;
  EXPECT_TRUE(at(13, "colour", "unknown key 'colour'")) << r.description;

  // Nothing but diagnostics and the summary on stderr; the summary counts them.
  const std::vector<std::string> err_lines = lines(r.err);
  ASSERT_FALSE(err_lines.empty());
  EXPECT_EQ(err_lines.size(), diags.size() + 1) << r.description;
  const std::string summary = err_lines.back();
  EXPECT_TRUE(contains(summary, std::to_string(diags.size()) + " errors in " + cfg)) << summary;
  EXPECT_TRUE(contains(summary, "nothing was started")) << summary;
}

TEST(Validate, MissingFileAndYamlSyntaxError) {
  TempDir dir;
  const RunResult missing = beckon({"validate", (dir / "absent.yaml").string()}, dir);
  EXPECT_EQ(missing.exit.code, 2) << missing.description;
  EXPECT_TRUE(contains(missing.err, "absent.yaml")) << missing.description;
  EXPECT_TRUE(contains(missing.err, "nothing was started")) << missing.description;

  const std::string cfg = dir.write("syntax.yaml", "beckon: 1\ninstances:\n  - name: [unclosed\n").string();
  const RunResult syntax = beckon({"validate", cfg}, dir);
  EXPECT_EQ(syntax.exit.code, 2) << syntax.description;
  EXPECT_TRUE(std::regex_search(syntax.err, std::regex(std::regex_replace(cfg, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
                                                           R"(:[0-9]+:[0-9]+: error: YAML)")))
      << syntax.description;
}

TEST(Validate, GoodConfigsExitZero) {
  TempDir dir;
  const std::string empty = dir.write("empty.yaml", "beckon: 1\nname: nothing\ndomain: 7\ninstances: []\n").string();
  const RunResult r = beckon({"validate", empty}, dir);
  EXPECT_EQ(r.exit.code, 0) << r.description;
  EXPECT_TRUE(contains(r.out, "ok (0 instances")) << r.description;
  EXPECT_TRUE(contains(r.out, "domain 7")) << r.description;
  EXPECT_EQ(r.err, "") << r.description;

  const RunResult demo = beckon({"validate", kDemoConfig.string()}, dir);
  EXPECT_EQ(demo.exit.code, 0) << demo.description;
  EXPECT_TRUE(contains(demo.out, ": ok (")) << demo.description;
  EXPECT_EQ(demo.err, "") << demo.description;

  // The shipped deployments validate as written (validation opens no device and no file).
  for (const char* config : {"gestures.yaml", "turtlebot-sim.yaml", "turtlebot.yaml", "speech-live.yaml",
                             "scitos-sim.yaml"}) {
    const RunResult r2 = beckon({"validate", (kSourceDir / "configs" / config).string()}, dir);
    EXPECT_EQ(r2.exit.code, 0) << r2.description;
    EXPECT_TRUE(contains(r2.out, ": ok (")) << r2.description;
  }
  // A real Scitos needs its own rooms file: without SCITOS_ROOMS its config says so.
  const std::string scitos = (kSourceDir / "configs" / "scitos.yaml").string();
  if (std::getenv("SCITOS_ROOMS") == nullptr) {
    const RunResult no_rooms = beckon({"validate", scitos}, dir);
    EXPECT_EQ(no_rooms.exit.code, 2) << no_rooms.description;
    EXPECT_TRUE(contains(no_rooms.err, "environment variable 'SCITOS_ROOMS' is not set")) << no_rooms.err;
  }
  const RunResult with_rooms = beckon({"validate", scitos}, dir, 60, {{"SCITOS_ROOMS=/tmp/rooms.yaml"}, false, {}});
  EXPECT_EQ(with_rooms.exit.code, 0) << with_rooms.description;
}

// Parameter, remap and qos errors need the bundled plugins' schemas.
TEST(Validate, PluginParameterErrors) {
  TempDir dir;
  const std::string text =
      "beckon: 1\n"                                        // 1
      "name: params\n"                                     // 2
      "instances:\n"                                       // 3
      "  - name: console\n"                                // 4
      "    plugin: text.consol\n"                          // 5 did you mean
      "  - name: console2\n"                               // 6
      "    plugin: text.console\n"                         // 7
      "    params: {intervall: 1, start_delay: fast}\n"    // 8 unknown, mistyped
      "  - name: console3\n"                               // 9
      "    plugin: text.console\n"                         // 10
      "    params: {interval: 1000}\n"                     // 11 out of range
      "    remap: {utterances: x}\n"                       // 12 no such port
      "qos:\n"                                             // 13
      "  nobody/reads: {depth: 3}\n";                      // 14 qos for an unused topic
  const std::string cfg = dir.write("params.yaml", text).string();
  const RunResult r = beckon({"validate", cfg}, dir);
  EXPECT_EQ(r.exit.code, 2) << r.description;
  std::vector<std::string> storage;
  const auto diags = diagnostics_for(r.err, cfg, storage);
  EXPECT_EQ(diags.size(), 6u) << r.description;
  const auto at = [&](int line, const std::string& needle, const std::string& message) {
    return has_diag(diags, line, column_of(text, line, needle), message);
  };
  EXPECT_TRUE(at(5, "text.consol", "did you mean 'text.console'")) << r.description;
  EXPECT_TRUE(at(8, "intervall", "no parameter 'intervall'")) << r.description;
  EXPECT_TRUE(at(8, "intervall", "did you mean 'interval'")) << r.description;
  EXPECT_TRUE(at(8, "fast", "start_delay")) << r.description;
  EXPECT_TRUE(at(11, "1000", "out of range")) << r.description;
  EXPECT_TRUE(at(12, "utterances", "no port 'utterances'")) << r.description;
  EXPECT_TRUE(at(14, "nobody/reads", "nobody/reads")) << r.description;
  EXPECT_TRUE(contains(lines(r.err).back(), "nothing was started")) << r.description;
}

// `beckon run` of an invalid config: exit 2, no plugin ran, nothing was written.
TEST(Run, BadConfigStartsNothing) {
  TempDir dir;
  const std::string commands = dir.write("commands.txt", "go forward\nstop\n").string();
  const std::string cfg = dir.write("bad-run.yaml",
                                    "beckon: 1\n"
                                    "name: bad-run\n"
                                    "domain: " + std::to_string(domain::kBadRun) + "\n"
                                    "instances:\n"
                                    "  - name: console\n"
                                    "    plugin: text.console\n"
                                    "    params: {file: commands.txt, interval: 0.1, start_delay: 0}\n"
                                    "  - name: keywords\n"
                                    "    plugin: intent.keywords\n"
                                    "  - name: robot\n"
                                    "    plugin: backend.diffdrive_sim\n"
                                    "    params: {no_such_param: 1}\n")
                                .string();
  // A probe on the deployment's domain: the host publishes health for every instance it starts.
  Process health(beckon_argv({"echo", "beckon/health", "--type", "beckon::msg::Health", "--domain", std::to_string(domain::kBadRun),
                              "--timeout", "4"}),
                 dir.path());
  const fs::path bus_log = dir / "bus.jsonl";
  const RunResult r = beckon({"run", cfg, "--bus-log", bus_log.string()}, dir, 30);
  ASSERT_FALSE(r.timed_out) << r.description;
  EXPECT_EQ(r.exit.code, 2) << r.description;
  EXPECT_EQ(r.out, "") << "a plugin ran: it logged\n" << r.description;
  EXPECT_TRUE(contains(r.err, cfg + ":12:")) << r.description;
  EXPECT_TRUE(contains(r.err, "no_such_param")) << r.description;
  EXPECT_TRUE(contains(lines(r.err).back(), "nothing was started")) << r.description;
  EXPECT_FALSE(fs::exists(bus_log)) << "the runtime was created: it opened the bus log";
  const auto h = health.wait(20);
  ASSERT_TRUE(h) << health.describe();
  EXPECT_EQ(h->code, 1) << "the health probe should have timed out without a sample\n" << health.describe();
  EXPECT_EQ(health.out(), "") << health.describe();
}

TEST(Run, BadArgumentsExitTwo) {
  TempDir dir;
  const RunResult no_config = beckon({"run"}, dir);
  EXPECT_EQ(no_config.exit.code, 2) << no_config.description;
  const RunResult bad_clock = beckon({"run", kDemoConfig.string(), "--clock", "sundial"}, dir);
  EXPECT_EQ(bad_clock.exit.code, 2) << bad_clock.description;
  EXPECT_TRUE(contains(bad_clock.err, "--clock")) << bad_clock.description;
  const RunResult bad_set = beckon({"run", kDemoConfig.string(), "--set", "nodot=1"}, dir);
  EXPECT_EQ(bad_set.exit.code, 2) << bad_set.description;
  EXPECT_TRUE(contains(bad_set.err, "nothing was started")) << bad_set.description;
  const RunResult unknown = beckon({"frobnicate"}, dir);
  EXPECT_EQ(unknown.exit.code, 2) << unknown.description;
}

// --- plugins / inspect -----------------------------------------------------------------------
TEST(Plugins, ListsBundledTypes) {
  TempDir dir;
  const RunResult r = beckon({"plugins"}, dir);
  ASSERT_EQ(r.exit.code, 0) << r.description;
  const auto ls = lines(r.out);
  ASSERT_FALSE(ls.empty());
  EXPECT_TRUE(contains(ls[0], "TYPE") && contains(ls[0], "KIND") && contains(ls[0], "VERSION")) << r.out;
  for (const BundledType& t : kBundled) {
    bool found = false;
    for (const std::string& l : ls)
      if (std::regex_search(l, std::regex(std::string("^") + std::regex_replace(t.name, std::regex(R"(\.)"), R"(\.)") +
                                          R"(\s+)" + t.kind + R"(\s+[0-9]+\.[0-9]+\.[0-9]+\s+/\S+\.so)")))
        found = true;
    EXPECT_TRUE(found) << t.name << " (" << t.kind << ") not listed:\n" << r.out;
  }
}

TEST(Plugins, JsonParsesAndAgreesWithTable) {
  TempDir dir;
  const RunResult r = beckon({"plugins", "--json"}, dir);
  ASSERT_EQ(r.exit.code, 0) << r.description;
  Json list;
  ASSERT_NO_THROW(list = json::parse(r.out)) << r.description;
  ASSERT_TRUE(list.is_array()) << r.out;
  std::map<std::string, std::string> kinds;
  for (const Json& o : json::to_array(list)) {
    ASSERT_TRUE(o.is_object()) << json::dump(o);
    for (const char* key : {"type", "kind", "version", "library"})
      ASSERT_TRUE(string_at(o, key)) << "missing or non-string '" << key << "' in " << json::dump(o);
    EXPECT_TRUE(fs::exists(*string_at(o, "library"))) << json::dump(o);
    EXPECT_TRUE(std::regex_match(*string_at(o, "version"), std::regex(R"([0-9]+\.[0-9]+\.[0-9]+.*)"))) << json::dump(o);
    kinds[*string_at(o, "type")] = *string_at(o, "kind");
  }
  for (const BundledType& t : kBundled) {
    ASSERT_TRUE(kinds.count(t.name)) << t.name << " missing from " << r.out;
    EXPECT_EQ(kinds[t.name], t.kind) << t.name;
  }
  // Every type in the JSON is in the table and vice versa.
  const RunResult table = beckon({"plugins"}, dir);
  EXPECT_EQ(lines(table.out).size(), list.size() + 1) << table.out << "\n" << r.out;
}

struct InspectedParam {
  std::string name, type, description, details;
};
struct InspectedTopic {
  std::string direction, port, type, default_topic, qos;
};
struct Inspected {
  std::map<std::string, std::string> header;
  std::vector<InspectedParam> params;
  std::vector<InspectedTopic> topics;
};

// Parses `beckon inspect` output into its parts; fails the test if the layout is off.
Inspected parse_inspect(const std::string& text) {
  Inspected out;
  enum { head, description, params, topics } section = head;
  const std::regex header_re(R"(^(Plugin type|Kind|Version|License|Library|ABI)\s+(.*)$)");
  const std::regex param_re(R"(^  (\S+) : (\S+)$)");
  const std::regex topic_re(R"(^  (reads|writes)\s+(\S+)\s+(\S+)$)");
  const std::regex topic_detail_re(R"(^      default topic: (\S*)\s+qos: (\S+)$)");
  const std::vector<std::string> ls = lines(text);
  for (std::size_t i = 0; i < ls.size(); ++i) {
    const std::string& l = ls[i];
    std::smatch m;
    if (l == "Parameters:") { section = params; continue; }
    if (l == "Topics:") { section = topics; continue; }
    if (l.empty() && section == head && !out.header.empty()) section = description;
    if (section == head && std::regex_match(l, m, header_re)) out.header[m[1]] = m[2];
    if (section == params && std::regex_match(l, m, param_re)) {
      InspectedParam p{m[1], m[2], i + 1 < ls.size() ? ls[i + 1] : "", i + 2 < ls.size() ? ls[i + 2] : ""};
      out.params.push_back(p);
    }
    if (section == topics && std::regex_match(l, m, topic_re)) {
      InspectedTopic t{m[1], m[2], m[3], "", ""};
      std::smatch d;
      if (i + 1 < ls.size() && std::regex_match(ls[i + 1], d, topic_detail_re)) {
        t.default_topic = d[1];
        t.qos = d[2];
      }
      out.topics.push_back(t);
    }
  }
  return out;
}

TEST(Inspect, DiffdriveShowsParametersAndTopics) {
  TempDir dir;
  const RunResult r = beckon({"inspect", "backend.diffdrive_sim"}, dir);
  ASSERT_EQ(r.exit.code, 0) << r.description;
  Inspected in = parse_inspect(r.out);
  EXPECT_EQ(in.header["Plugin type"], "backend.diffdrive_sim") << r.out;
  EXPECT_EQ(in.header["Kind"], "backend") << r.out;
  EXPECT_TRUE(std::regex_match(in.header["Version"], std::regex(R"([0-9]+\.[0-9]+\.[0-9]+.*)"))) << r.out;
  EXPECT_TRUE(fs::exists(in.header["Library"])) << r.out;

  ASSERT_GE(in.params.size(), 2u) << r.out;
  static const std::set<std::string> types = {"bool", "int", "double", "string", "path", "list", "map"};
  int with_range = 0, with_unit = 0;
  for (const InspectedParam& p : in.params) {
    EXPECT_TRUE(types.count(p.type)) << p.name << " has type '" << p.type << "'\n" << r.out;
    EXPECT_FALSE(p.description.find_first_not_of(' ') == std::string::npos) << p.name << " has no description";
    EXPECT_TRUE(contains(p.details, "default: ")) << p.name << ": " << p.details;
    if (contains(p.details, "range: [")) ++with_range;
    if (std::regex_search(p.details, std::regex(R"(unit: \S+)"))) ++with_unit;
  }
  EXPECT_GE(with_range, 1) << "a velocity or acceleration limit has a range\n" << r.out;
  EXPECT_GE(with_unit, 1) << "limits have units (m/s, ...)\n" << r.out;

  // The contract: reads intents and a ROS 2 Twist, writes ROS 2 and beckon odometry.
  const auto has_topic = [&](const std::string& dir_, const std::string& type, const std::string& topic) {
    for (const InspectedTopic& t : in.topics)
      if (t.direction == dir_ && t.type == type && t.default_topic == topic && !t.qos.empty()) return true;
    return false;
  };
  EXPECT_TRUE(has_topic("reads", "beckon::msg::Intent", "beckon/intent")) << r.out;
  EXPECT_TRUE(has_topic("reads", "geometry_msgs::msg::dds_::Twist_", "rt/cmd_vel")) << r.out;
  EXPECT_TRUE(has_topic("writes", "nav_msgs::msg::dds_::Odometry_", "rt/odom")) << r.out;
  EXPECT_TRUE(has_topic("writes", "beckon::msg::Odometry", "beckon/odom")) << r.out;
}

TEST(Inspect, ConsoleShowsDefaultsRangesUnits) {
  TempDir dir;
  const RunResult r = beckon({"inspect", "text.console"}, dir);
  ASSERT_EQ(r.exit.code, 0) << r.description;
  Inspected in = parse_inspect(r.out);
  EXPECT_EQ(in.header["Kind"], "sensor") << r.out;
  bool file = false, interval = false;
  for (const InspectedParam& p : in.params) {
    if (p.name == "file") {
      file = true;
      EXPECT_EQ(p.type, "path");
      EXPECT_TRUE(contains(p.details, "default: \"\"")) << p.details;
    }
    if (p.name == "interval") {
      interval = true;
      EXPECT_EQ(p.type, "double");
      EXPECT_TRUE(std::regex_search(p.details, std::regex(R"(range: \[[-0-9.]+, [0-9.]+\])"))) << p.details;
      EXPECT_TRUE(contains(p.details, "unit: s")) << p.details;
    }
  }
  EXPECT_TRUE(file && interval) << r.out;
  bool utterance = false, sentence = false;
  for (const InspectedTopic& t : in.topics) {
    if (t.direction == "writes" && t.type == "beckon::msg::Utterance" && t.default_topic == "beckon/utterance")
      utterance = true;
    if (t.direction == "reads" && t.type == "std_msgs::msg::dds_::String_" && t.default_topic == "rt/beckon/sentence")
      sentence = true;
  }
  EXPECT_TRUE(utterance) << r.out;
  EXPECT_TRUE(sentence) << r.out;
}

TEST(Inspect, UnknownTypeSuggestsNearest) {
  TempDir dir;
  const RunResult r = beckon({"inspect", "backend.difdrive_sim"}, dir);
  EXPECT_EQ(r.exit.code, 2) << r.description;
  EXPECT_EQ(r.out, "") << r.description;
  EXPECT_TRUE(contains(r.err, "unknown plugin type 'backend.difdrive_sim'")) << r.description;
  EXPECT_TRUE(contains(r.err, "did you mean 'backend.diffdrive_sim'")) << r.description;

  const RunResult far = beckon({"inspect", "zzzzzzzzzzzz"}, dir);
  EXPECT_EQ(far.exit.code, 2) << far.description;
  EXPECT_TRUE(contains(far.err, "unknown plugin type 'zzzzzzzzzzzz'")) << far.description;
}

// --- pub: bad input is refused before anything is published -----------------------------------
TEST(Pub, BadJsonAndUnknownFieldsExitTwo) {
  TempDir dir;
  const std::vector<std::string> common = {"--type", "beckon::msg::Intent", "--domain", std::to_string(domain::kPubErrors)};
  const auto pub = [&](const std::string& json) {
    std::vector<std::string> args = {"pub", "itest/pub_errors", json};
    args.insert(args.end(), common.begin(), common.end());
    return beckon(args, dir, 30);
  };
  const RunResult syntax = pub(R"({"action": "forward",)");
  EXPECT_EQ(syntax.exit.code, 2) << syntax.description;
  EXPECT_TRUE(contains(syntax.err, "not valid JSON")) << syntax.description;

  const RunResult unknown = pub(R"({"action": "forward", "confidnce": 0.9})");
  EXPECT_EQ(unknown.exit.code, 2) << unknown.description;
  EXPECT_TRUE(contains(unknown.err, "unknown field 'confidnce'")) << unknown.description;

  const RunResult nested = pub(R"({"header": {"stamp": {"secs": 1}}})");
  EXPECT_EQ(nested.exit.code, 2) << nested.description;
  EXPECT_TRUE(contains(nested.err, "header.stamp")) << nested.description;
  EXPECT_TRUE(contains(nested.err, "unknown field 'secs'")) << nested.description;

  const RunResult wrong_type = pub(R"({"confidence": "very"})");
  EXPECT_EQ(wrong_type.exit.code, 2) << wrong_type.description;
  EXPECT_TRUE(contains(wrong_type.err, "confidence")) << wrong_type.description;

  const RunResult bad_type = beckon({"pub", "itest/pub_errors", "{}", "--type", "beckon::msg::Intnet", "--domain", std::to_string(domain::kPubErrors)}, dir);
  EXPECT_EQ(bad_type.exit.code, 2) << bad_type.description;
  EXPECT_TRUE(contains(bad_type.err, "beckon::msg::Intnet")) << bad_type.description;

  const RunResult bad_domain = beckon({"pub", "itest/pub_errors", "{}", "--type", "beckon::msg::Intent", "--domain", "999"}, dir);
  EXPECT_EQ(bad_domain.exit.code, 2) << bad_domain.description;
}

}  // namespace
}  // namespace beckon::itest
