// Config validation: every kind of error with its file:line:column, substitution, includes,
// --set overrides, QoS overrides, and that all errors of a file come at once.
#include <memory>
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "beckon/host/config.hpp"
#include "beckon/host/runtime.hpp"
#include "test_util.hpp"

namespace beckon::test {
namespace {

using host::ConfigError;
using host::Deployment;
using host::Diagnostic;

class ConfigTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    registry_ = std::make_unique<host::Registry>();
    load_plugins(*registry_, {"good", "throwing"});
  }
  static void TearDownTestSuite() {
    registry_.reset();
  }

  fs::path write(const std::string& text, const std::string& name = "deploy.yaml") {
    return dir_.write(name, text);
  }
  Deployment load(const fs::path& file, const std::vector<host::ParamOverride>& overrides = {}) {
    return host::load_deployment(file, *registry_, overrides);
  }
  // The diagnostics of a config that must not load.
  std::vector<Diagnostic> errors(const fs::path& file, const std::vector<host::ParamOverride>& overrides = {}) {
    try {
      load(file, overrides);
    } catch (const ConfigError& e) {
      EXPECT_FALSE(e.diagnostics().empty());
      return e.diagnostics();
    }
    ADD_FAILURE() << file << " loaded, but it should have been rejected";
    return {};
  }
  // The config must fail with exactly one error, at file:line:column, whose message contains
  // every one of `parts`.
  void expect_one_error(const fs::path& file, int line, int column, std::initializer_list<std::string> parts,
                        const std::vector<host::ParamOverride>& overrides = {}) {
    const auto diags = errors(file, overrides);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    expect_error(diags[0], file.string(), line, column, parts);
  }
  static void expect_error(const Diagnostic& d, const std::string& file, int line, int column,
                           std::initializer_list<std::string> parts) {
    EXPECT_EQ(d.file, file);
    EXPECT_EQ(d.line, line) << d.str();
    EXPECT_EQ(d.column, column) << d.str();
    for (const std::string& p : parts) EXPECT_NE(d.message.find(p), std::string::npos) << "'" << p << "' not in: " << d.str();
  }
  static std::string dump(const std::vector<Diagnostic>& diags) {
    std::string out;
    for (const auto& d : diags) out += d.str() + "\n";
    return out;
  }

  TempDir dir_;
  static std::unique_ptr<host::Registry> registry_;  // one plugin scan for the whole suite
};
std::unique_ptr<host::Registry> ConfigTest::registry_;

// A one-instance config of test.good with the given extra lines under `params:` (6 spaces in).
std::string good_with_params(const std::string& param_lines) {
  return "beckon: 1\n"            // 1
         "instances:\n"           // 2
         "  - name: a\n"          // 3
         "    plugin: test.good\n"  // 4
         "    params:\n"          // 5
         "      label: x\n"       // 6
         + param_lines;           // 7...
}

