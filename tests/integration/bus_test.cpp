// Several processes on one DDS domain (loopback only): echo/pub, a deployment split over two
// processes, signals, ROS 2 String input, streamed Twist. Every test has its own domain.
#include <signal.h>

#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <set>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

constexpr int kDomainRoundTrip = domain::kRoundTrip;
constexpr int kDomainTwoProcesses = domain::kTwoProcesses;
constexpr int kDomainSigterm = domain::kSigterm;
constexpr int kDomainSigint = domain::kSigint;
constexpr int kDomainRosString = domain::kRosString;
constexpr int kDomainTwist = domain::kTwist;

std::string d(int domain) { return std::to_string(domain); }

// Samples of one topic as printed by `beckon echo`.
std::vector<Json> samples(const Process& echo) { return json_lines(echo.out()); }

std::optional<Json> last_sample(const Process& echo) {
  const auto s = samples(echo);
  if (s.empty()) return std::nullopt;
  return s.back();
}

bool some_sample(const Process& echo, const std::function<bool(const Json&)>& pred) {
  for (const Json& j : samples(echo))
    if (pred(j)) return true;
  return false;
}

// Ends a background process politely (SIGINT), then by force.
void finish(Process& p) {
  if (!p.exit_status()) {
    p.send_signal(SIGINT);
    if (!p.wait(10)) p.send_signal(SIGKILL);
    p.wait(10);
  }
}

// `beckon topics` on a domain until pred holds for its table (topic -> writers, readers).
bool wait_for_topics(const TempDir& dir, int domain,
                     const std::function<bool(const std::map<std::string, std::pair<int, int>>&)>& pred,
                     double timeout_s) {
  return wait_until(
      [&] {
        const RunResult r = beckon({"topics", "--domain", d(domain), "--wait", "1"}, dir, 30);
        std::map<std::string, std::pair<int, int>> table;
        const std::regex row(R"(^(\S+)\s+(\S+)\s+([0-9]+)\s+([0-9]+)$)");
        for (const std::string& l : lines(r.out)) {
          std::smatch m;
          if (std::regex_match(l, m, row)) {
            auto& counts = table[m[1]];
            counts.first += std::stoi(m[3]);
            counts.second += std::stoi(m[4]);
          }
        }
        return pred(table);
      },
      timeout_s);
}

// --- 3. echo / pub -------------------------------------------------------------------------
TEST(Bus, EchoPubRoundTripWithType) {
  TempDir dir;
  Process echo(beckon_argv({"echo", "itest/intent", "--type", "beckon::msg::Intent", "--count", "1", "--timeout",
                            "10", "--domain", d(kDomainRoundTrip)}),
               dir.path());
  const RunResult pub = beckon({"pub", "itest/intent", R"({"action":"forward","confidence":0.9})", "--type",
                                "beckon::msg::Intent", "--domain", d(kDomainRoundTrip)},
                               dir, 30);
  EXPECT_EQ(pub.exit.code, 0) << pub.description;
  const auto e = echo.wait(30);
  ASSERT_TRUE(e) << echo.describe();
  EXPECT_EQ(e->code, 0) << "echo got no sample\n" << echo.describe() << pub.description;
  const auto got = samples(echo);
  ASSERT_EQ(got.size(), 1u) << echo.describe();
  EXPECT_EQ(string_at(got[0], "action"), "forward") << json::dump(got[0]);
  EXPECT_EQ(number_at(got[0], "confidence"), 0.9) << json::dump(got[0]);
  EXPECT_EQ(string_at(got[0], "text"), "") << "fields left out are empty: " << json::dump(got[0]);
}

