// What the integration tests know about the build: where beckon and the sources are, and small
// helpers over the CLI. Each test uses its own DDS domain (kDomain... below) so tests can run in
// parallel (ctest -j) without hearing each other.
#pragma once

#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "beckon/json.hpp"
#include "process.hpp"

#ifndef BECKON_EXE
#error "BECKON_EXE (the beckon binary) must be defined by the build"
#endif
#ifndef BECKON_SOURCE_DIR
#error "BECKON_SOURCE_DIR must be defined by the build"
#endif

namespace beckon::itest {

// DDS domains, one per test that touches the bus: 220..232, 174..179 and 186 here (the Scitos tests,
// tests/integration/scitos_test.cpp, use 180..184 and 232; the cloud tests 187, 188; the Charlie
// tests 210..214; tests/integration/cli_commands_test.cpp 190, 191, 195, 196), the unit tests
// 150..173, the benchmarks 42..45, the demo 0. `beckon check` and every replay-clock run are isolated (a
// discovery tag of their own process), so only real-time runs truly need their own domain.
namespace domain {
constexpr int kBadRun = 220;
constexpr int kPubErrors = 221;
constexpr int kRoundTrip = 222;  // three tests, each on its own topic
constexpr int kReplay = 223;
constexpr int kReplayOther = 224;
constexpr int kTwoProcesses = 225;
constexpr int kSigterm = 226;
constexpr int kSigint = 227;
constexpr int kRosString = 228;
constexpr int kTwist = 229;
constexpr int kScenarios = 174;  // and 175: `beckon eval scenario --jobs 2` (unit tests end at 173)
constexpr int kScenarioWrong = 176;
constexpr int kScenarioDemo = 177;
constexpr int kScenarioGenerated = 178;  // and 179
constexpr int kPlay = 186;
}  // namespace domain

inline const std::string kBeckon = BECKON_EXE;
inline const fs::path kSourceDir = BECKON_SOURCE_DIR;
inline const fs::path kDemoConfig = kSourceDir / "configs" / "demo.yaml";
inline const fs::path kDemoCommands = kSourceDir / "configs" / "demo-commands.txt";

// The bundled plugin types and their kinds (the contract of plugins/).
struct BundledType {
  const char* name;
  const char* kind;
};
inline const std::vector<BundledType> kBundled = {
    {"text.console", "sensor"}, {"intent.keywords", "recognizer"}, {"backend.diffdrive_sim", "backend"}};

// beckon with arguments, run to completion.
inline RunResult beckon(const std::vector<std::string>& args, const TempDir& dir, double timeout_s = 60,
                        SpawnOptions options = {}) {
  std::vector<std::string> argv{kBeckon};
  argv.insert(argv.end(), args.begin(), args.end());
  return run(argv, dir.path(), timeout_s, std::move(options));
}

inline std::vector<std::string> beckon_argv(const std::vector<std::string>& args) {
  std::vector<std::string> argv{kBeckon};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

// Waits until `beckon topics` on the domain sees at least one reader of the topic: discovery by
// the product's own tool, instead of a fixed sleep that is too short on a loaded machine.
inline bool wait_for_reader(const std::string& topic, int domain, const TempDir& dir, double timeout_s = 30) {
  return wait_until(
      [&] {
        const RunResult seen = beckon({"topics", "--domain", std::to_string(domain), "--wait", "0.3"}, dir);
        for (const std::string& line : lines(seen.out)) {
          std::istringstream fields(line);
          std::string name, type;
          int writers = 0, readers = 0;
          if (fields >> name >> type >> writers >> readers && name == topic && readers > 0) return true;
        }
        return false;
      },
      timeout_s);
}

// Complete lines of text that parse as JSON; a last line still being written is left out.
inline std::vector<Json> json_lines(const std::string& text) {
  std::vector<Json> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) break;
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    if (line.empty()) continue;
    try {
      out.push_back(json::parse(line));
    } catch (const JsonError&) {
    }
  }
  return out;
}

// The number at a dotted path ("pose.pose.position.x") of a JSON object, if there is one.
inline std::optional<double> number_at(const Json& j, const std::string& path) {
  const Json* cur = &j;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    cur = json::find(*cur, key);
    if (!cur) return std::nullopt;
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (!cur->is_number()) return std::nullopt;
  return json::to_double(*cur);
}

inline std::optional<std::string> string_at(const Json& j, const std::string& key) {
  if (!j.is_object()) return std::nullopt;
  const Json* v = json::find(j, key);
  if (!v || !v->is_string()) return std::nullopt;
  return json::to_string(*v);
}

// configs/demo.yaml copied into dir (with the other files of configs/, so its commands file
// resolves) with `domain:` set to `domain`, so a test runs the real demo on its own domain.
// Returns the copy's path.
std::string demo_copy(const TempDir& dir, int domain);

}  // namespace beckon::itest