TEST_F(ConfigTest, ValidConfigResolvesEverything) {
  const auto file = write(
      "beckon: 1\n"
      "name: demo\n"
      "domain: 42\n"
      "clock: replay\n"
      "linger: 2.5\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params:\n"
      "      label: hi\n"
      "      enabled: false\n"
      "      count: 10\n"
      "      gain: 1\n"            // an integer for a double parameter becomes a double
      "      mode: slow\n"
      "      data_file: sub/file.txt\n"
      "      tags: [b, c]\n"
      "      options: {speed: 3, name: n}\n"
      "    remap: {command: my/commands}\n");
  const Deployment d = load(file);
  EXPECT_EQ(d.name, "demo");
  EXPECT_EQ(d.domain, 42);
  EXPECT_EQ(d.clock, host::ClockMode::replay);
  EXPECT_DOUBLE_EQ(d.linger_s, 2.5);
  ASSERT_EQ(d.instances.size(), 1u);
  const auto& inst = d.instances[0];
  EXPECT_EQ(inst.name, "a");
  EXPECT_EQ(inst.plugin, "test.good");
  ASSERT_NE(inst.type.desc, nullptr);
  EXPECT_STREQ(inst.type.desc->name, "test.good");
  EXPECT_EQ(inst.where.line, 7);
  EXPECT_EQ(inst.params.at("label"), Json("hi"));
  EXPECT_EQ(inst.params.at("enabled"), Json(false));
  EXPECT_EQ(inst.params.at("count"), Json(10));
  EXPECT_TRUE(inst.params.at("gain").is_number_float());
  EXPECT_EQ(inst.params.at("gain"), Json(1.0));
  EXPECT_EQ(inst.params.at("mode"), Json("slow"));
  // Path parameters resolve against the directory of the file that set them.
  EXPECT_EQ(inst.params.at("data_file"), Json((dir_.path() / "sub/file.txt").lexically_normal().string()));
  EXPECT_EQ(json::dump(inst.params.at("tags")), R"(["b","c"])");
  EXPECT_EQ(json::dump(inst.params.at("options")), R"({"speed":3,"name":"n"})");
  EXPECT_EQ(inst.params.at("tick_ms"), Json(0));  // default applied
  ASSERT_EQ(inst.ports.size(), 2u);
  EXPECT_EQ(inst.ports[0].port, "command");
  EXPECT_EQ(inst.ports[0].topic, "my/commands");
  EXPECT_EQ(inst.ports[0].type_name, "beckon::msg::Intent");
  EXPECT_EQ(inst.ports[0].direction, BECKON_READS);
  EXPECT_EQ(inst.ports[0].qos_class, BECKON_QOS_COMMAND);
  EXPECT_EQ(inst.ports[1].port, "out");
  EXPECT_EQ(inst.ports[1].topic, "test/out");  // not remapped: the default
  EXPECT_EQ(inst.ports[1].direction, BECKON_WRITES);
}

TEST_F(ConfigTest, DefaultsWhenOmitted) {
  const Deployment d = load(write(good_with_params("")));
  EXPECT_EQ(d.name, "deploy");  // the file's stem
  EXPECT_EQ(d.domain, 0);
  EXPECT_EQ(d.clock, host::ClockMode::realtime);
  const auto& p = d.instances.at(0).params;
  EXPECT_EQ(p.at("enabled"), Json(true));
  EXPECT_EQ(p.at("count"), Json(3));
  EXPECT_EQ(p.at("gain"), Json(0.5));
  EXPECT_EQ(p.at("mode"), Json("fast"));
  EXPECT_EQ(json::dump(p.at("tags")), R"(["a"])");
  EXPECT_EQ(json::dump(p.at("options")), "{}");
}

TEST_F(ConfigTest, DiagnosticFormat) {
  const Diagnostic d{"x.yaml", 3, 7, "bad thing"};
  EXPECT_EQ(d.str(), "x.yaml:3:7: error: bad thing");
  const Diagnostic nowhere{"--set a.b=c", 0, 0, "bad"};
  EXPECT_EQ(nowhere.str(), "--set a.b=c: error: bad");
}

TEST_F(ConfigTest, UnknownTopLevelKeyWithSuggestion) {
  const auto file = write("beckon: 1\ninstancs: []\n");
  expect_one_error(file, 2, 1, {"unknown key 'instancs'", "did you mean 'instances'"});
}

TEST_F(ConfigTest, DispatchModes) {
  const auto good = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {label: x}\n"
      "    dispatch: inline\n"
      "  - name: b\n"
      "    plugin: test.good\n"
      "    params: {label: y}\n");
  const Deployment d = load(good);
  ASSERT_EQ(d.instances.size(), 2u);
  EXPECT_TRUE(d.instances[0].inline_dispatch);
  EXPECT_FALSE(d.instances[1].inline_dispatch);
  const auto bad = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {label: x}\n"
      "    dispatch: eager\n",
      "bad.yaml");
  expect_one_error(bad, 6, 15, {"dispatch must be 'executor' or 'inline'", "eager"});
}

TEST_F(ConfigTest, UnknownInstanceKey) {
  const auto file = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    parms: {label: x}\n");
  const auto diags = errors(file);
  // The misspelt key, and then (since no params were given) the missing required one.
  ASSERT_GE(diags.size(), 1u);
  expect_error(diags[0], file.string(), 5, 5, {"unknown key 'parms'", "did you mean 'params'"});
}