// A depth camera's cloud in ROS 2's own type (sensor_msgs/PointCloud2) crosses processes with its
// fields, layout and bytes intact. The bytes go in as numbers (the JSON form before base64, still
// read) and come out as base64, the form echo and record write.
TEST(Bus, APointCloud2CrossesProcessesWithItsBytes) {
  TempDir dir;
  const std::string type = "sensor_msgs::msg::dds_::PointCloud2_";
  Process echo(beckon_argv({"echo", "rt/camera/depth/points", "--type", type, "--count", "1", "--timeout", "10",
                            "--domain", d(kDomainRoundTrip)}),
               dir.path());
  // 2 x 2 organised points of x, y, z float32 (datatype 7), 12 bytes each.
  std::string data;
  for (int i = 0; i < 48; ++i) data += (i ? "," : "") + std::to_string((i * 37) % 256);
  const std::string cloud =
      R"({"header":{"frame_id":"camera_depth_optical_frame"},"height":2,"width":2,)"
      R"("fields":[{"name":"x","offset":0,"datatype":7,"count":1},{"name":"y","offset":4,"datatype":7,"count":1},)"
      R"({"name":"z","offset":8,"datatype":7,"count":1}],"point_step":12,"row_step":24,"data":[)" +
      data + R"(],"is_dense":false})";
  const RunResult pub =
      beckon({"pub", "rt/camera/depth/points", cloud, "--type", type, "--domain", d(kDomainRoundTrip)}, dir, 30);
  EXPECT_EQ(pub.exit.code, 0) << pub.description;
  const auto e = echo.wait(30);
  ASSERT_TRUE(e) << echo.describe();
  EXPECT_EQ(e->code, 0) << "echo got no cloud\n" << echo.describe() << pub.description;
  const auto got = samples(echo);
  ASSERT_EQ(got.size(), 1u) << echo.describe();
  const Json sent = json::parse(cloud);
  // (i * 37) % 256 for i = 0..47, base64 (RFC 4648).
  EXPECT_EQ(got[0]["data"], Json("ACVKb5S53gMoTXKXvOEGK1B1mr/kCS5TeJ3C5wwxVnugxeoPNFl+o8jtEjdcgabL"));
  EXPECT_EQ(got[0]["fields"], sent["fields"]);
  EXPECT_EQ(number_at(got[0], "row_step"), 24);
  EXPECT_EQ(got[0]["header"]["frame_id"], "camera_depth_optical_frame");
}

// Without --type, pub takes the type from the reader it finds on the domain.
TEST(Bus, EchoPubRoundTripTypeFromDomain) {
  TempDir dir;
  Process echo(beckon_argv({"echo", "itest/intent2", "--type", "beckon::msg::Intent", "--count", "3", "--timeout",
                            "15", "--domain", d(kDomainRoundTrip)}),
               dir.path());
  const RunResult pub = beckon({"pub", "itest/intent2", R"({"action":"left","slots":[{"key":"angle","value":"45"}]})",
                                "--rate", "20", "--count", "3", "--domain", d(kDomainRoundTrip)},
                               dir, 30);
  EXPECT_EQ(pub.exit.code, 0) << pub.description;
  const auto e = echo.wait(30);
  ASSERT_TRUE(e) << echo.describe();
  EXPECT_EQ(e->code, 0) << echo.describe() << pub.description;
  const auto got = samples(echo);
  ASSERT_EQ(got.size(), 3u) << echo.describe();
  for (const Json& j : got) {
    EXPECT_EQ(string_at(j, "action"), "left") << json::dump(j);
    ASSERT_TRUE(json::find(j, "slots") && json::find(j, "slots")->is_array() && json::find(j, "slots")->size() == 1) << json::dump(j);
    EXPECT_EQ(string_at(json::to_array(*json::find(j, "slots"))[0], "value"), "45") << json::dump(j);
  }
}

TEST(Bus, EchoTimesOutWithExitOne) {
  TempDir dir;
  const RunResult r = beckon({"echo", "itest/silence", "--type", "beckon::msg::Intent", "--timeout", "1", "--domain",
                              d(kDomainRoundTrip)},
                             dir, 30);
  EXPECT_EQ(r.exit.code, 1) << r.description;
  EXPECT_EQ(r.out, "") << r.description;
  // Nobody uses the topic and no --type: echo cannot know the type.
  const RunResult untyped = beckon({"echo", "itest/nobody", "--timeout", "1", "--domain", d(kDomainRoundTrip)}, dir, 30);
  EXPECT_EQ(untyped.exit.code, 2) << untyped.description;
  EXPECT_TRUE(contains(untyped.err, "--type")) << untyped.description;
}

