// Issue 6: the Scitos G5 deployment (configs/scitos-sim.yaml) run as a user runs it — typed
// commands through scitos.gram, fusion.interpreter, backend.scitos and the navigation simulator
// on the real bus under the replay clock — and judged from its bus log: the robot commands on the
// ROS 2 topics, the spoken replies, the latched stop, the pose, the rooms file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

constexpr int kDomainSession = 232;  // see support/beckon_env.hpp for the others
constexpr int kDomainBadInput = 180;
constexpr int kDomainBumper = 181;
constexpr int kDomainRefused = 182;
constexpr int kDomainBackend = 183;
constexpr int kDomainSpoken = 184;
constexpr int kDomainInterop = 185;  // real time: the only Scitos test that needs its own domain

const fs::path kConfig = kSourceDir / "configs" / "scitos-sim.yaml";
const fs::path kRooms = kSourceDir / "configs" / "maps" / "scitos-lab-rooms.yaml";

struct Logged {
  double t;  // s since the start of the run
  std::string topic;
  Json data;
};

struct Session {
  RunResult run;
  std::vector<Logged> log;
  std::vector<const Logged*> on(const std::string& topic) const {
    std::vector<const Logged*> out;
    for (const Logged& l : log)
      if (l.topic == topic) out.push_back(&l);
    return out;
  }
  std::vector<std::string> replies() const {
    std::vector<std::string> out;
    for (const Logged* l : on("rt/beckon/say"))
      out.push_back(string_at(l->data, "data").value_or(""));
    return out;
  }
  // When a reply was first spoken (s), or -1.
  double said_at(const std::string& text) const {
    for (const Logged* l : on("rt/beckon/say"))
      if (string_at(l->data, "data").value_or("") == text) return l->t;
    return -1;
  }
  struct Pose {
    double t, x, y, v;
  };
  std::vector<Pose> poses() const {
    std::vector<Pose> out;
    for (const Logged* l : on("rt/odom"))
      out.push_back({l->t, *number_at(l->data, "pose.pose.position.x"),
                     *number_at(l->data, "pose.pose.position.y"),
                     *number_at(l->data, "twist.twist.linear.x")});
    return out;
  }
};

// configs/scitos-sim.yaml with typed commands, a copy of the rooms file, on its own domain.
Session run_session(const TempDir& dir, int domain, const std::string& commands,
                    const fs::path& rooms, std::vector<std::string> extra = {}) {
  const fs::path script = dir.write("commands.txt", commands);
  const fs::path bus_log = dir / "bus.jsonl";
  std::vector<std::string> args{
      "run",       kConfig.string(), "--clock", "replay",
      "--bus-log", bus_log.string(), "--set",   "voice.wav_dir=" + (dir / "voice").string()};
  args.insert(args.end(), extra.begin(), extra.end());
  SpawnOptions env;
  env.env = {"ROS_DOMAIN_ID=" + std::to_string(domain), "SCITOS_COMMANDS=" + script.string(),
             "SCITOS_ROOMS=" + rooms.string()};
  Session s{beckon(args, dir, 240, env), {}};
  for (const Json& j : json_lines(read_file(bus_log)))
    s.log.push_back(
        {static_cast<double>(json::to_int(j.at("t"))) * 1e-9, json::to_string(j.at("topic")), j.at("data")});
  return s;
}

fs::path rooms_copy(const TempDir& dir) {
  const fs::path copy = dir / "rooms.yaml";
  fs::copy_file(kRooms, copy, fs::copy_options::overwrite_existing);
  return copy;
}

bool zero_twist(const Json& t) {
  return number_at(t, "linear.x") == 0.0 && number_at(t, "angular.z") == 0.0;
}

