#include "scenario.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <thread>

#include "beckon/audio/audio.hpp"
#include "beckon/msgs.hpp"
#include "beckon/recording/recording.hpp"
#include "beckon/skeleton/bridge.hpp"

extern char** environ;

namespace beckon::scenario {
namespace fs = std::filesystem;
using skeleton::SkeletonFrame;

namespace {

// --- reading ----------------------------------------------------------------------------

struct Where {
  std::string file;
  std::string at(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& what) const {
    throw ScenarioError(at(n) + ": " + what);
  }
};

void check_keys(const Where& w, const YAML::Node& map, const std::set<std::string>& known, const char* what) {
  if (!map.IsMap()) w.fail(map, std::string(what) + " must be a mapping");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      w.fail(kv.first, "unknown key '" + key + "' in " + what + " (known: " + list + ")");
    }
  }
}

std::string text_of(const Where& w, const YAML::Node& n, const char* what) {
  if (!n.IsScalar() || n.Scalar().empty()) w.fail(n, std::string(what) + " must be a non-empty text");
  return n.Scalar();
}

double number_of(const Where& w, const YAML::Node& n, const char* what, double lo, double hi) {
  double v = 0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    w.fail(n, std::string(what) + " must be a number");
  }
  if (!std::isfinite(v) || v < lo || v > hi)
    w.fail(n, std::string(what) + " must be from " + std::to_string(lo) + " to " + std::to_string(hi) + ", not " +
                  n.Scalar());
  return v;
}

fs::path path_of(const Where& w, const YAML::Node& n, const fs::path& dir, const char* what) {
  const fs::path p = text_of(w, n, what);
  return p.is_absolute() ? p : (dir / p).lexically_normal();
}

// inst.param=value items; relative paths in values are written relative to the scenario: they
// are made absolute, so the host (which resolves against the deployment's folder) finds the same file.
std::vector<std::string> read_sets(const Where& w, const YAML::Node& set, const fs::path& dir) {
  if (!set.IsSequence()) w.fail(set, "'set' must be a list of inst.param=value");
  std::vector<std::string> out;
  for (const auto& item : set) {
    std::string v = text_of(w, item, "a set item");
    const auto eq = v.find('='), dot = v.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq)
      w.fail(item, "'" + v + "' is not inst.param=value");
    const std::string value = v.substr(eq + 1);
    if (!value.empty() && (value.rfind("./", 0) == 0 || value.rfind("../", 0) == 0))
      v = v.substr(0, eq + 1) + (dir / value).lexically_normal().string();
    out.push_back(v);
  }
  return out;
}

Event read_event(const Where& w, const YAML::Node& n, const fs::path& dir) {
  check_keys(w, n, {"at", "say", "speech", "skeleton", "point", "hold", "down", "gesture", "variant"}, "an event");
  Event e;
  e.where = w.at(n);
  if (!n["at"]) w.fail(n, "an event needs 'at' (seconds from the start of the case)");
  e.at_s = number_of(w, n["at"], "at", 0, 600);
  int kinds = 0;
  if (const auto v = n["say"]) e.kind = Event::Kind::say, e.text = text_of(w, v, "say"), ++kinds;
  if (const auto v = n["speech"]) e.kind = Event::Kind::speech, e.file = path_of(w, v, dir, "speech"), ++kinds;
  if (const auto v = n["skeleton"]) e.kind = Event::Kind::skeleton, e.file = path_of(w, v, dir, "skeleton"), ++kinds;
  if (const auto v = n["point"]) e.kind = Event::Kind::point, e.angle_deg = number_of(w, v, "point", -180, 180), ++kinds;
  if (const auto v = n["gesture"]) {
    e.kind = Event::Kind::gesture, e.gesture = text_of(w, v, "gesture"), ++kinds;
    const auto& known = synthetic_gestures();
    if (std::find(known.begin(), known.end(), e.gesture) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      w.fail(v, "no synthetic gesture '" + e.gesture + "' (there are: " + list + ")");
    }
  }
  if (kinds != 1) w.fail(n, "an event has exactly one of say, speech, skeleton, point, gesture");
  if (const auto v = n["variant"]) {
    if (e.kind != Event::Kind::gesture) w.fail(v, "'variant' belongs to a gesture event");
    e.variant = int(number_of(w, v, "variant", 0, 1000));
  }
  if (const auto v = n["hold"]) {
    if (e.kind != Event::Kind::point) w.fail(v, "'hold' belongs to a point event");
    e.hold_s = number_of(w, v, "hold", 0, 30);
  }
  if (const auto v = n["down"]) {
    if (e.kind != Event::Kind::point) w.fail(v, "'down' belongs to a point event");
    e.down_deg = number_of(w, v, "down", -80, 80);
  }
  return e;
}