// --- 5. one deployment over two processes ----------------------------------------------------
TEST(Bus, TwoProcessesCommandsMoveTheRobot) {
  TempDir dir;
  const std::string domain = d(kDomainTwoProcesses);
  const std::string front = dir.write("front.yaml",
                                      "beckon: 1\nname: front\ndomain: " + domain +
                                          "\ninstances:\n"
                                          "  - name: console\n    plugin: text.console\n    params: {file: \"\"}\n"
                                          "  - name: keywords\n    plugin: intent.keywords\n")
                                .string();
  const std::string robot = dir.write("robot.yaml", "beckon: 1\nname: robot\ndomain: " + domain +
                                                        "\ninstances:\n  - name: base\n    plugin: backend.diffdrive_sim\n")
                                .string();
  ASSERT_EQ(beckon({"validate", front}, dir).exit.code, 0);
  ASSERT_EQ(beckon({"validate", robot}, dir).exit.code, 0);

  Process backend(beckon_argv({"run", robot}), dir.path());
  Process odom(beckon_argv({"echo", "beckon/odom", "--timeout", "120", "--domain", domain}), dir.path());
  // The robot is up, at the origin and at rest, before anyone commands it.
  ASSERT_TRUE(wait_until([&] { return samples(odom).size() >= 5; }, 30)) << odom.describe() << backend.describe();
  for (const Json& j : samples(odom)) {
    EXPECT_EQ(number_at(j, "x"), 0.0) << json::dump(j);
    EXPECT_EQ(number_at(j, "linear"), 0.0) << json::dump(j);
  }

  Process console(beckon_argv({"run", front}), dir.path(), SpawnOptions{{}, true, {}});
  // Typed commands: repeat until one has crossed to the other process (discovery takes a moment).
  const bool moved = wait_until(
      [&] {
        if (!console.running()) return true;
        console.write_stdin("go forward\n");
        return wait_until([&] { return some_sample(odom, [](const Json& j) { return number_at(j, "x") > 0.05; }); }, 1.0);
      },
      30);
  ASSERT_TRUE(console.running()) << console.describe();
  ASSERT_TRUE(moved) << "the robot did not move\n" << console.describe() << backend.describe() << odom.describe();
  // It went forward: +x, no sideways drift, no turn.
  const auto moving = last_sample(odom);
  ASSERT_TRUE(moving);
  EXPECT_NEAR(number_at(*moving, "y").value_or(1e9), 0.0, 1e-6) << json::dump(*moving);
  EXPECT_NEAR(number_at(*moving, "yaw").value_or(1e9), 0.0, 1e-6) << json::dump(*moving);
  EXPECT_TRUE(contains(console.out(), "go forward")) << console.describe();
  EXPECT_TRUE(contains(backend.out(), "forward")) << "the backend logs the goal\n" << backend.describe();

  // The ROS 2 odometry says the same, with the ROS layout.
  const RunResult ros = beckon({"echo", "rt/odom", "--count", "1", "--timeout", "20", "--domain", domain}, dir, 40);
  ASSERT_EQ(ros.exit.code, 0) << ros.description;
  const auto ros_samples = json_lines(ros.out);
  ASSERT_EQ(ros_samples.size(), 1u) << ros.description;
  EXPECT_GT(number_at(ros_samples[0], "pose.pose.position.x").value_or(0), 0.05) << ros.out;

  // Closing stdin ends the console's input: the front process stops by itself.
  console.close_stdin();
  const auto c = console.wait(30);
  ASSERT_TRUE(c) << console.describe();
  EXPECT_EQ(c->code, 0) << console.describe();
  backend.send_signal(SIGTERM);
  const auto b = backend.wait(30);
  ASSERT_TRUE(b) << backend.describe();
  EXPECT_EQ(b->code, 0) << backend.describe();
  finish(odom);
}