// Navigate, ask where, relabel a room, stop mid-route, a refused goal while stopped, reset,
// resume, ask where and for help, move the head.
TEST(Scitos, ScriptedSessionGivesTheRightRobotCommandsAndReplies) {
  TempDir dir;
  const fs::path rooms = rooms_copy(dir);
  const Session s = run_session(dir, kDomainSession,
                                read_file(kSourceDir / "configs" / "scitos-commands.txt"), rooms);
  ASSERT_EQ(s.run.exit.code, 0) << s.run.out << s.run.err;

  // The replies, in order (output.espeak speaks each one; backend.scitos says the reset).
  const std::vector<std::string> expected = {"Going to the kitchen",
                                             "I am in the kitchen",
                                             "Moving 1 meter forward",
                                             "This is the kitchen. I will remember it",
                                             "I am in the kitchen",
                                             "Going to the office",
                                             "Stopping",
                                             "My emergency stop is on. Say reset to release it",
                                             "My stop is released",
                                             "Resuming. Going to the office",
                                             "I am in the office"};
  const std::vector<std::string> replies = s.replies();
  std::size_t next = 0;
  for (const std::string& r : replies)
    if (next < expected.size() && r == expected[next]) ++next;
  EXPECT_EQ(next, expected.size()) << "missing from the replies, in order: '"
                                   << expected[std::min(next, expected.size() - 1)] << "'\n"
                                   << s.run.out << s.run.err;
  ASSERT_FALSE(replies.empty());
  EXPECT_EQ(replies.back().rfind("I can drive forward", 0), 0u)
      << "help comes last: " << replies.back();

  // Navigation goals on nav2's topic, frame map: the kitchen, the step forward, the office, the
  // stop's cancel (where the robot stands), the office again on resume, and a last cancel when
  // the deployment winds down (the backend never takes a goal as done). The refused museum is
  // not sent.
  const auto goals = s.on("rt/goal_pose");
  ASSERT_EQ(goals.size(), 6u) << s.run.out << s.run.err;
  for (const Logged* g : goals) EXPECT_EQ(string_at(g->data.at("header"), "frame_id"), "map");
  EXPECT_NEAR(*number_at(goals[0]->data, "pose.position.x"), 9.5, 1e-9);
  EXPECT_NEAR(*number_at(goals[0]->data, "pose.position.y"), 1.5, 1e-9);
  EXPECT_NEAR(*number_at(goals[2]->data, "pose.position.x"), 2.0, 1e-9);
  EXPECT_NEAR(*number_at(goals[4]->data, "pose.position.y"), 6.8, 1e-9);

  // The stop: latched on, then off after the reset; zero velocity; the robot stands still.
  const auto stops = s.on("rt/motor_stop");
  ASSERT_EQ(stops.size(), 3u);
  EXPECT_EQ(json::to_bool(stops[0]->data.at("data")), false);
  EXPECT_EQ(json::to_bool(stops[1]->data.at("data")), true);
  EXPECT_EQ(json::to_bool(stops[2]->data.at("data")), false);
  const double stop_t = stops[1]->t, reset_t = stops[2]->t;
  EXPECT_NEAR(goals[3]->t, stop_t, 0.01) << "the stop cancels the route at once";
  bool zero_after_stop = false;
  for (const Logged* t : s.on("rt/cmd_vel"))
    if (t->t >= stop_t && t->t <= stop_t + 0.01) zero_after_stop = zero_twist(t->data);
  EXPECT_TRUE(zero_after_stop) << "zero on rt/cmd_vel with the stop";
  std::optional<Session::Pose> halted;
  for (const Session::Pose& p : s.poses()) {
    if (p.t < stop_t + 1.0 || p.t > reset_t) continue;  // 1 s to brake from 0.6 m/s at 1 m/s^2
    if (!halted) halted = p;
    EXPECT_NEAR(p.x, halted->x, 1e-9) << "moved while stopped at t=" << p.t;
    EXPECT_NEAR(p.y, halted->y, 1e-9);
    EXPECT_EQ(p.v, 0.0);
  }
  ASSERT_TRUE(halted) << "no odometry between the stop and the reset";
  EXPECT_GT(std::hypot(halted->x - 2.0, halted->y - 6.8), 3)
      << "stopped mid-route, far from the office";

  // Resumed to the office: the last pose is there (the simulator's 5 cm tolerance).
  const auto poses = s.poses();
  ASSERT_FALSE(poses.empty());
  EXPECT_NEAR(poses.back().x, 2.0, 0.06);
  EXPECT_NEAR(poses.back().y, 6.8, 0.06);

  // "this is the kitchen" moved the kitchen to where the robot stood after its step forward
  // (from 9.5, 1.5: one metre along the heading it arrived with); the office stayed.
  const std::string saved = read_file(rooms);
  const auto room = [&](const std::string& name) -> std::optional<std::pair<double, double>> {
    const std::size_t at = saved.find(name + ": [");
    if (at == std::string::npos) return std::nullopt;
    char* end = nullptr;
    const double x = std::strtod(saved.c_str() + at + name.size() + 3, &end);
    return std::pair{x, std::strtod(end + 1, nullptr)};  // y: past the comma
  };
  const auto kitchen = room("kitchen"), office = room("office");
  ASSERT_TRUE(kitchen && office) << saved;
  EXPECT_NEAR(std::hypot(kitchen->first - 9.5, kitchen->second - 1.5), 1.0, 0.08) << saved;
  EXPECT_NEAR(office->first, 2.0, 1e-12) << saved;
  EXPECT_NEAR(office->second, 6.8, 1e-12) << saved;

  // The route over the floor plan, as `beckon plot route` draws it.
  const fs::path png = dir / "route.png";
  const RunResult plot =
      beckon({"plot", "route", (dir / "bus.jsonl").string(), "-o", png.string(), "--map",
              (kSourceDir / "configs" / "maps" / "scitos-lab.yaml").string()},
             dir, 60);
  EXPECT_EQ(plot.exit.code, 0) << plot.out << plot.err;
  EXPECT_EQ(read_file(png).substr(0, 4), "\x89PNG");
  EXPECT_TRUE(contains(plot.out, "sentences)")) << plot.out;
  EXPECT_EQ(beckon({"plot", "route", (dir / "missing.jsonl").string(), "-o", png.string()}, dir, 30)
                .exit.code,
            2);

  // "turn your head to the left": the RoboHead's pan joint on scitos_drivers' topic, 45 degrees
  // left of straight ahead (HeadPan 180 by default).
  const auto head = s.on("rt/head/commanded_state");
  ASSERT_EQ(head.size(), 1u);
  EXPECT_EQ(json::to_string(json::to_array(head[0]->data.at("name")).at(0)), "HeadPan");
  EXPECT_EQ(json::to_double(json::to_array(head[0]->data.at("position")).at(0)), 225.0);
}