ExpectedCommand read_expected(const Where& w, const YAML::Node& n) {
  check_keys(w, n, {"action", "angle", "distance", "angle_tolerance", "distance_tolerance", "modalities", "slots"},
             "an expected command");
  ExpectedCommand c;
  if (!n["action"]) w.fail(n, "an expected command needs 'action'");
  c.action = text_of(w, n["action"], "action");
  if (const auto v = n["angle"]) c.angle_deg = number_of(w, v, "angle", -180, 180);
  if (const auto v = n["distance"]) c.distance_m = number_of(w, v, "distance", 0, 100);
  if (const auto v = n["angle_tolerance"]) c.angle_tolerance_deg = number_of(w, v, "angle_tolerance", 0, 180);
  if (const auto v = n["distance_tolerance"]) c.distance_tolerance_m = number_of(w, v, "distance_tolerance", 0, 100);
  if (const auto v = n["modalities"]) {
    if (!v.IsSequence() || v.size() == 0) w.fail(v, "'modalities' must be a list (speech, text, gesture, pointing, direction)");
    for (const auto& m : v) c.modalities.push_back(text_of(w, m, "a modality"));
    std::sort(c.modalities.begin(), c.modalities.end());
  }
  if (const auto v = n["slots"]) {
    if (!v.IsMap() || v.size() == 0) w.fail(v, "'slots' must be a mapping of slot names to numbers ({degrees: 50})");
    for (const auto& kv : v) c.numbers[text_of(w, kv.first, "a slot name")] = number_of(w, kv.second, "a slot", -1e9, 1e9);
  }
  return c;
}

Case read_case(const Where& w, const YAML::Node& n, const fs::path& dir, bool own_inputs) {
  check_keys(w, n, {"name", "group", "person", "events", "set", "expect", "winner", "pose"}, "a case");
  Case c;
  c.where = w.at(n);
  if (!n["name"]) w.fail(n, "a case needs a 'name'");
  c.name = text_of(w, n["name"], "name");
  if (const auto v = n["group"]) c.group = text_of(w, v, "group");
  if (const auto v = n["person"]) c.person = path_of(w, v, dir, "person");
  if (const auto v = n["set"]) c.set = read_sets(w, v, dir);
  const YAML::Node events = n["events"];
  if (own_inputs) {
    if (events) w.fail(events, "with 'inputs: none' the deployment makes its own input: a case has no 'events'");
  } else {
    if (!events || !events.IsSequence() || events.size() == 0) w.fail(n, "a case needs a list of 'events'");
    for (const auto& e : events) c.events.push_back(read_event(w, e, dir));
  }
  const YAML::Node expect = n["expect"], winner = n["winner"];
  if (bool(expect) == bool(winner))
    w.fail(n, "a case needs either 'expect' (the commands, [] for none) or 'winner' (a conflict)");
  if (expect) {
    if (!expect.IsSequence()) w.fail(expect, "'expect' must be a list of commands ([] for none)");
    for (const auto& e : expect) c.expect.push_back(read_expected(w, e));
  } else {
    check_keys(w, winner, {"speech", "gesture", "tie_margin"}, "'winner'");
    if (!winner["speech"] || !winner["gesture"]) w.fail(winner, "'winner' needs the 'speech' and 'gesture' commands");
    ExpectedWinner x;
    x.speech = text_of(w, winner["speech"], "speech");
    x.gesture = text_of(w, winner["gesture"], "gesture");
    if (x.speech == x.gesture) w.fail(winner, "a conflict needs two different commands");
    if (const auto v = winner["tie_margin"]) x.tie_margin = number_of(w, v, "tie_margin", 0, 1);
    c.winner = x;
  }
  if (const auto p = n["pose"]) {
    check_keys(w, p, {"x", "y", "yaw", "tolerance", "yaw_tolerance"}, "'pose'");
    ExpectedPose x;
    if (const auto v = p["x"]) x.x = number_of(w, v, "x", -1e4, 1e4);
    if (const auto v = p["y"]) x.y = number_of(w, v, "y", -1e4, 1e4);
    if (const auto v = p["yaw"]) x.yaw_deg = number_of(w, v, "yaw", -180, 180);
    if (const auto v = p["tolerance"]) x.tolerance_m = number_of(w, v, "tolerance", 0, 100);
    if (const auto v = p["yaw_tolerance"]) x.yaw_tolerance_deg = number_of(w, v, "yaw_tolerance", 0, 180);
    c.pose = x;
  }
  return c;
}

}  // namespace

Scenario read_scenario(const fs::path& file) {
  const Where w{file.string()};
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw ScenarioError(file.string() + ": cannot read the scenario file");
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(file.string() + ":" + std::to_string(e.mark.line + 1) + ":" +
                        std::to_string(e.mark.column + 1) + ": YAML: " + e.msg);
  }
  if (!root.IsMap()) throw ScenarioError(file.string() + ": a scenario is a YAML mapping (beckon-scenario: 1, ...)");
  check_keys(w, root, {"beckon-scenario", "deployment", "inputs", "clock", "topics", "set", "tail", "world", "cases"},
             "a scenario");
  if (!root["beckon-scenario"] || root["beckon-scenario"].Scalar() != "1")
    throw ScenarioError(file.string() + ":1:1: a scenario starts with 'beckon-scenario: 1'");
  const fs::path dir = file.parent_path();
  Scenario s;
  s.file = file;
  if (!root["deployment"]) w.fail(root, "a scenario needs 'deployment' (the config to run)");
  s.deployment = path_of(w, root["deployment"], dir, "deployment");
  if (!fs::is_regular_file(s.deployment))
    w.fail(root["deployment"], "deployment '" + s.deployment.string() + "' is not a file");
  if (const auto in = root["inputs"]; in && in.IsScalar() && in.Scalar() == "none") {
    s.own_inputs = true;
  } else if (in) {
    check_keys(w, in, {"audio", "skeleton"}, "'inputs' (or 'inputs: none')");
    if (in["audio"]) s.audio_instance = text_of(w, in["audio"], "audio");
    if (in["skeleton"]) s.skeleton_instance = text_of(w, in["skeleton"], "skeleton");
  }
  if (const auto v = root["clock"]) {
    s.clock = text_of(w, v, "clock");
    if (s.clock != "replay" && s.clock != "realtime") w.fail(v, "clock is replay or realtime, not '" + s.clock + "'");
  }
  if (const auto t = root["topics"]) {
    check_keys(w, t, {"command", "intent", "gesture", "odometry"}, "'topics'");
    if (t["command"]) s.command_topic = text_of(w, t["command"], "command");
    if (t["intent"]) s.intent_topic = text_of(w, t["intent"], "intent");
    if (t["gesture"]) s.gesture_topic = text_of(w, t["gesture"], "gesture");
    if (t["odometry"]) s.odometry_topic = text_of(w, t["odometry"], "odometry");
  }
  if (const auto set = root["set"]) s.set = read_sets(w, set, dir);
  if (const auto v = root["tail"]) s.tail_s = number_of(w, v, "tail", 0, 60);
  if (const auto v = root["world"]) s.world = path_of(w, v, dir, "world");
  const YAML::Node cases = root["cases"];
  if (!cases || !cases.IsSequence() || cases.size() == 0) w.fail(root, "a scenario needs a list of 'cases'");
  std::set<std::string> names;
  for (const auto& c : cases) {
    s.cases.push_back(read_case(w, c, dir, s.own_inputs));
    if (!names.insert(s.cases.back().name).second) w.fail(c, "two cases are named '" + s.cases.back().name + "'");
  }
  return s;
}

