// Seed 004's Charlie deployment end to end through `beckon eval scenario`: configs/charlie-sim.yaml
// (cloud.synthetic -> gesture.handpose -> fusion.handsequence -> backend.charlie -> WebSocket ->
// backend.charlie_sim) runs Experiment 4 and must send exactly its fifteen commands; locked, a
// minute of hand movement that is no command must send nothing. And a user's own captures:
// `beckon record` of a Kinect's clouds and skeletons, `beckon handpose import`, `train`.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <csignal>
#include <string>
#include <vector>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

constexpr int kDomainHandposeRecord = 214;  // see support/beckon_env.hpp for the others

const fs::path kScenarios = kSourceDir / "configs" / "scenarios";

// A TCP port nobody listens on now: the simulator's, which the backend must know in advance.
int free_tcp_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t n = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) {
    if (fd >= 0) ::close(fd);
    return 18765;
  }
  const int port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

// `beckon eval scenario FILE --json` with the robot on a port of its own.
RunResult eval_scenario(const fs::path& scenario, const TempDir& dir,
                        const std::vector<std::string>& more = {}) {
  const std::string port = std::to_string(free_tcp_port());
  std::vector<std::string> args = {"eval",
                                   "scenario",
                                   scenario.string(),
                                   "--json",
                                   "--set",
                                   "robot.url=ws://127.0.0.1:" + port + "/",
                                   "--set",
                                   "charlie.port=" + port};
  args.insert(args.end(), more.begin(), more.end());
  return beckon(args, dir, 600);
}

std::vector<std::string> actions_of(const Json& report) {
  std::vector<std::string> out;
  // Each is described as "action slot=value (confidence, modalities)".
  for (const Json& c : report.at("cases").at(0).at("commands")) {
    const std::string text = json::to_string(c);
    out.push_back(text.substr(0, text.find(' ')));
  }
  return out;
}

TEST(CharlieScenario, Experiment4SendsExactlyItsCommandsAndDrawsThePath) {
  TempDir dir;
  const fs::path plots = dir.path() / "plots";
  const RunResult r =
      eval_scenario(kScenarios / "charlie-experiment4.yaml", dir, {"--plot", plots.string()});
  ASSERT_FALSE(r.timed_out) << r.description;
  const Json report = json::parse(r.out);
  EXPECT_EQ(r.exit.code, 0) << r.out << r.err;
  EXPECT_EQ(number_at(report, "correct"), std::optional<double>(1)) << r.out;
  EXPECT_EQ(actions_of(report),
            (std::vector<std::string>{"stop", "forward", "forward_left", "forward", "forward_right",
                                      "stop", "tilt", "tilt", "tilt", "tilt", "tilt", "stop",
                                      "turn_left", "stop", "stop"}));
  const fs::path png = plots / "charlie-experiment4" / "experiment4.png";
  ASSERT_TRUE(fs::exists(png)) << "no path picture";
  EXPECT_GT(fs::file_size(png), 1000u);
}

// Locked (OFF, as the robot starts), a minute of hand movement that is no command sends nothing:
// only the three-pose unlock opens the machine. (Unlocked, such movement does send false commands:
// docs/results.md has the ten-minute figures of configs/scenarios/charlie-idle.yaml.)
TEST(CharlieScenario, AMinuteOfHandMovementThatIsNoCommandSendsNothingWhileLocked) {
  TempDir dir;
  const fs::path script = dir.write("idle.yaml", "steps:\n  - {idle: 60}\n");
  const fs::path scenario = dir.write(
      "idle-scenario.yaml",
      "beckon-scenario: 1\ndeployment: " + (kSourceDir / "configs" / "charlie-sim.yaml").string() +
          "\ninputs: none\ntopics: {odometry: charlie/odom}\ncases:\n"
          "  - name: one-minute-locked\n    set: [camera.script=" +
          script.string() + ", camera.seed=3]\n    expect: []\n");
  const RunResult r = eval_scenario(scenario, dir);
  ASSERT_FALSE(r.timed_out) << r.description;
  const Json report = json::parse(r.out);
  EXPECT_EQ(actions_of(report), std::vector<std::string>{}) << r.out;
  EXPECT_EQ(r.exit.code, 0) << r.err;
}