// Unknown rooms, absurd, zero and vague distances, turns past a circle, words outside the
// grammar: each refused aloud, and nothing moves.
TEST(Scitos, BadCommandsAreRefusedAloudAndNothingMoves) {
  TempDir dir;
  const Session s =
      run_session(dir, kDomainBadInput,
                  "go to the library\nmove five hundred meters forward\nmove zero meters left\n"
                  "move to the right\nturn four hundred degrees\ngo to the moon please\n"
                  "close the door\n",
                  rooms_copy(dir));
  ASSERT_EQ(s.run.exit.code, 0) << s.run.out << s.run.err;
  const std::vector<std::string> replies = s.replies();
  const std::vector<std::string> expected = {"I do not know the library",
                                             "I will not move 500 meters; I move at most 20 meters",
                                             "Please tell me a distance greater than zero",
                                             "Please tell me how far", "How far should I turn?"};
  for (const std::string& e : expected)
    EXPECT_NE(std::find(replies.begin(), replies.end(), e), replies.end())
        << "no reply '" << e << "'\n"
        << s.run.out << s.run.err;
  // "go to the moon please" and "close the door" are not in scitos.gram: intent.grammar asks again.
  EXPECT_GE(std::count(replies.begin(), replies.end(), "Again, please."), 2);
  EXPECT_TRUE(s.on("rt/goal_pose").empty());
  EXPECT_TRUE(s.on("beckon/velocity").empty());
  for (const Logged* t : s.on("rt/cmd_vel")) EXPECT_TRUE(zero_twist(t->data));
  for (const Session::Pose& p : s.poses()) {
    EXPECT_EQ(p.x, 1.0);
    EXPECT_EQ(p.y, 4.0);
  }
}