TEST_F(ConfigTest, MissingFormatVersion) {
  expect_one_error(write("name: x\n"), 1, 1, {"missing format version", "beckon: 1"});
}

TEST_F(ConfigTest, UnsupportedFormatVersion) {
  expect_one_error(write("beckon: 2\n"), 1, 9, {"unsupported config format version '2'"});
}

TEST_F(ConfigTest, BadClock) {
  expect_one_error(write("beckon: 1\nclock: wallclock\n"), 2, 8, {"clock must be 'realtime' or 'replay'", "'wallclock'"});
}

TEST_F(ConfigTest, BadDomainAndLinger) {
  const auto file = write("beckon: 1\ndomain: 300\nlinger: -1\n");
  const auto diags = errors(file);
  ASSERT_EQ(diags.size(), 2u) << dump(diags);
  expect_error(diags[0], file.string(), 2, 9, {"domain must be an integer from 0 to 232"});
  expect_error(diags[1], file.string(), 3, 9, {"linger"});
}

TEST_F(ConfigTest, UnknownPluginTypeSuggestsNearest) {
  const auto file = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.godo\n");
  expect_one_error(file, 4, 13, {"unknown plugin type 'test.godo'", "did you mean 'test.good'"});
}

TEST_F(ConfigTest, UnknownParameterWithSuggestion) {
  const auto file = write(good_with_params("      gian: 0.3\n"));
  // At the key, not the value.
  expect_one_error(file, 7, 7, {"plugin 'test.good' has no parameter 'gian'", "did you mean 'gain'"});
}

TEST_F(ConfigTest, MistypedParameter) {
  expect_one_error(write(good_with_params("      count: many\n")), 7, 14,
                   {"parameter 'count'", "expected int", "string 'many'"});
  expect_one_error(write(good_with_params("      enabled: 1\n")), 7, 16, {"parameter 'enabled'", "expected bool"});
  expect_one_error(write(good_with_params("      count: 2.5\n")), 7, 14, {"parameter 'count'", "expected int"});
  expect_one_error(write(good_with_params("      gain: fast\n")), 7, 13, {"parameter 'gain'", "expected double"});
  expect_one_error(write(good_with_params("      mode: [fast]\n")), 7, 13, {"parameter 'mode'", "must be a string", "not a list"});
  expect_one_error(write(good_with_params("      tags: a\n")), 7, 13, {"parameter 'tags'", "expected list"});
  expect_one_error(write(good_with_params("      options: [1, 2]\n")), 7, 16, {"parameter 'options'", "expected map"});
  // A quoted number is a string.
  expect_one_error(write(good_with_params("      count: \"5\"\n")), 7, 14, {"parameter 'count'", "expected int", "string '5'"});
}

TEST_F(ConfigTest, OutOfRange) {
  expect_one_error(write(good_with_params("      gain: 1.5\n")), 7, 13,
                   {"parameter 'gain'", "1.5", "out of range [0, 1]", "m/s"});
  expect_one_error(write(good_with_params("      count: -1\n")), 7, 14, {"parameter 'count'", "-1", "out of range [0, 10]"});
  expect_one_error(write(good_with_params("      count: 11\n")), 7, 14, {"parameter 'count'", "11", "out of range"});
  expect_one_error(write(good_with_params("      gain: .nan\n")), 7, 13, {"parameter 'gain'"});
  expect_one_error(write(good_with_params("      gain: nan\n")), 7, 13, {"parameter 'gain'", "finite"});
  // The bounds themselves are allowed.
  EXPECT_NO_THROW(load(write(good_with_params("      gain: 1.0\n      count: 0\n"))));
}

TEST_F(ConfigTest, NotInAllowedValues) {
  expect_one_error(write(good_with_params("      mode: medium\n")), 7, 13,
                   {"parameter 'mode'", "'medium' is not one of: fast, slow"});
  expect_one_error(write(good_with_params("      tags: [a, z]\n")), 7, 13, {"parameter 'tags'", "'z' is not one of: a, b, c"});
}