// --- 6. signals stop the robot ---------------------------------------------------------------
void signal_stops_robot(int sig, int domain_number) {
  TempDir dir;
  const std::string domain = d(domain_number);
  const std::string demo = demo_copy(dir, domain_number);
  const fs::path bus_log = dir / "bus.jsonl";
  Process odom(beckon_argv({"echo", "beckon/odom", "--type", "beckon::msg::Odometry", "--timeout", "120", "--domain",
                            domain}),
               dir.path());
  // The demo with the console on stdin, so the test decides when the robot is moving.
  Process host(beckon_argv({"run", demo, "--set", "console.file=\"\"", "--bus-log", bus_log.string()}), dir.path(),
               SpawnOptions{{}, true, {}});
  const auto moving = [](const Json& j) { return number_at(j, "linear").value_or(0) > 0.05; };
  const bool is_moving = wait_until(
      [&] {
        if (!host.running()) return true;
        host.write_stdin("go forward two metres\n");
        return wait_until([&] { return some_sample(odom, moving); }, 1.0);
      },
      30);
  ASSERT_TRUE(host.running()) << host.describe();
  ASSERT_TRUE(is_moving) << host.describe() << odom.describe();
  const auto before = last_sample(odom);

  host.send_signal(sig);
  const auto e = host.wait(20);
  ASSERT_TRUE(e) << "beckon run did not exit after signal " << sig << "\n" << host.describe();
  EXPECT_EQ(e->code, 0) << host.describe();
  EXPECT_TRUE(contains(host.out(), "signal received")) << host.describe();
  EXPECT_TRUE(contains(host.out(), "stopped at")) << "the backend reports where it stopped\n" << host.describe();

  // The last odometry the backend published (its own bus log, and a separate process) is at rest.
  std::optional<Json> last_logged;
  for (const Json& line : json_lines(read_file(bus_log)))
    if (string_at(line, "topic") == "beckon/odom") last_logged = *json::find(line, "data");
  ASSERT_TRUE(last_logged) << read_file(bus_log);
  EXPECT_EQ(number_at(*last_logged, "linear"), 0.0) << json::dump(*last_logged);
  EXPECT_EQ(number_at(*last_logged, "angular"), 0.0) << json::dump(*last_logged);
  EXPECT_GT(number_at(*last_logged, "x").value_or(0), 0.0) << "it had moved: " << json::dump(*last_logged);

  const bool at_rest = wait_until(
      [&] {
        const auto last = last_sample(odom);
        return last && number_at(*last, "linear") == 0.0 && number_at(*last, "angular") == 0.0;
      },
      10);
  EXPECT_TRUE(at_rest) << "the last odometry seen by another process has velocity\n"
                       << (before ? json::dump(*before) : "") << "\n"
                       << odom.describe();
  finish(odom);
}

TEST(Signals, SigtermStopsRobotAndExitsZero) { signal_stops_robot(SIGTERM, kDomainSigterm); }
TEST(Signals, SigintStopsRobotAndExitsZero) { signal_stops_robot(SIGINT, kDomainSigint); }