// Driving into the corridor's end wall: the bumper latches the stop, motion is refused until a
// reset, and after it the robot backs away.
TEST(Scitos, TheBumperLatchesTheStopUntilAReset) {
  TempDir dir;
  const Session s = run_session(
      dir, kDomainBumper,
      "drive forward\n@pause 30\ngo to the lab\nreset\ndrive backward\n@pause 2\nstop\n",
      rooms_copy(dir));
  ASSERT_EQ(s.run.exit.code, 0) << s.run.out << s.run.err;
  const double bumped = s.said_at("My bumper was hit. I stopped. Say reset when the way is clear");
  ASSERT_GT(bumped, 0) << s.run.out << s.run.err;
  const auto stops = s.on("rt/motor_stop");
  ASSERT_GE(stops.size(), 3u);
  EXPECT_TRUE(json::to_bool(stops[1]->data.at("data")));
  EXPECT_NEAR(stops[1]->t, bumped, 0.01);
  const double refused = s.said_at("My emergency stop is on. Say reset to release it");
  const double released = s.said_at("My stop is released");
  EXPECT_GT(refused, bumped);
  EXPECT_GT(released, refused);
  // Latched: nothing but zero on rt/cmd_vel, and no goal, from the bump to the reset.
  for (const Logged* t : s.on("rt/cmd_vel"))
    if (t->t > bumped && t->t < released) {
      EXPECT_TRUE(zero_twist(t->data)) << "moving while stopped at t=" << t->t;
    }
  for (const Logged* g : s.on("rt/goal_pose"))
    EXPECT_FALSE(g->t > bumped + 0.01 && g->t < released) << "a goal while stopped at t=" << g->t;
  // At the wall: the east wall's inner face is at x = 11.95, the robot's radius 0.35.
  double x_at_wall = 0, x_end = 0;
  for (const Session::Pose& p : s.poses()) {
    if (p.t <= bumped + 1) x_at_wall = p.x;
    x_end = p.x;
  }
  EXPECT_GT(x_at_wall, 11.5);
  EXPECT_LT(x_at_wall, 11.61);
  EXPECT_LT(x_end, x_at_wall - 0.3) << "backed away after the reset";
}

// A corrupt rooms file and a missing map stop the deployment before anything runs, with the file
// named; the rooms file is left as it was.
TEST(Scitos, CorruptRoomsFileAndMissingMapAreRefused) {
  TempDir dir;
  const std::string corrupt = "rooms:\n  kitchen: [1.0, 2.0]\n  lab: [3.0, oops]\n";
  const fs::path rooms = dir.write("rooms.yaml", corrupt);
  const Session bad_rooms = run_session(dir, kDomainRefused, "go to the kitchen\n", rooms);
  EXPECT_NE(bad_rooms.run.exit.code, 0);
  EXPECT_TRUE(contains(bad_rooms.run.err, rooms.string() + ":3"))
      << bad_rooms.run.out << bad_rooms.run.err;
  EXPECT_EQ(read_file(rooms), corrupt);
  EXPECT_TRUE(bad_rooms.on("rt/cmd_vel").empty());

  const Session no_map = run_session(dir, kDomainRefused, "go to the kitchen\n", rooms_copy(dir),
                                     {"--set", "robot.map=" + (dir / "missing.yaml").string()});
  EXPECT_NE(no_map.run.exit.code, 0);
  EXPECT_TRUE(contains(no_map.run.err, "missing.yaml")) << no_map.run.out << no_map.run.err;
  EXPECT_TRUE(no_map.on("rt/goal_pose").empty());
}