TEST_F(ConfigTest, MissingRequiredParameter) {
  // With a params mapping the error points at it...
  const auto with_params = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params:\n"
      "      count: 2\n");
  expect_one_error(with_params, 6, 7, {"instance 'a' must set required parameter 'label'", "string"});
  // ...without one, at the instance's name.
  const auto without = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n");
  expect_one_error(without, 3, 11, {"must set required parameter 'label'"});
}

TEST_F(ConfigTest, DuplicateInstanceNames) {
  const auto file = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {label: x}\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {label: y}\n");
  expect_one_error(file, 6, 11, {"duplicate instance name 'a'", "first defined at " + file.string() + ":3"});
}

TEST_F(ConfigTest, BadInstanceName) {
  const auto file = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: 9lives\n"
      "    plugin: test.good\n"
      "    params: {label: x}\n");
  expect_one_error(file, 3, 11, {"instance name '9lives' must start with a letter"});
}

TEST_F(ConfigTest, UnknownRemapPort) {
  const auto file = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {label: x}\n"
      "    remap: {comand: x/y}\n");
  expect_one_error(file, 6, 13, {"plugin 'test.good' has no port 'comand'", "did you mean 'command'"});
}

TEST_F(ConfigTest, InvalidTopicName) {
  const auto file = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {label: x}\n"
      "    remap: {command: /cmd}\n");
  expect_one_error(file, 6, 22, {"'/cmd' is not a valid DDS topic name"});
}

TEST_F(ConfigTest, RemapJoiningDifferentTypes) {
  const auto file = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {label: x}\n"
      "    remap: {out: shared}\n"
      "  - name: b\n"
      "    plugin: test.good\n"
      "    params: {label: y}\n"
      "    remap: {command: shared}\n");
  expect_one_error(file, 10, 22,
                   {"topic 'shared' has two types", "a.out writes std_msgs::msg::dds_::String_",
                    "b.command reads beckon::msg::Intent"});
}

TEST_F(ConfigTest, RemapJoiningSameTypesIsFine) {
  const auto file = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {label: x}\n"
      "    remap: {out: chain}\n"
      "  - name: b\n"
      "    plugin: test.throwing\n"
      "    remap: {command: test/command}\n");  // Intent reader next to a's Intent reader
  EXPECT_NO_THROW(load(file));
}

TEST_F(ConfigTest, UnsetEnvironmentVariableWithoutDefault) {
  ::unsetenv("BECKON_UNIT_UNSET_VAR");
  const auto file = write(good_with_params("      mode: ${BECKON_UNIT_UNSET_VAR}\n"));
  expect_one_error(file, 7, 13, {"environment variable 'BECKON_UNIT_UNSET_VAR' is not set"});
}

TEST_F(ConfigTest, EnvironmentSubstitution) {
  ::unsetenv("BECKON_UNIT_UNSET_VAR");
  ::setenv("BECKON_UNIT_SET_VAR", "hello", 1);
  ::setenv("BECKON_UNIT_COUNT", "4", 1);
  const auto file = write(
      "beckon: 1\n"
      "name: ${BECKON_UNIT_UNSET_VAR:-fallback-name}\n"
      "domain: ${BECKON_UNIT_UNSET_VAR:-17}\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params:\n"
      "      label: pre-${BECKON_UNIT_SET_VAR}-post\n"
      "      mode: ${BECKON_UNIT_UNSET_VAR:-slow}\n"
      "      count: ${BECKON_UNIT_COUNT}\n"          // typed after substitution: an int
      "      gain: ${BECKON_UNIT_UNSET_VAR:-0.25}\n"
      "    remap:\n"
      "      command: ${BECKON_UNIT_UNSET_VAR:-env/cmd}\n");
  const Deployment d = load(file);
  EXPECT_EQ(d.name, "fallback-name");
  EXPECT_EQ(d.domain, 17);
  const auto& p = d.instances.at(0).params;
  EXPECT_EQ(p.at("label"), Json("pre-hello-post"));
  EXPECT_EQ(p.at("mode"), Json("slow"));
  EXPECT_EQ(p.at("count"), Json(4));
  EXPECT_EQ(p.at("gain"), Json(0.25));
  EXPECT_EQ(d.instances.at(0).ports.at(0).topic, "env/cmd");
  // A substituted value is validated like a literal one.
  ::setenv("BECKON_UNIT_COUNT", "40", 1);
  const auto diags = errors(file);
  ASSERT_EQ(diags.size(), 1u) << dump(diags);
  expect_error(diags[0], file.string(), 10, 14, {"parameter 'count'", "out of range"});
  ::unsetenv("BECKON_UNIT_SET_VAR");
  ::unsetenv("BECKON_UNIT_COUNT");
}