int run_program(const std::vector<std::string>& args, const fs::path& log, const std::vector<std::string>& env,
                double timeout_s) {
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e) {
    const std::string_view entry(*e);
    const bool replaced = std::any_of(env.begin(), env.end(), [&](const std::string& set) {
      const auto eq = set.find('=');
      return entry.substr(0, entry.find('=')) == std::string_view(set).substr(0, eq);
    });
    if (!replaced) env_text.emplace_back(entry);
  }
  env_text.insert(env_text.end(), env.begin(), env.end());
  std::vector<char*> envp, argv;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -2;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, timeout_s > 0 ? WNOHANG : 0);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) return -2;
    if (timeout_s > 0 && std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    if (done == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// --- the skeleton track -----------------------------------------------------------------

SkeletonFrame standing_pose() {
  using namespace skeleton;
  // (y, z) of each joint in MSR order, metres; x = 2.5 m ahead of the sensor. The person faces
  // the sensor, so its left side is on the sensor's right (negative y).
  static constexpr float kYz[joint_count][2] = {
      {-0.18f, 0.38f}, {0.18f, 0.38f},   {0, 0.4f},          {0, 0.2f},         {-0.1f, -0.02f},
      {0.1f, -0.02f},  {0, 0},           {-0.18f, 0.1f},     {0.18f, 0.1f},     {-0.18f, -0.15f},
      {0.18f, -0.15f}, {-0.18f, -0.23f}, {0.18f, -0.23f},    {-0.1f, -0.45f},   {0.1f, -0.45f},
      {-0.1f, -0.85f}, {0.1f, -0.85f},   {-0.1f, -0.9f},     {0.1f, -0.9f},     {0, 0.65f}};
  SkeletonFrame f{};
  for (int j = 0; j < joint_count; ++j) f[j] = {2.5f, kYz[j][0], kYz[j][1] + 1.0f, 1.0f};
  return f;
}

SkeletonFrame pointing_pose(const SkeletonFrame& body, double angle_deg, double amount, double down_deg) {
  using namespace skeleton;
  // A negative angle (to the sensor's left, +y) is pointed with the person's right arm.
  const bool right = angle_deg < 0;
  const MsrJoint shoulder = right ? right_shoulder : left_shoulder, elbow = right ? right_elbow : left_elbow,
                 wrist = right ? right_wrist : left_wrist, hand = right ? right_hand : left_hand;
  const double a = angle_deg * std::numbers::pi / 180, down = down_deg * std::numbers::pi / 180;
  // angle = -atan2(v_y, v_x) on the ground (gesture.pointing), the arm down_deg below horizontal.
  const double px = std::cos(a) * std::cos(down), py = -std::sin(a) * std::cos(down), pz = -std::sin(down);
  const double t = std::clamp(amount, 0.0, 1.0);
  // Between hanging (0, 0, -1) and the pointing direction; normalised so the arm keeps its length.
  double dx = t * px, dy = t * py, dz = t * pz - (1 - t);
  const double n = std::sqrt(dx * dx + dy * dy + dz * dz);
  dx /= n, dy /= n, dz /= n;
  SkeletonFrame f = body;
  const JointSample s = body[shoulder];
  const auto along = [&](double length) {
    return JointSample{float(s.x + dx * length), float(s.y + dy * length), float(s.z + dz * length), 1.0f};
  };
  f[elbow] = along(0.28);
  f[wrist] = along(0.52);
  f[hand] = along(0.60);
  return f;
}

// --- synthetic gestures -----------------------------------------------------------------

const std::vector<std::string>& synthetic_gestures() {
  static const std::vector<std::string> labels = {"high_arm_wave", "forward_punch", "horizontal_arm_wave",
                                                  "side_boxing"};
  return labels;
}

namespace {

struct Vec {
  double x = 0, y = 0, z = 0;
  Vec operator+(const Vec& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec operator-(const Vec& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec operator*(double k) const { return {x * k, y * k, z * k}; }
  double norm() const { return std::sqrt(x * x + y * y + z * z); }
};
Vec vec(const skeleton::JointSample& j) { return {j.x, j.y, j.z}; }
skeleton::JointSample joint(const Vec& v) { return {float(v.x), float(v.y), float(v.z), 1.0f}; }

// Puts one arm's elbow, wrist and hand so the hand is at `hand` (relative to the shoulder): a
// two-link arm (0.28 m + 0.32 m) whose elbow bends downwards and outwards.
void place_arm(SkeletonFrame& f, bool right, const Vec& hand) {
  using namespace skeleton;
  const MsrJoint s = right ? right_shoulder : left_shoulder;
  const Vec shoulder = vec(f[s]);
  constexpr double upper = 0.28, fore = 0.32;
  Vec h = hand;
  const double reach = std::min(h.norm(), upper + fore - 1e-3);
  h = h * (reach / std::max(h.norm(), 1e-9));
  // Elbow: on the circle of points upper from the shoulder and fore from the hand, towards the
  // bend direction (down and to the arm's own side).
  const double a = (upper * upper - fore * fore + reach * reach) / (2 * reach);
  const double r = std::sqrt(std::max(0.0, upper * upper - a * a));
  const Vec axis = h * (1 / reach);
  Vec bend{0, right ? 0.4 : -0.4, -1};
  const double along = bend.x * axis.x + bend.y * axis.y + bend.z * axis.z;
  bend = bend - axis * along;
  bend = bend * (1 / std::max(bend.norm(), 1e-9));
  const Vec elbow = axis * a + bend * r;
  f[right ? right_elbow : left_elbow] = joint(shoulder + elbow);
  f[right ? right_wrist : left_wrist] = joint(shoulder + elbow + (h - elbow) * 0.85);
  f[right ? right_hand : left_hand] = joint(shoulder + h);
}

// Smooth 0..1 over a phase.
double ease(double u) { return 0.5 - 0.5 * std::cos(std::numbers::pi * std::clamp(u, 0.0, 1.0)); }
Vec mix(const Vec& a, const Vec& b, double u) { return a + (b - a) * ease(u); }

}  // namespace

std::vector<SkeletonFrame> synthetic_gesture(const std::string& label, const SkeletonFrame& body, int variant) {
  // Variants: speed and size from short fixed cycles, jitter from a small linear congruential
  // generator, so every run makes the same frames.
  static constexpr double kSpeed[] = {1.0, 0.85, 1.2, 0.92, 1.1, 0.8, 1.15, 0.95};
  static constexpr double kSize[] = {1.0, 1.15, 0.9, 1.05, 0.95, 1.1, 0.85, 1.0};
  const double speed = kSpeed[variant % 8], size = kSize[(variant / 2 + variant) % 8];
  std::uint32_t seed = 2654435761u * std::uint32_t(variant + 1);
  const auto jitter = [&] {
    seed = seed * 1664525u + 1013904223u;
    return (double(seed >> 8) / double(1u << 24) - 0.5) * 0.02;  // +-1 cm
  };
  const Vec rest{0, 0, -0.6};
  const bool right = label != "side_boxing";
  double duration = 0;
  std::function<Vec(double)> hand;  // u = 0..1 over the gesture -> hand relative to the shoulder
  if (label == "high_arm_wave") {
    duration = 2.4;
    const Vec up{-0.05, 0.1, 0.5};
    hand = [=](double u) {
      if (u < 0.25) return mix(rest, up, u / 0.25);
      if (u > 0.75) return mix(up, rest, (u - 0.75) / 0.25);
      return up + Vec{0, 0.18 * size * std::sin(2 * std::numbers::pi * 2 * (u - 0.25) / 0.5), 0};
    };
  } else if (label == "forward_punch") {
    duration = 1.6;
    const Vec guard{-0.15, 0.02, -0.1}, out{-0.58 * std::min(size, 1.0), 0, 0.02};
    hand = [=](double u) {
      if (u < 0.3) return mix(rest, guard, u / 0.3);
      if (u < 0.5) return mix(guard, out, (u - 0.3) / 0.2);
      if (u < 0.7) return mix(out, guard, (u - 0.5) / 0.2);
      return mix(guard, rest, (u - 0.7) / 0.3);
    };
  } else if (label == "horizontal_arm_wave") {
    duration = 2.4;
    const Vec front{-0.52, 0, 0};
    hand = [=](double u) {
      if (u < 0.25) return mix(rest, front, u / 0.25);
      if (u > 0.75) return mix(front, rest, (u - 0.75) / 0.25);
      return front + Vec{0, 0.25 * size * std::sin(2 * std::numbers::pi * 2 * (u - 0.25) / 0.5), 0};
    };
  } else if (label == "side_boxing") {
    duration = 1.6;
    const Vec guard{-0.15, -0.02, -0.1}, out{-0.1, -0.56 * std::min(size, 1.0), 0.02};
    hand = [=](double u) {
      if (u < 0.3) return mix(rest, guard, u / 0.3);
      if (u < 0.5) return mix(guard, out, (u - 0.3) / 0.2);
      if (u < 0.7) return mix(out, guard, (u - 0.5) / 0.2);
      return mix(guard, rest, (u - 0.7) / 0.3);
    };
  } else {
    throw ScenarioError("no synthetic gesture '" + label + "'");
  }
  duration *= speed;
  std::vector<SkeletonFrame> frames;
  const int count = int(std::ceil(duration * kSkeletonRate));
  for (int i = 0; i <= count; ++i) {
    SkeletonFrame f = body;
    place_arm(f, right, hand(std::min(1.0, i / (duration * kSkeletonRate))) + Vec{jitter(), jitter(), jitter()});
    frames.push_back(f);
  }
  frames.push_back(body);
  return frames;
}

namespace {

struct TimedFrame {
  double t_s;
  SkeletonFrame frame;
  std::string clip_id, label;  // frames of a clip or synthetic gesture; empty in between
  bool end_of_clip = false;
};

std::vector<TimedFrame> clip_frames(const Event& e) {
  std::vector<TimedFrame> out;
  try {
    if (e.file.extension() == ".jsonl") {
      const auto recorded = skeleton::recorded_skeletons(e.file);
      for (const auto& [frame, t] : recorded) out.push_back({(t - recorded.front().second) * 1e-9, frame, "", "", false});
    } else {
      const skeleton::MsrClip clip = skeleton::read_msr_clip(e.file);
      for (std::size_t i = 0; i < clip.frames.size(); ++i)
        out.push_back({double(i) / kSkeletonRate, clip.frames[i], "", "", false});
    }
  } catch (const std::exception& x) {
    throw ScenarioError(e.where + ": skeleton: " + x.what());
  }
  if (out.empty()) throw ScenarioError(e.where + ": skeleton '" + e.file.string() + "' has no frames");
  return out;
}

std::vector<TimedFrame> point_frames(const Event& e, const SkeletonFrame& body) {
  constexpr double kRaise = 0.4;  // s from rest to pointing, and back
  std::vector<TimedFrame> out;
  const double total = 2 * kRaise + e.hold_s;
  const int count = int(std::ceil(total * kSkeletonRate - 1e-9));
  for (int i = 0; i < count; ++i) {
    const double t = i / kSkeletonRate;
    const double amount = t < kRaise ? t / kRaise : t > kRaise + e.hold_s ? (total - t) / kRaise : 1.0;
    out.push_back({t, pointing_pose(body, e.angle_deg, amount, e.down_deg), "", "", false});
  }
  out.push_back({count / kSkeletonRate, body, "", "", false});  // back in the pose it started from
  return out;
}

audio::Pcm16 speech_of(const Event& e, const fs::path& dir, int index) {
  try {
    audio::Pcm16 pcm;
    if (e.kind == Event::Kind::say) {
      const fs::path wav = dir / ("say" + std::to_string(index) + ".wav");
      // en-us at 150 words per minute: the voice pocketsphinx's en-us model hears best.
      if (run_program({"espeak-ng", "-v", "en-us", "-s", "150", "-w", wav.string(), "--", e.text}, dir / "espeak.log",
                      {}, 60) != 0)
        throw ScenarioError(e.where + ": espeak-ng could not speak '" + e.text + "' (is espeak-ng installed?)");
      pcm = audio::read_sound(wav);
    } else {
      pcm = audio::read_audio_file(e.file);
    }
    return audio::resample(audio::downmix_to_mono(pcm), kAudioRate);
  } catch (const audio::AudioError& x) {
    throw ScenarioError(e.where + ": speech: " + x.what());
  }
}


}  // namespace

namespace {

// One case's input before it is written: speech clips at their times and the skeleton frames.
struct CaseTrack {
  std::vector<std::pair<double, audio::Pcm16>> speech;
  std::vector<TimedFrame> frames;
  double duration_s = 0;
};

CaseTrack build_track(const Case& c, double tail_s, const fs::path& dir) {
  fs::create_directories(dir);
  std::vector<std::pair<double, audio::Pcm16>> speech;
  std::vector<const Event*> moves;  // skeleton events, sorted by start below
  double end = 0;
  for (std::size_t i = 0; i < c.events.size(); ++i) {
    const Event& e = c.events[i];
    if (e.kind == Event::Kind::say || e.kind == Event::Kind::speech) {
      speech.emplace_back(e.at_s, speech_of(e, dir, int(i)));
      end = std::max(end, e.at_s + speech.back().second.duration_s());
    } else {
      moves.push_back(&e);
    }
  }
  std::stable_sort(moves.begin(), moves.end(), [](const Event* a, const Event* b) { return a->at_s < b->at_s; });

  // The person is there from the start: the case's body, else the first clip's first frame.
  SkeletonFrame body = standing_pose();
  if (!c.person.empty()) {
    Event person;
    person.kind = Event::Kind::skeleton;
    person.file = c.person;
    person.where = c.where + ": person";
    body = clip_frames(person).front().frame;
  } else if (!moves.empty() && moves.front()->kind == Event::Kind::skeleton) {
    body = clip_frames(*moves.front()).front().frame;
  }
  std::vector<TimedFrame> timeline;
  const auto hold_until = [&](double until) {
    double t = timeline.empty() ? 0.0 : timeline.back().t_s + 1 / kSkeletonRate;
    for (; t < until - 1e-9; t += 1 / kSkeletonRate) timeline.push_back({t, body, "", "", false});
  };
  for (const Event* e : moves) {
    if (!timeline.empty() && e->at_s < timeline.back().t_s - 1e-9)
      throw ScenarioError(e->where + ": this skeleton event starts before the previous one ended (at " +
                          std::to_string(timeline.back().t_s) + " s)");
    // Frames stay on the 15 Hz grid: the event starts on the first frame time at or after `at`.
    const double start = std::ceil(e->at_s * kSkeletonRate - 1e-6) / kSkeletonRate;
    hold_until(start);
    std::vector<TimedFrame> frames;
    if (e->kind == Event::Kind::point) {
      frames = point_frames(*e, body);
    } else if (e->kind == Event::Kind::gesture) {
      const auto made = synthetic_gesture(e->gesture, body, e->variant);
      for (std::size_t i = 0; i < made.size(); ++i) frames.push_back({double(i) / kSkeletonRate, made[i], "", "", false});
    } else {
      frames = clip_frames(*e);
    }
    // Clips and synthetic gestures are marked as clips (gesture.dtw's `segmentation: clips`
    // then takes each as one gesture, as a pre-segmented set is meant to be read).
    const bool is_clip = e->kind == Event::Kind::skeleton || e->kind == Event::Kind::gesture;
    const std::string clip_id = e->kind == Event::Kind::gesture ? "synthetic " + e->gesture : e->file.filename().string();
    std::string label = e->kind == Event::Kind::gesture ? e->gesture : "";
    if (const auto m = skeleton::parse_msr_name(e->file); m && e->kind == Event::Kind::skeleton)
      label = skeleton::msr_action_name(m->action);
    for (std::size_t i = 0; i < frames.size(); ++i)
      timeline.push_back({start + frames[i].t_s, frames[i].frame, is_clip ? clip_id : "", is_clip ? label : "",
                          is_clip && i + 1 == frames.size()});
    body = frames.back().frame;  // the person stays in the clip's last pose
    end = std::max(end, timeline.back().t_s);
  }
  CaseTrack track;
  track.duration_s = end + tail_s;
  hold_until(track.duration_s);
  track.speech = std::move(speech);
  track.frames = std::move(timeline);
  return track;
}

// The cases one after another, case i from starts[i]; between them the last pose is held.
Tracks write_files(const std::vector<CaseTrack>& cases, const std::vector<double>& starts, const fs::path& dir) {
  fs::create_directories(dir);
  Tracks tracks;
  tracks.duration_s = starts.back() + cases.back().duration_s;
  std::vector<std::int16_t> samples(static_cast<std::size_t>(std::ceil(tracks.duration_s * kAudioRate)), 0);
  std::vector<TimedFrame> timeline;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    for (const auto& [at, pcm] : cases[i].speech) {
      const auto offset = static_cast<std::size_t>(std::llround((starts[i] + at) * kAudioRate));
      for (std::size_t k = 0; k < pcm.samples.size() && offset + k < samples.size(); ++k)
        samples[offset + k] = static_cast<std::int16_t>(
            std::clamp(int(samples[offset + k]) + int(pcm.samples[k]), -32768, 32767));  // overlapping speech adds
    }
    if (!timeline.empty())
      for (double t = timeline.back().t_s + 1 / kSkeletonRate; t < starts[i] - 1e-9; t += 1 / kSkeletonRate)
        timeline.push_back({t, timeline.back().frame, "", "", false});
    for (TimedFrame f : cases[i].frames) {
      f.t_s += starts[i];
      timeline.push_back(std::move(f));
    }
  }
  tracks.audio = dir / "audio.wav";
  try {
    audio::write_wav(tracks.audio, {kAudioRate, 1, std::move(samples)});
  } catch (const audio::AudioError& e) {
    throw ScenarioError(std::string("the audio track: ") + e.what());
  }

  tracks.skeleton = dir / "skeleton.jsonl";
  std::ofstream out(tracks.skeleton);
  const std::string topic = "humans/bodies/skeleton", type{MsgTraits<beckon_msg_Skeleton>::name};
  out << recording::header_line({{topic, type, false, false}}) << "\n";
  for (std::size_t k = 0; k < timeline.size(); ++k) {
    Sample<beckon_msg_Skeleton> msg;
    const auto ns = static_cast<std::int64_t>(std::llround(timeline[k].t_s * 1e9));
    set_stamp(msg->header, ns, "kinect");
    assign(msg->body_id, "body1");
    assign(msg->source, "scenario");
    assign(msg->clip_id, timeline[k].clip_id);
    assign(msg->label, timeline[k].label);
    msg->end_of_clip = timeline[k].end_of_clip;
    msg->frame_index = k;
    skeleton::fill_joints(*msg, timeline[k].frame);
    out << recording::sample_line(ns, topic, type, type_support_of<beckon_msg_Skeleton>().to_json(msg.get())) << "\n";
  }
  if (!out) throw ScenarioError(tracks.skeleton.string() + ": cannot write the skeleton track");
  return tracks;
}

}  // namespace

Tracks write_tracks(const Case& c, double tail_s, const fs::path& dir) {
  return write_files({build_track(c, tail_s, dir)}, {0.0}, dir);
}

Session write_session(const Scenario& s, double gap_s, const fs::path& dir) {
  std::vector<CaseTrack> cases;
  Session session;
  double t = 0;
  for (const Case& c : s.cases) {
    cases.push_back(build_track(c, s.tail_s, dir));
    // On the frame grid, so every case's frames keep their own timing.
    t = std::ceil(t * kSkeletonRate - 1e-6) / kSkeletonRate;
    session.starts.push_back(t);
    t += cases.back().duration_s + gap_s;
  }
  session.tracks = write_files(cases, session.starts, dir);
  return session;
}

// --- checking ---------------------------------------------------------------------------

namespace {

std::optional<double> number_slot(const Json& slots, std::string_view key) {
  for (const Json& kv : json::to_array(slots)) {
    if (json::to_string(json::at(kv, "key")) != key) continue;
    const std::string& text = json::to_string(json::at(kv, "value"));
    char* stop = nullptr;
    const double v = std::strtod(text.c_str(), &stop);
    if (stop == text.c_str() || *stop != '\0' || !std::isfinite(v)) return std::nullopt;
    return v;
  }
  return std::nullopt;
}

std::string fixed(double v, int digits) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << v;
  return out.str();
}

bool is_speech(const std::string& modality) { return modality == "speech" || modality == "text"; }

}  // namespace

Observed read_bus_log(const Scenario& s, const fs::path& bus_log) {
  Observed o;
  recording::Reader reader(bus_log);
  const std::string intent_type{MsgTraits<beckon_msg_Intent>::name}, gesture_type{MsgTraits<beckon_msg_Gesture>::name},
      flat_odometry_type{MsgTraits<beckon_msg_Odometry>::name};
  while (const auto sample = reader.next()) {
    const Json& d = sample->data;
    if (sample->topic == s.command_topic && sample->type == intent_type) {
      Command c;
      c.t_s = double(sample->t_ns) * 1e-9;
      c.action = json::to_string(json::at(d, "action"));
      c.angle_deg = number_slot(json::at(d, "slots"), "angle");
      c.distance_m = number_slot(json::at(d, "slots"), "distance");
      c.confidence = json::to_double(json::at(d, "confidence"));
      for (const Json& m : json::to_array(json::at(d, "modalities"))) c.modalities.push_back(json::to_string(m));
      for (const Json& kv : json::to_array(json::at(d, "slots")))
        c.slots[json::to_string(json::at(kv, "key"))] = json::to_string(json::at(kv, "value"));
      c.text = json::to_string(json::at(d, "text"));
      if (c.text == "keep-alive" && !o.commands.empty() && o.commands.back().action == c.action) continue;
      o.commands.push_back(std::move(c));
    } else if (sample->topic == s.intent_topic && sample->type == intent_type) {
      const double confidence = json::to_double(json::at(d, "confidence"));
      o.heard.push_back(json::to_string(json::at(d, "action")) + " '" + json::to_string(json::at(d, "text")) + "' (" + fixed(confidence, 2) + ")");
      o.heard_at.push_back({double(sample->t_ns) * 1e-9, confidence});
      o.best_intent_confidence = std::max(o.best_intent_confidence, confidence);
    } else if (sample->topic == s.gesture_topic && sample->type == gesture_type) {
      const double confidence = json::to_double(json::at(d, "confidence"));
      if (json::to_bool(json::at(d, "rejected"))) {
        o.seen.push_back("rejected: " + json::to_string(json::at(d, "reason")));
        o.seen_at.push_back({double(sample->t_ns) * 1e-9, -1});
      } else {
        o.seen.push_back(json::to_string(json::at(d, "label")) + " (" + fixed(confidence, 2) + ")");
        o.seen_at.push_back({double(sample->t_ns) * 1e-9, confidence});
        o.best_gesture_confidence = std::max(o.best_gesture_confidence, confidence);
      }
    } else if (sample->topic == s.odometry_topic && sample->type == flat_odometry_type) {
      o.x = json::to_double(json::at(d, "x"));
      o.y = json::to_double(json::at(d, "y"));
      const double yaw = json::to_double(json::at(d, "yaw"));
      o.yaw_deg = yaw * 180 / std::numbers::pi;
      o.path.push_back({double(sample->t_ns) * 1e-9, *o.x, *o.y, yaw});
    } else if (sample->topic == s.odometry_topic) {  // nav_msgs/Odometry
      const Json& pose = json::at(json::at(d, "pose"), "pose");
      const Json& q = json::at(pose, "orientation");
      const double qx = json::to_double(json::at(q, "x")), qy = json::to_double(json::at(q, "y")), qz = json::to_double(json::at(q, "z")),
                   qw = json::to_double(json::at(q, "w"));
      o.x = json::to_double(json::at(json::at(pose, "position"), "x"));
      o.y = json::to_double(json::at(json::at(pose, "position"), "y"));
      const double yaw = std::atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz));
      o.yaw_deg = yaw * 180 / std::numbers::pi;
      o.path.push_back({double(sample->t_ns) * 1e-9, *o.x, *o.y, yaw});
    }
  }
  return o;
}