// backend.scitos on its own, fed a recording (replay.file) of what an interpreter could send —
// including what fusion.interpreter would never send — against the navigation simulator.
TEST(Scitos, TheBackendDropsMotionWhileStoppedAndKeepsEveryCommandWithinLimits) {
  TempDir dir;
  const auto at = [](double t_s, const std::string& topic, const std::string& type,
                     const std::string& data) {
    return "{\"t\":" + std::to_string(static_cast<long long>(t_s * 1e9)) + ",\"topic\":\"" + topic +
           "\",\"type\":\"" + type + "\",\"data\":" + data + "}\n";
  };
  const std::string vel = "beckon::msg::VelocityCommand", cmd = "beckon::msg::Intent",
                    goal = "geometry_msgs::msg::dds_::PoseStamped_",
                    joints = "sensor_msgs::msg::dds_::JointState_";
  const std::string map_goal =
      R"({"header":{"frame_id":"map"},"pose":{"position":{"x":3},"orientation":{"w":1}}})";
  dir.write(
      "commands.jsonl",
      at(0.5, "beckon/velocity", vel, R"({"linear":0.5})") +         // drive on
          at(1.5, "beckon/command", cmd, R"({"action":"stop"})") +   // latched
          at(2.0, "beckon/velocity", vel, R"({"linear":0.5})") +     // dropped
          at(2.5, "beckon/goal", goal, map_goal) +                   // dropped
          at(3.5, "beckon/command", cmd, R"({"action":"reset"})") +  // released
          at(4.0, "beckon/velocity", vel,
             R"({"linear":5.0,"angular":1.0,"duration":1.0})") +  // limited, 1 s
          at(6.0, "beckon/goal", goal,
             R"({"header":{"frame_id":"odom"},"pose":{"orientation":{"w":1}}})") +
          at(6.1, "beckon/goal", goal,
             R"({"header":{"frame_id":"map"},"pose":{"position":{"x":1}}})") +
          at(6.2, "beckon/velocity", vel, R"({"linear":0.2,"duration":-1})") +
          at(6.3, "beckon/command", cmd, R"({"action":"jump"})") +
          at(6.6, "beckon/head", joints, R"({"name":["HeadTilt","Leds"],"position":[90,1]})") +
          at(6.7, "beckon/head", joints, R"({"name":["Arm"],"position":[1]})") +
          at(7.0, "beckon/goal", goal, map_goal));
  const fs::path config =
      dir.write("backend.yaml",
                "beckon: 1\nname: scitos-backend\ndomain: " + std::to_string(kDomainBackend) +
                    "\nclock: replay\nlinger: 3\ninstances:\n"
                    "  - {name: commands, plugin: replay.file, params: {file: commands.jsonl}}\n"
                    "  - {name: base, plugin: backend.scitos}\n"
                    "  - {name: robot, plugin: backend.navigation_sim}\n");
  const fs::path bus_log = dir / "bus.jsonl";
  const RunResult r = beckon({"run", config.string(), "--bus-log", bus_log.string()}, dir, 120);
  ASSERT_EQ(r.exit.code, 0) << r.out << r.err;
  Session s{r, {}};
  for (const Json& j : json_lines(read_file(bus_log)))
    s.log.push_back(
        {static_cast<double>(json::to_int(j.at("t"))) * 1e-9, json::to_string(j.at("topic")), j.at("data")});
  const auto drives = s.on("beckon/velocity");
  ASSERT_FALSE(drives.empty()) << r.out << r.err;
  const double t0 = drives.front()->t - 0.5;  // the recording's time 0 on the host clock

  double max_linear = 0, max_angular = 0;
  for (const Logged* t : s.on("rt/cmd_vel")) {
    const double rel = t->t - t0, v = *number_at(t->data, "linear.x"),
                 w = *number_at(t->data, "angular.z");
    if (rel > 1.5 && rel < 3.5) {
      EXPECT_TRUE(zero_twist(t->data)) << "moving while stopped at t=" << rel;
    }
    if (rel > 5.1) {
      EXPECT_TRUE(zero_twist(t->data)) << "still driving after the 1 s duration at t=" << rel;
    }
    max_linear = std::max(max_linear, std::fabs(v));
    max_angular = std::max(max_angular, std::fabs(w));
  }
  EXPECT_NEAR(max_linear, 1.4, 1e-9) << "5 m/s limited to the Scitos' 1.4";
  EXPECT_NEAR(max_angular, 0.28, 1e-9) << "the arc's curvature kept: 1 rad/s x 1.4/5";
  // Goals: the last good one (7 s), and its cancel at shutdown (the route was still running);
  // none while stopped, none of the bad ones. (The stop at 1.5 s had no route to cancel.)
  const auto goals = s.on("rt/goal_pose");
  ASSERT_EQ(goals.size(), 2u) << r.out << r.err;
  EXPECT_NEAR(goals[0]->t - t0, 7.0, 0.01);
  EXPECT_NEAR(*number_at(goals[0]->data, "pose.position.x"), 3.0, 1e-9);
  EXPECT_GT(goals[1]->t - t0, 9.9) << "cancelled when the deployment winds down";
  const auto poses = s.poses();
  ASSERT_FALSE(poses.empty());
  EXPECT_NEAR(*number_at(goals[1]->data, "pose.position.x"), poses.back().x, 0.1)
      << "where the robot stood";
  const auto head = s.on("rt/head/commanded_state");
  ASSERT_EQ(head.size(), 1u);
  EXPECT_EQ(json::to_double(json::to_array(head[0]->data.at("position")).at(0)), 20.0)
      << "HeadTilt clamped to +20 deg";
  const auto lights = s.on("rt/head/lights");
  ASSERT_EQ(lights.size(), 1u);
  EXPECT_EQ(json::to_string(json::to_array(lights[0]->data.at("name")).at(0)), "Leds");
  // The refusals are counted in the backend's health: velocity and goal while stopped, the goal
  // in frame odom, the zero quaternion, the negative duration, the unknown action and joint.
  std::int64_t rejected = 0;
  for (const Logged* h : s.on("beckon/health"))
    if (string_at(h->data, "instance") == "base")
      rejected = std::max<std::int64_t>(rejected, json::to_int(h->data.at("rejected")));
  EXPECT_EQ(rejected, 7) << r.out << r.err;
}