TEST_F(ConfigTest, IncludesComeFirstAndResolvePathsInTheirOwnDirectory) {
  dir_.write("common/shared.yaml",
             "instances:\n"
             "  - name: shared\n"
             "    plugin: test.good\n"
             "    params: {label: from-include, data_file: local.txt}\n"
             "qos:\n"
             "  test/out: {depth: 7}\n");
  const auto file = write(
      "beckon: 1\n"
      "include: [common/shared.yaml]\n"
      "instances:\n"
      "  - name: main\n"
      "    plugin: test.good\n"
      "    params: {label: from-main}\n");
  const Deployment d = load(file);
  ASSERT_EQ(d.instances.size(), 2u);
  EXPECT_EQ(d.instances[0].name, "shared");
  EXPECT_EQ(d.instances[0].where.file, (dir_.path() / "common/shared.yaml").string());
  EXPECT_EQ(d.instances[0].params.at("label"), Json("from-include"));
  EXPECT_EQ(d.instances[0].params.at("data_file"),
            Json((dir_.path() / "common/local.txt").lexically_normal().string()));
  EXPECT_EQ(d.instances[1].name, "main");
  ASSERT_TRUE(d.qos.count("test/out"));
  EXPECT_EQ(d.qos.at("test/out").depth, 7);
}

TEST_F(ConfigTest, IncludeErrorsNameTheIncludedFile) {
  const auto inc = dir_.write("inc.yaml",
                              "name: not-here\n"
                              "instances:\n"
                              "  - name: x\n"
                              "    plugin: test.good\n"
                              "    params: {label: x, count: 99}\n");
  const auto file = write("beckon: 1\ninclude: inc.yaml\n");
  const auto diags = errors(file);
  ASSERT_EQ(diags.size(), 2u) << dump(diags);
  expect_error(diags[0], inc.string(), 1, 7, {"'name' belongs in the main config"});
  expect_error(diags[1], inc.string(), 5, 31, {"parameter 'count'", "out of range"});
}

TEST_F(ConfigTest, MissingIncludedFile) {
  const auto file = write("beckon: 1\ninclude: [nope.yaml]\n");
  expect_one_error(file, 2, 11, {"cannot read included file", "nope.yaml"});
}

TEST_F(ConfigTest, IncludeCycle) {
  const auto a = dir_.write("a.yaml", "beckon: 1\ninclude: [b.yaml]\n");
  const auto b = dir_.write("b.yaml", "include: [a.yaml]\n");
  const auto diags = errors(a);
  ASSERT_EQ(diags.size(), 1u) << dump(diags);
  expect_error(diags[0], b.string(), 1, 11, {"include cycle", "a.yaml"});

  const auto self = dir_.write("self.yaml", "beckon: 1\ninclude: self.yaml\n");
  const auto self_diags = errors(self);
  ASSERT_EQ(self_diags.size(), 1u) << dump(self_diags);
  expect_error(self_diags[0], self.string(), 2, 10, {"include cycle"});
}

TEST_F(ConfigTest, DiamondIncludeIsNotACycle) {
  // main includes x and y, and both include base: base is read twice, but that is no cycle.
  dir_.write("base.yaml", "qos: {}\n");
  dir_.write("x.yaml", "include: [base.yaml]\n");
  dir_.write("y.yaml", "include: [base.yaml]\n");
  const auto file = write("beckon: 1\ninclude: [x.yaml, y.yaml]\n");
  EXPECT_NO_THROW(load(file));
}