Observed slice(const Observed& o, double from_s, double to_s) {
  Observed out;
  const auto inside = [&](double t) { return t >= from_s && t < to_s; };
  for (const Command& c : o.commands)
    if (inside(c.t_s)) out.commands.push_back(c);
  for (std::size_t i = 0; i < o.heard.size(); ++i)
    if (inside(o.heard_at[i].t_s)) {
      out.heard.push_back(o.heard[i]);
      out.heard_at.push_back(o.heard_at[i]);
      out.best_intent_confidence = std::max(out.best_intent_confidence, o.heard_at[i].confidence);
    }
  for (std::size_t i = 0; i < o.seen.size(); ++i)
    if (inside(o.seen_at[i].t_s)) {
      out.seen.push_back(o.seen[i]);
      out.seen_at.push_back(o.seen_at[i]);
      out.best_gesture_confidence = std::max(out.best_gesture_confidence, o.seen_at[i].confidence);
    }
  for (const auto& p : o.path)
    if (inside(p.t_s)) out.path.push_back(p);
  if (!out.path.empty()) {
    out.x = out.path.back().x, out.y = out.path.back().y;
    out.yaw_deg = out.path.back().yaw_rad * 180 / std::numbers::pi;
  }
  return out;
}

std::string describe(const Command& c) {
  std::string out = c.action;
  if (c.angle_deg) out += " angle=" + fixed(*c.angle_deg, 1);
  if (c.distance_m) out += " distance=" + fixed(*c.distance_m, 2);
  for (const auto& [key, value] : c.slots)
    if (key != "angle" && key != "distance") out += " " + key + "=" + value;
  out += " (" + fixed(c.confidence, 2) + ", ";
  for (std::size_t i = 0; i < c.modalities.size(); ++i) out += (i ? "+" : "") + c.modalities[i];
  return out + ")";
}

