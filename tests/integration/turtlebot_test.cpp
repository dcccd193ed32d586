// Interop (issue 5 item 5): backend.turtlebot in `beckon run` drives ros2_peer, a ROS 2 robot
// stand-in written in C against the Cyclone DDS C API and its own copy of the ROS 2 IDL
// (tests/interop), in another process. The backend's odometry loop closes on the peer's
// nav_msgs/Odometry; the peer prints every Twist it receives and its pose. The commands come the
// way a deployment sends them: typed into text.console, mapped by intent.keywords onto
// beckon/command, in a third process whose writer has a 500 ms liveliness lease (the config's
// qos override), so killing that process is a dead command source.
#include <csignal>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/beckon_env.hpp"

#ifndef BECKON_ROS2_PEER
#error "BECKON_ROS2_PEER (the interop peer) must be defined by the build"
#endif

namespace beckon::itest {
namespace {

constexpr int kDomainTurtleBot = 231;  // see support/beckon_env.hpp for the others

struct PeerTwist {
  double t, lx, ly, lz, ax, ay, az;
  bool zero() const { return lx == 0 && ly == 0 && lz == 0 && ax == 0 && ay == 0 && az == 0; }
};
struct PeerPose {
  double t, x, y, yaw_deg;
};

std::vector<PeerTwist> twists_of(const std::string& out) {
  std::vector<PeerTwist> v;
  for (const std::string& line : lines(out)) {
    std::istringstream in(line);
    std::string tag;
    PeerTwist t{};
    if (in >> tag && tag == "twist" && in >> t.t >> t.lx >> t.ly >> t.lz >> t.ax >> t.ay >> t.az) v.push_back(t);
  }
  return v;
}

std::optional<PeerPose> last_pose(const std::string& out) {
  std::optional<PeerPose> p;
  for (const std::string& line : lines(out)) {
    std::istringstream in(line);
    std::string tag;
    PeerPose q{};
    if (in >> tag && tag == "pose" && in >> q.t >> q.x >> q.y >> q.yaw_deg) p = q;
  }
  return p;
}

double angle_diff_deg(double a, double b) { return std::remainder(a - b, 360.0); }

// Waits for text in the process's output (stdout), failing with everything when it never comes.
bool wait_for(Process& p, const std::string& text, double timeout_s = 30) {
  return wait_until([&] { return contains(p.out(), text); }, timeout_s);
}

// Whether the peer comes to rest within timeout_s: two of its pose lines `gap` s apart identical.
bool peer_at_rest(Process& peer, double timeout_s = 5, double gap = 0.3) {
  return wait_until(
      [&] {
        const auto a = last_pose(peer.out());
        wait_until([] { return false; }, gap);
        const auto b = last_pose(peer.out());
        return a && b && b->t > a->t && a->x == b->x && a->y == b->y && a->yaw_deg == b->yaw_deg;
      },
      timeout_s);
}

TEST(TurtleBotInterop, DrivesARos2PeerClosedOnItsOdometryAndStopsIt) {
  TempDir dir;
  const std::string domain = std::to_string(kDomainTurtleBot);
  const std::string robot = dir.write("robot.yaml", "beckon: 1\nname: robot\ndomain: " + domain +
                                                        "\ninstances:\n  - name: base\n    plugin: backend.turtlebot\n"
                                                        "    params: {model: burger, print_period: 0}\n")
                                .string();
  const std::string front =
      dir.write("front.yaml", "beckon: 1\nname: front\ndomain: " + domain +
                                  "\nqos:\n  beckon/command: {liveliness_ms: 500}\ninstances:\n"
                                  "  - name: console\n    plugin: text.console\n    params: {file: \"\"}\n"
                                  "  - name: keywords\n    plugin: intent.keywords\n    remap: {intent: beckon/command}\n")
          .string();
  ASSERT_EQ(beckon({"validate", robot}, dir).exit.code, 0);
  ASSERT_EQ(beckon({"validate", front}, dir).exit.code, 0);

  Process peer({BECKON_ROS2_PEER, "--domain", domain}, dir.path());
  ASSERT_TRUE(wait_for(peer, "ready")) << peer.describe();
  Process backend(beckon_argv({"run", robot}), dir.path());
  Process source(beckon_argv({"run", front}), dir.path(), SpawnOptions{{}, true, {}});
  // The backend hears of the keywords' writer (liveliness): commands will reach it from now on.
  ASSERT_TRUE(wait_for(backend, "command source alive")) << backend.describe() << source.describe();
  const auto say = [&](const std::string& sentence) { source.write_stdin(sentence + "\n"); };
  const auto all = [&] { return peer.describe() + backend.describe() + source.describe(); };

  // 1. A 90 degree turn, closed on the peer's odometry. Tolerances: the goal tolerance (1 deg,
  // 1 cm) plus what the peer covers between the odometry sample that reached the goal and the
  // zero arriving (one 20 ms odometry period at the braking speed: < 0.5 deg, < 2 mm); the peer
  // has no inertia, so nothing else.
  // The backend refuses a closed-loop motion until the peer's odometry has reached it
  // (discovery of the odometry writer can finish after the command source's): only then is the
  // command said again, so an accepted turn is never doubled.
  const auto refusals = [&] {
    std::size_t n = 0;
    for (const std::string& line : lines(backend.err())) n += contains(line, "no odometry yet");
    return n;
  };
  // The backend's reader knowing the keywords' writer (liveliness) does not mean the writer knows
  // the reader yet: a command written in between reaches nobody (volatile QoS). A command neither
  // taken nor refused within 3 s (the idle backend answers in milliseconds) is said again too.
  bool accepted = false;
  for (int attempt = 0; attempt < 50 && !accepted; ++attempt) {
    const std::size_t before = refusals();
    say("turn left");
    wait_until([&] { return contains(backend.out(), "left 90.0 deg at") || refusals() > before; }, 3);
    accepted = contains(backend.out(), "left 90.0 deg at");
    if (!accepted) wait_until([] { return false; }, 0.2);
  }
  ASSERT_TRUE(accepted) << all();
  ASSERT_TRUE(wait_for(backend, "done left 90.0 deg")) << all();
  ASSERT_TRUE(peer_at_rest(peer)) << all();
  auto pose = last_pose(peer.out());
  ASSERT_TRUE(pose) << all();
  EXPECT_NEAR(angle_diff_deg(pose->yaw_deg, 90), 0, 2.0) << all();
  EXPECT_NEAR(pose->x, 0, 0.01);
  EXPECT_NEAR(pose->y, 0, 0.01);

  // 2. Half a metre forward (now along +y).
  say("go forward 50 cm");
  ASSERT_TRUE(wait_for(backend, "done forward 0.500 m")) << all();
  ASSERT_TRUE(peer_at_rest(peer)) << all();
  pose = last_pose(peer.out());
  ASSERT_TRUE(pose);
  EXPECT_NEAR(pose->x, 0, 0.02) << all();
  EXPECT_NEAR(pose->y, 0.5, 0.02) << all();
  EXPECT_NEAR(angle_diff_deg(pose->yaw_deg, 90), 0, 2.0);

  // 3. An open-ended drive, then stop: zero reaches the peer and it stands still.
  say("go forward");
  ASSERT_TRUE(wait_until([&] { const auto t = twists_of(peer.out()); return !t.empty() && t.back().lx > 0.1; }, 30))
      << all();
  say("stop");
  ASSERT_TRUE(wait_for(backend, "stop at pose")) << all();
  ASSERT_TRUE(wait_until([&] { return twists_of(peer.out()).back().zero(); }, 10)) << all();
  EXPECT_TRUE(peer_at_rest(peer)) << all();
  EXPECT_TRUE(twists_of(peer.out()).back().zero());

  // 4. Driving again, the command source dies (SIGKILL: no goodbye on the bus). Its 500 ms lease
  // lapses and the backend stops the robot.
  say("go forward");
  ASSERT_TRUE(wait_until([&] { return twists_of(peer.out()).back().lx > 0.1; }, 30)) << all();
  source.send_signal(SIGKILL);
  ASSERT_TRUE(source.wait(10));
  ASSERT_TRUE(wait_for(backend, "command source lost: liveliness lapsed", 20)) << all();
  ASSERT_TRUE(wait_until([&] { return twists_of(peer.out()).back().zero(); }, 10)) << all();
  EXPECT_TRUE(peer_at_rest(peer)) << all();

  // 5. The backend ends cleanly.
  backend.send_signal(SIGTERM);
  const auto b = backend.wait(30);
  ASSERT_TRUE(b) << all();
  EXPECT_EQ(b->code, 0) << all();
  EXPECT_TRUE(twists_of(peer.out()).back().zero());

  // Everything the peer received: finite, within the burger's limits, only linear.x and angular.z.
  const auto twists = twists_of(peer.out());
  EXPECT_GT(twists.size(), 50u);
  for (const PeerTwist& t : twists) {
    ASSERT_TRUE(std::isfinite(t.lx) && std::isfinite(t.az)) << "at " << t.t;
    EXPECT_LE(std::fabs(t.lx), 0.22) << "at " << t.t;
    EXPECT_LE(std::fabs(t.az), 2.84) << "at " << t.t;
    EXPECT_EQ(t.ly, 0.0);
    EXPECT_EQ(t.lz, 0.0);
    EXPECT_EQ(t.ax, 0.0);
    EXPECT_EQ(t.ay, 0.0);
  }
  peer.send_signal(SIGTERM);
  ASSERT_TRUE(peer.wait(10));
  EXPECT_TRUE(contains(peer.out(), "final ")) << peer.describe();
}

}  // namespace
}  // namespace beckon::itest