TEST_F(ConfigTest, ParseOverride) {
  const auto o = host::parse_override("a.count=5");
  EXPECT_EQ(o.instance, "a");
  EXPECT_EQ(o.param, "count");
  EXPECT_EQ(o.value_yaml, "5");
  EXPECT_EQ(o.origin, "a.count=5");
  // Only the first '=' splits; the value may contain more, and dots.
  const auto eq = host::parse_override("a.label=x=1.5");
  EXPECT_EQ(eq.param, "label");
  EXPECT_EQ(eq.value_yaml, "x=1.5");
  const auto empty = host::parse_override("a.label=");
  EXPECT_EQ(empty.value_yaml, "");
  for (const char* bad : {"acount=5", "a.count", ".count=5", "a.=5", "=5", "a=b.c"}) {
    try {
      host::parse_override(bad);
      ADD_FAILURE() << "'" << bad << "' was accepted";
    } catch (const ConfigError& e) {
      ASSERT_EQ(e.diagnostics().size(), 1u);
      EXPECT_NE(e.diagnostics()[0].message.find("instance.param=value"), std::string::npos);
      EXPECT_NE(e.diagnostics()[0].file.find(bad), std::string::npos);
    }
  }
}

TEST_F(ConfigTest, SetOverridesAreAppliedAndValidated) {
  const auto file = write(
      "beckon: 1\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {count: 1}\n");  // label (required) comes from --set only
  const Deployment d = load(file, {host::parse_override("a.count=9"), host::parse_override("a.label=from set"),
                                   host::parse_override("a.tags=[b, c]"), host::parse_override("a.gain=0.75")});
  const auto& p = d.instances.at(0).params;
  EXPECT_EQ(p.at("count"), Json(9));
  EXPECT_EQ(p.at("label"), Json("from set"));
  EXPECT_EQ(json::dump(p.at("tags")), R"(["b","c"])");
  EXPECT_EQ(p.at("gain"), Json(0.75));

  // An override is checked like a value in the file; its "file" is the argument.
  const auto out_of_range = errors(file, {host::parse_override("a.label=x"), host::parse_override("a.count=99")});
  ASSERT_EQ(out_of_range.size(), 1u) << dump(out_of_range);
  EXPECT_EQ(out_of_range[0].file, "--set a.count=99");
  EXPECT_EQ(out_of_range[0].line, 0);
  EXPECT_NE(out_of_range[0].message.find("out of range"), std::string::npos);

  const auto unknown_instance = errors(file, {host::parse_override("a.label=x"), host::parse_override("b.count=1")});
  ASSERT_EQ(unknown_instance.size(), 1u) << dump(unknown_instance);
  EXPECT_NE(unknown_instance[0].message.find("no instance named 'b'"), std::string::npos);
  EXPECT_NE(unknown_instance[0].message.find("did you mean 'a'"), std::string::npos);

  const auto unknown_param = errors(file, {host::parse_override("a.label=x"), host::parse_override("a.cont=1")});
  ASSERT_EQ(unknown_param.size(), 1u) << dump(unknown_param);
  EXPECT_EQ(unknown_param[0].file, "--set a.cont=1");
  EXPECT_NE(unknown_param[0].message.find("has no parameter 'cont'; did you mean 'count'"), std::string::npos);

  const auto bad_yaml = errors(file, {host::parse_override("a.label=x"), host::parse_override("a.tags=[b, c")});
  ASSERT_EQ(bad_yaml.size(), 1u) << dump(bad_yaml);
  EXPECT_NE(bad_yaml[0].message.find("not valid YAML"), std::string::npos);
}