// The README's second demo (tools/demo-scitos.sh) as a test: espeak-ng says "go to the kitchen"
// and, mid-route to the office, "stop"; pocketsphinx must hear both with scitos.gram.
TEST(Scitos, TheSpokenAndTypedDemoSessionRuns) {
  TempDir dir;
  fs::create_directories(dir / "speech");
  for (const auto& [file, words] :
       {std::pair{"1-kitchen.wav", "go to the kitchen"}, std::pair{"2-stop.wav", "stop"}}) {
    const RunResult said =
        run({"espeak-ng", "-w", (dir / "speech" / file).string(), words}, dir.path(), 30);
    ASSERT_EQ(said.exit.code, 0) << "espeak-ng: " << said.err;
  }
  SpawnOptions env;
  env.env = {"ROS_DOMAIN_ID=" + std::to_string(kDomainSpoken),
             "SCITOS_SPEECH=" + (dir / "speech").string(),
             "SCITOS_COMMANDS=" + (kSourceDir / "configs" / "scitos-demo-commands.txt").string(),
             "SCITOS_ROOMS=" + rooms_copy(dir).string()};
  const RunResult r =
      beckon({"run", kConfig.string(), "--clock", "replay", "--set", "microphone.gap=32", "--set",
              "keyboard.start_delay=22", "--set", "voice.wav_dir=" + (dir / "voice").string()},
             dir, 240, env);
  ASSERT_EQ(r.exit.code, 0) << r.out << r.err;
  for (const char* line :
       {"ears: heard 'go to the kitchen'",
        "interpreter: 'go to the kitchen' -> Going to the kitchen", "ears: heard 'stop'",
        "base: motor stop on (spoken stop)",
        "interpreter: 'resume' -> Resuming. Going to the office",
        "interpreter: 'where are you' -> I am in the office",
        "interpreter: 'which places are near you' -> Near me are the seminar room"})
    EXPECT_TRUE(contains(r.out, line)) << "no '" << line << "' in\n" << r.out << r.out << r.err;
}

TEST(Scitos, ABadDirectiveInACommandFileNamesTheLine) {
  TempDir dir;
  const Session s =
      run_session(dir, kDomainRefused, "go to the kitchen\n@wait 3\n", rooms_copy(dir));
  EXPECT_NE(s.run.exit.code, 0);
  EXPECT_TRUE(contains(s.run.err, "commands.txt:2: unknown directive '@wait 3'"))
      << s.run.out << s.run.err;
}

#ifndef BECKON_SCITOS_PEER
#error "BECKON_SCITOS_PEER (the interop peer) must be defined by the build"
#endif