Verdict judge(const Case& c, const Observed& o) {
  Verdict v;
  const auto problem = [&](std::string p) { v.problems.push_back(std::move(p)); };
  if (c.winner) {
    const ExpectedWinner& w = *c.winner;
    if (o.commands.size() != 1) {
      problem("expected one command (" + w.speech + " or " + w.gesture + "), got " + std::to_string(o.commands.size()));
    } else {
      const Command& got = o.commands.front();
      const bool by_gesture = got.modalities.size() == 1 && got.modalities[0] == "gesture";
      const bool by_speech = got.modalities.size() == 1 && is_speech(got.modalities[0]);
      if (!by_gesture && !by_speech)
        problem("expected one modality to win, got " + describe(got));
      else if (got.action != (by_gesture ? w.gesture : w.speech))
        problem("the " + std::string(by_gesture ? "gesture" : "speech") + " should have meant " +
                (by_gesture ? w.gesture : w.speech) + ", got " + describe(got));
      else if (o.best_intent_confidence >= 0 && o.best_gesture_confidence >= 0 &&
               std::abs(o.best_intent_confidence - o.best_gesture_confidence) > w.tie_margin &&
               by_gesture != (o.best_gesture_confidence > o.best_intent_confidence))
        problem("the less confident modality won: speech " + fixed(o.best_intent_confidence, 2) + ", gesture " +
                fixed(o.best_gesture_confidence, 2) + ", executed " + describe(got));
    }
  } else {
    for (std::size_t i = 0; i < std::max(c.expect.size(), o.commands.size()); ++i) {
      if (i >= o.commands.size()) {
        problem("missing command " + std::to_string(i + 1) + ": " + c.expect[i].action);
        continue;
      }
      const Command& got = o.commands[i];
      if (i >= c.expect.size()) {
        problem("unexpected command " + std::to_string(i + 1) + ": " + describe(got));
        continue;
      }
      const ExpectedCommand& want = c.expect[i];
      if (got.action != want.action) {
        problem("command " + std::to_string(i + 1) + ": expected " + want.action + ", got " + describe(got));
        continue;
      }
      if (want.angle_deg && (!got.angle_deg || std::abs(*got.angle_deg - *want.angle_deg) > want.angle_tolerance_deg))
        problem("command " + std::to_string(i + 1) + ": expected angle " + fixed(*want.angle_deg, 1) + " +- " +
                fixed(want.angle_tolerance_deg, 1) + ", got " + describe(got));
      if (!want.modalities.empty()) {
        auto have = got.modalities;
        std::sort(have.begin(), have.end());
        if (have != want.modalities) {
          std::string list;
          for (const auto& m : want.modalities) list += (list.empty() ? "" : "+") + m;
          problem("command " + std::to_string(i + 1) + ": expected it from " + list + ", got " + describe(got));
        }
      }
      if (want.distance_m &&
          (!got.distance_m || std::abs(*got.distance_m - *want.distance_m) > want.distance_tolerance_m))
        problem("command " + std::to_string(i + 1) + ": expected distance " + fixed(*want.distance_m, 2) + ", got " +
                describe(got));
      for (const auto& [slot, number] : want.numbers) {
        const auto have = got.slots.find(slot);
        char* stop = nullptr;
        const double value = have == got.slots.end() ? NAN : std::strtod(have->second.c_str(), &stop);
        if (!std::isfinite(value) || *stop != '\0' || std::abs(value - number) > 1e-6)
          problem("command " + std::to_string(i + 1) + ": expected " + slot + "=" + fixed(number, 1) + ", got " + describe(got));
      }
    }
  }
  if (c.pose) {
    const ExpectedPose& p = *c.pose;
    if (!o.x) {
      problem("no odometry to check the pose against");
    } else {
      const auto pose = "x=" + fixed(*o.x, 3) + " y=" + fixed(*o.y, 3) + " yaw=" + fixed(*o.yaw_deg, 1);
      if (p.x && std::abs(*o.x - *p.x) > p.tolerance_m) problem("final x " + fixed(*p.x, 3) + " expected: " + pose);
      if (p.y && std::abs(*o.y - *p.y) > p.tolerance_m) problem("final y " + fixed(*p.y, 3) + " expected: " + pose);
      if (p.yaw_deg) {
        const double d = std::remainder(*o.yaw_deg - *p.yaw_deg, 360.0);
        if (std::abs(d) > p.yaw_tolerance_deg) problem("final yaw " + fixed(*p.yaw_deg, 1) + " expected: " + pose);
      }
    }
  }
  v.pass = v.problems.empty();
  return v;
}

}  // namespace beckon::scenario