TEST_F(ConfigTest, QosOverrides) {
  const auto file = write(
      "beckon: 1\n"
      "qos:\n"
      "  test/out: {reliability: best_effort, durability: transient_local, depth: 3, lifespan_ms: 250}\n"
      "  test/command: {reliability: reliable}\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {label: x}\n");
  const Deployment d = load(file);
  ASSERT_EQ(d.qos.size(), 2u);
  const host::QosOverride& out = d.qos.at("test/out");
  EXPECT_EQ(out.reliable, false);
  EXPECT_EQ(out.transient_local, true);
  EXPECT_EQ(out.depth, 3);
  EXPECT_EQ(out.lifespan_ms, 250.0);
  const host::QosOverride& cmd = d.qos.at("test/command");
  EXPECT_EQ(cmd.reliable, true);
  EXPECT_FALSE(cmd.transient_local.has_value());
  EXPECT_FALSE(cmd.depth.has_value());
  EXPECT_FALSE(cmd.lifespan_ms.has_value());

  // The override reaches the DDS QoS the runtime makes for the topic.
  const host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND, &out);
  dds_reliability_kind_t rel{};
  dds_duration_t blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(q.get(), &rel, &blocking));
  EXPECT_EQ(rel, DDS_RELIABILITY_BEST_EFFORT);
  dds_durability_kind_t dur{};
  ASSERT_TRUE(dds_qget_durability(q.get(), &dur));
  EXPECT_EQ(dur, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_history_kind_t hist{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(q.get(), &hist, &depth));
  EXPECT_EQ(hist, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 3);
  dds_duration_t lifespan = 0;
  ASSERT_TRUE(dds_qget_lifespan(q.get(), &lifespan));
  EXPECT_EQ(lifespan, DDS_MSECS(250));
}

TEST_F(ConfigTest, QosClassDefaults) {
  const auto expect = [](beckon_qos_class c, dds_reliability_kind_t rel, dds_durability_kind_t dur, int32_t depth,
                         std::optional<dds_duration_t> lifespan) {
    SCOPED_TRACE(static_cast<int>(c));
    const host::QosPtr q = host::make_qos(c);
    dds_reliability_kind_t r{};
    dds_duration_t blocking = 0;
    ASSERT_TRUE(dds_qget_reliability(q.get(), &r, &blocking));
    EXPECT_EQ(r, rel);
    dds_durability_kind_t d{};
    ASSERT_TRUE(dds_qget_durability(q.get(), &d));
    EXPECT_EQ(d, dur);
    dds_history_kind_t h{};
    int32_t n = 0;
    ASSERT_TRUE(dds_qget_history(q.get(), &h, &n));
    EXPECT_EQ(h, DDS_HISTORY_KEEP_LAST);
    EXPECT_EQ(n, depth);
    dds_duration_t l = 0;
    const bool has_lifespan = dds_qget_lifespan(q.get(), &l);
    EXPECT_EQ(has_lifespan, lifespan.has_value());
    if (lifespan && has_lifespan) {
      EXPECT_EQ(l, *lifespan);
    }
  };
  expect(BECKON_QOS_COMMAND, DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_VOLATILE, 10, DDS_SECS(1));
  expect(BECKON_QOS_SENSOR, DDS_RELIABILITY_BEST_EFFORT, DDS_DURABILITY_VOLATILE, 5, std::nullopt);
  expect(BECKON_QOS_STATE, DDS_RELIABILITY_RELIABLE, DDS_DURABILITY_TRANSIENT_LOCAL, 1, std::nullopt);
}

TEST_F(ConfigTest, QosOverrideErrors) {
  const auto file = write(
      "beckon: 1\n"
      "qos:\n"
      "  test/command: {relyability: reliable}\n"
      "  nowhere/topic: {depth: 1}\n"
      "  test/out: {reliability: sometimes, depth: 0, durability: forever, lifespan_ms: -5}\n"
      "instances:\n"
      "  - name: a\n"
      "    plugin: test.good\n"
      "    params: {label: x}\n");
  const auto diags = errors(file);
  ASSERT_EQ(diags.size(), 6u) << dump(diags);
  expect_error(diags[0], file.string(), 3, 18, {"unknown key 'relyability' in qos settings", "did you mean 'reliability'"});
  expect_error(diags[1], file.string(), 4, 3, {"qos for topic 'nowhere/topic', which no instance reads or writes"});
  expect_error(diags[2], file.string(), 5, 27, {"reliability must be 'reliable' or 'best_effort'"});
  expect_error(diags[3], file.string(), 5, 60, {"durability must be 'volatile' or 'transient_local'"});
  expect_error(diags[4], file.string(), 5, 45, {"depth must be an integer from 1 to 100000"});
  expect_error(diags[5], file.string(), 5, 82, {"lifespan_ms must be a number >= 0"});
}