// A bad scenario is named at its line: events where the deployment makes its own input.
TEST(CharlieScenario, EventsWithInputsNoneAreRefusedAtTheirLine) {
  TempDir dir;
  const fs::path scenario = dir.write(
      "bad.yaml",
      "beckon-scenario: 1\ndeployment: " + (kSourceDir / "configs" / "charlie-sim.yaml").string() +
          "\ninputs: none\ncases:\n  - name: x\n    events: [{at: 1, say: go}]\n    expect: []\n");
  const RunResult r = beckon({"eval", "scenario", scenario.string()}, dir, 60);
  EXPECT_EQ(r.exit.code, 2);
  EXPECT_NE(r.err.find("bad.yaml:6:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no 'events'"), std::string::npos) << r.err;
}

// A user with a Kinect: record the clouds and skeletons while showing a pose, import them with
// its label, train a database on them. cloud.synthetic stands in for the Kinect.
TEST(CharlieScenario, RecordedCloudsBecomeADatasetAndADatabase) {
  TempDir dir;
  const fs::path script =
      dir.write("five.yaml", "steps:\n  - {hand: right, pose: five, frames: 400}\n");
  const std::string domain = std::to_string(kDomainHandposeRecord);
  const fs::path config =
      dir.write("kinect.yaml",
                "beckon: 1\ndomain: " + domain +
                    "\nclock: realtime\nqos:\n  sensors/cloud: {reliability: reliable, depth: 20}\n"
                    "instances:\n  - name: camera\n    plugin: cloud.synthetic\n    params: {rate: "
                    "4, script: '" +
                    script.string() + "'}\n");
  const fs::path recording = dir.path() / "five.jsonl";
  Process record(
      beckon_argv({"record", "sensors/cloud", "humans/bodies/skeleton", "-o", recording.string(),
                   "--count", "12", "--wait", "30", "--domain", domain}),
      dir.path());
  Process run(beckon_argv({"run", config.string(), "--duration", "90"}), dir.path());
  const auto recorded = record.wait(120);
  run.send_signal(SIGINT);
  run.wait(30);
  ASSERT_TRUE(recorded) << record.describe() << run.describe();
  ASSERT_EQ(recorded->code, 0) << record.describe() << run.describe();

  const fs::path data = dir.path() / "my-hands";
  const RunResult imported = beckon({"handpose", "import", recording.string(), "-o", data.string(),
                                     "--label", "five", "--person", "me"},
                                    dir);
  ASSERT_EQ(imported.exit.code, 0) << imported.out << imported.err;
  const std::string index = read_file(data / "index.tsv");
  int rows = 0;
  for (const char ch : index) rows += ch == '\n';
  EXPECT_GE(rows - 1, 3) << "most recorded clouds have their skeleton: " << imported.out << index;
  EXPECT_NE(index.find("me/five-right-0000.pcd\tfive\tright\tme"), std::string::npos) << index;
  // Again, as another pose's recording would be: appended, not overwritten.
  const RunResult again = beckon(
      {"handpose", "import", recording.string(), "-o", data.string(), "--label", "victory"}, dir);
  ASSERT_EQ(again.exit.code, 0) << again.err;
  int rows_after = 0;
  for (const char ch : read_file(data / "index.tsv")) rows_after += ch == '\n';
  EXPECT_EQ(rows_after - 1, 2 * (rows - 1));

  const fs::path db = dir.path() / "my-poses.json";
  const RunResult trained =
      beckon({"handpose", "train", data.string(), "-o", db.string()}, dir, 300);
  ASSERT_EQ(trained.exit.code, 0) << trained.out << trained.err;
  const RunResult info = beckon({"handpose", "info", db.string()}, dir);
  EXPECT_NE(info.out.find("five"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("victory"), std::string::npos) << info.out;

  // A recording without skeletons says why nothing was imported.
  const fs::path clouds_only = dir.write("clouds-only.jsonl", "");
  const RunResult none = beckon(
      {"handpose", "import", clouds_only.string(), "-o", data.string(), "--label", "x"}, dir);
  EXPECT_EQ(none.exit.code, 2) << none.out << none.err;
  EXPECT_NE(none.err.find("no Skeleton samples"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace beckon::itest