// --- 7. a ROS 2 std_msgs/String becomes an intent --------------------------------------------
TEST(Bus, RosStringSentenceBecomesIntent) {
  TempDir dir;
  const std::string domain = d(kDomainRosString);
  const std::string cfg = dir.write("ears.yaml", "beckon: 1\nname: ears\ndomain: " + domain +
                                                     "\ninstances:\n"
                                                     "  - name: console\n    plugin: text.console\n"
                                                     "  - name: keywords\n    plugin: intent.keywords\n")
                              .string();
  // stdin stays open (and silent), so the console keeps running.
  Process host(beckon_argv({"run", cfg}), dir.path(), SpawnOptions{{}, true, {}});
  Process intents(beckon_argv({"echo", "beckon/intent", "--type", "beckon::msg::Intent", "--timeout", "60", "--domain",
                               domain}),
                  dir.path());
  // Health (latched, so a late reader gets it): both instances become active.
  Process health(beckon_argv({"echo", "beckon/health", "--timeout", "60", "--domain", domain}), dir.path());
  std::set<std::string> active;
  const bool all_active = wait_until(
      [&] {
        for (const Json& h : samples(health))
          if (string_at(h, "state") == "active") active.insert(string_at(h, "instance").value_or(""));
        return active.size() >= 2;
      },
      30);
  EXPECT_TRUE(all_active) << health.describe() << host.describe();
  EXPECT_EQ(active, (std::set<std::string>{"console", "keywords"})) << health.describe();
  finish(health);

  // Wait until the domain shows the intent writer and echo's reader, then send one sentence.
  ASSERT_TRUE(wait_for_topics(
      dir, kDomainRosString,
      [](const auto& t) {
        return t.count("beckon/intent") && t.at("beckon/intent").first >= 1 && t.at("beckon/intent").second >= 1 &&
               t.count("rt/beckon/sentence") && t.at("rt/beckon/sentence").second >= 1;
      },
      30))
      << host.describe();
  const RunResult pub = beckon({"pub", "rt/beckon/sentence", R"({"data":"go forward"})", "--type",
                                "std_msgs::msg::dds_::String_", "--domain", domain},
                               dir, 30);
  ASSERT_EQ(pub.exit.code, 0) << pub.description;
  const auto forward = [](const Json& j) { return string_at(j, "action") == "forward"; };
  ASSERT_TRUE(wait_until([&] { return some_sample(intents, forward); }, 20))
      << intents.describe() << host.describe() << pub.description;
  for (const Json& j : samples(intents))
    if (forward(j)) {
      EXPECT_EQ(string_at(j, "text"), "go forward") << json::dump(j);
      EXPECT_GT(number_at(j, "confidence").value_or(0), 0.0) << json::dump(j);
    }
  EXPECT_TRUE(contains(host.out(), "go forward")) << "the console logs what it received\n" << host.describe();

  host.send_signal(SIGTERM);
  const auto e = host.wait(20);
  ASSERT_TRUE(e) << host.describe();
  EXPECT_EQ(e->code, 0) << host.describe();
  finish(intents);
}

// --- streamed ROS 2 Twist and the 0.5 s watchdog ---------------------------------------------
TEST(Bus, CmdVelTwistDrivesAndWatchdogStops) {
  TempDir dir;
  const std::string domain = d(kDomainTwist);
  const std::string cfg = dir.write("base.yaml", "beckon: 1\nname: base\ndomain: " + domain +
                                                     "\ninstances:\n  - name: base\n    plugin: backend.diffdrive_sim\n")
                              .string();
  Process host(beckon_argv({"run", cfg}), dir.path());
  Process odom(beckon_argv({"echo", "beckon/odom", "--type", "beckon::msg::Odometry", "--timeout", "120", "--domain",
                            domain}),
               dir.path());
  // 2 s of Twist at 20 Hz, forward 0.3 m/s and turning 0.5 rad/s.
  const RunResult pub = beckon({"pub", "rt/cmd_vel", R"({"linear":{"x":0.3},"angular":{"z":0.5}})", "--type",
                                "geometry_msgs::msg::dds_::Twist_", "--rate", "20", "--count", "40", "--domain", domain},
                               dir, 60);
  ASSERT_EQ(pub.exit.code, 0) << pub.description;
  const auto driven = [](const Json& j) {
    return number_at(j, "linear").value_or(0) > 0.05 && number_at(j, "angular").value_or(0) > 0.05;
  };
  ASSERT_TRUE(some_sample(odom, driven) || wait_until([&] { return some_sample(odom, driven); }, 5))
      << odom.describe() << host.describe();
  // The stream has ended: the watchdog brings the robot to rest by itself.
  const bool stopped = wait_until(
      [&] {
        const auto last = last_sample(odom);
        return last && number_at(*last, "linear") == 0.0 && number_at(*last, "angular") == 0.0;
      },
      15);
  EXPECT_TRUE(stopped) << odom.describe() << host.describe();
  EXPECT_TRUE(contains(host.out(), "cmd_vel silent")) << host.describe();
  const auto last = last_sample(odom);
  ASSERT_TRUE(last);
  EXPECT_GT(number_at(*last, "x").value_or(0), 0.0) << json::dump(*last);
  EXPECT_GT(number_at(*last, "yaw").value_or(0), 0.0) << "counter-clockwise turn: " << json::dump(*last);
  host.send_signal(SIGTERM);
  const auto e = host.wait(20);
  ASSERT_TRUE(e) << host.describe();
  EXPECT_EQ(e->code, 0) << host.describe();
  finish(odom);
}

}  // namespace
}  // namespace beckon::itest