TEST_F(ConfigTest, AllErrorsOfAFileAtOnce) {
  ::unsetenv("BECKON_UNIT_UNSET_VAR");
  const auto file = write(
      "beckon: 1\n"                                   // 1
      "clock: sometimes\n"                            // 2  bad clock
      "colour: blue\n"                                // 3  unknown key
      "instances:\n"                                  // 4
      "  - name: a\n"                                 // 5
      "    plugin: test.good\n"                       // 6
      "    params:\n"                                 // 7
      "      label: x\n"                              // 8
      "      gian: 1\n"                               // 9  unknown parameter
      "      count: 100\n"                            // 10 out of range
      "      mode: ${BECKON_UNIT_UNSET_VAR}\n"        // 11 unset variable
      "    remap: {outt: x}\n"                        // 12 unknown port
      "  - name: a\n"                                 // 13 duplicate name, and
      "    plugin: test.good\n"                       // 14
      "    params: {}\n"                              // 15 missing required
      "  - name: c\n"                                 // 16
      "    plugin: nope.nothing\n");                  // 17 unknown plugin
  const auto diags = errors(file);
  ASSERT_EQ(diags.size(), 9u) << dump(diags);
  std::vector<int> lines;
  for (const Diagnostic& d : diags) {
    EXPECT_EQ(d.file, file.string());
    EXPECT_GT(d.column, 0) << d.str();
    lines.push_back(d.line);
  }
  std::sort(lines.begin(), lines.end());
  EXPECT_EQ(lines, (std::vector<int>{2, 3, 9, 10, 11, 12, 13, 15, 17}));
  // what() has every one, one per line.
  try {
    load(file);
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(static_cast<std::size_t>(std::count(what.begin(), what.end(), '\n')), diags.size());
    for (const Diagnostic& d : diags) EXPECT_NE(what.find(d.str()), std::string::npos);
  }
}

TEST_F(ConfigTest, NotYamlAtAll) {
  const auto file = write("beckon: 1\ninstances: [\n");
  const auto diags = errors(file);
  ASSERT_EQ(diags.size(), 1u) << dump(diags);
  EXPECT_EQ(diags[0].file, file.string());
  EXPECT_GT(diags[0].line, 0);
  EXPECT_NE(diags[0].message.find("YAML"), std::string::npos);

  const auto missing = dir_.path() / "missing.yaml";
  const auto missing_diags = errors(missing);
  ASSERT_EQ(missing_diags.size(), 1u);
  EXPECT_NE(missing_diags[0].message.find("cannot read config file"), std::string::npos);
}

TEST_F(ConfigTest, CheckParamValueDirectly) {
  // The schema check the conformance kit also uses, on test.good's own descriptor.
  const host::PluginType* t = registry_->find("test.good");
  ASSERT_NE(t, nullptr);
  std::map<std::string, const beckon_param_desc*> by_name;
  for (std::uint32_t i = 0; i < t->desc->n_params; ++i) by_name[t->desc->params[i].name] = &t->desc->params[i];
  EXPECT_EQ(host::check_param_value(*by_name.at("gain"), Json(0.5)), "");
  EXPECT_EQ(host::check_param_value(*by_name.at("gain"), Json(1)), "");  // integers are numbers
  EXPECT_NE(host::check_param_value(*by_name.at("gain"), Json(std::nan(""))), "");
  EXPECT_NE(host::check_param_value(*by_name.at("gain"), Json(INFINITY)), "");
  EXPECT_NE(host::check_param_value(*by_name.at("count"), Json(1.0)), "");
  EXPECT_EQ(host::check_param_value(*by_name.at("count"), Json(10)), "");
  EXPECT_NE(host::check_param_value(*by_name.at("tags"), Json(Json::array_t{Json(1)})), "");
  EXPECT_EQ(host::check_param_value(*by_name.at("options"), Json::object()), "");
  EXPECT_NE(host::check_param_value(*by_name.at("enabled"), Json("true")), "");
}

}  // namespace
}  // namespace beckon::test