// backend.scitos and fusion.interpreter in `beckon run` (real time) against scitos_peer, a
// Scitos + nav2 stand-in in C with its own copy of the ROS 2 IDL and ROS 2's QoS: it receives
// the goal on rt/goal_pose, the head on rt/head/commanded_state, and the motor stop on
// rt/motor_stop — also when it joins after the stop (transient-local).
TEST(ScitosInterop, ARos2PeerGetsGoalsTheHeadAndTheLatchedStop) {
  TempDir dir;
  const std::string domain = std::to_string(kDomainInterop);
  dir.write("rooms.yaml", "rooms:\n  kitchen: [3, 1]\n");
  const std::string config =
      dir.write("scitos.yaml",
                "beckon: 1\nname: scitos-interop\ndomain: " + domain +
                    "\nlinger: 0.5\ninstances:\n"
                    "  - {name: keyboard, plugin: text.console}\n"
                    "  - {name: grammar, plugin: intent.grammar, params: {grammar: " +
                    (kSourceDir / "configs" / "grammars" / "scitos.gram").string() +
                    "}}\n"
                    "  - {name: interpreter, plugin: fusion.interpreter, params: {rooms: "
                    "rooms.yaml}}\n"
                    "  - {name: base, plugin: backend.scitos, params: {speak: false}}\n")
          .string();
  Process peer({BECKON_SCITOS_PEER, "--domain", domain, "--x", "1", "--y", "2"}, dir.path());
  ASSERT_TRUE(wait_until([&] { return contains(peer.out(), "ready"); }, 30)) << peer.describe();
  Process deployment(beckon_argv({"run", config}), dir.path(), SpawnOptions{{}, true, {}});
  const auto all = [&] { return peer.describe() + deployment.describe(); };
  const auto say = [&](const std::string& sentence) { deployment.write_stdin(sentence + "\n"); };
  const auto lines_of = [](const std::string& out, const std::string& tag) {
    std::vector<std::vector<std::string>> found;
    for (const std::string& line : lines(out)) {
      std::istringstream in(line);
      std::vector<std::string> words;
      for (std::string w; in >> w;) words.push_back(w);
      if (!words.empty() && words[0] == tag) found.push_back(words);
    }
    return found;
  };

  // The stop state is latched from the start: off.
  ASSERT_TRUE(wait_until([&] { return !lines_of(peer.out(), "motor_stop").empty(); }, 30)) << all();
  EXPECT_EQ(lines_of(peer.out(), "motor_stop").front().at(2), "0");
  // A goal, once the interpreter has the peer's pose (it answers "I do not know where I am yet"
  // until then, so ask again).
  ASSERT_TRUE(wait_until(
      [&] {
        if (!lines_of(peer.out(), "goal").empty()) return true;
        say("go to the kitchen");
        return wait_until([&] { return !lines_of(peer.out(), "goal").empty(); }, 1.0);
      },
      30))
      << all();
  const auto goal = lines_of(peer.out(), "goal").front();
  EXPECT_NEAR(std::stod(goal.at(2)), 3.0, 1e-9) << all();
  EXPECT_NEAR(std::stod(goal.at(3)), 1.0, 1e-9);
  EXPECT_NEAR(std::stod(goal.at(4)), std::atan2(1.0 - 2.0, 3.0 - 1.0) * 180 / 3.14159265358979,
              0.01);
  EXPECT_EQ(goal.at(5), "map");

  say("turn your head to the left");
  ASSERT_TRUE(wait_until([&] { return !lines_of(peer.out(), "head").empty(); }, 30)) << all();
  const auto head = lines_of(peer.out(), "head").front();
  EXPECT_EQ(head.at(2), "HeadPan");
  EXPECT_EQ(head.at(3), "225");

  // The stop: latched on, and the route cancelled by a goal where the robot stands.
  say("stop");
  ASSERT_TRUE(
      wait_until([&] { return lines_of(peer.out(), "motor_stop").back().at(2) == "1"; }, 30))
      << all();
  const auto cancelled = [&] {
    for (const auto& g : lines_of(peer.out(), "goal"))
      if (std::fabs(std::stod(g.at(2)) - 1.0) < 1e-9 && std::fabs(std::stod(g.at(3)) - 2.0) < 1e-9)
        return true;
    return false;
  };
  EXPECT_TRUE(wait_until(cancelled, 30)) << "no goal at the robot's pose (1, 2): " << all();

  // A ROS 2 node that starts now still learns that the stop is on.
  Process late({BECKON_SCITOS_PEER, "--domain", domain, "--x", "1", "--y", "2"}, dir.path());
  ASSERT_TRUE(wait_until([&] { return !lines_of(late.out(), "motor_stop").empty(); }, 30))
      << late.describe();
  EXPECT_EQ(lines_of(late.out(), "motor_stop").front().at(2), "1") << late.describe();

  say("reset");
  ASSERT_TRUE(
      wait_until([&] { return lines_of(peer.out(), "motor_stop").back().at(2) == "0"; }, 30))
      << all();
  deployment.close_stdin();  // the end of typed input ends the deployment
  const auto ended = deployment.wait(30);
  ASSERT_TRUE(ended) << all();
  EXPECT_EQ(ended->code, 0) << all();
}

}  // namespace
}  // namespace beckon::itest
