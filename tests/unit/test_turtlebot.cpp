// backend.turtlebot in-process, on the real bus, against backend.diffdrive_sim: the simulator reads
// the backend's rt/cmd_vel Twists and publishes the rt/odom that closes its loop, exactly as a
// TurtleBot would. Every test watches the velocity on the wire with its own DDS reader and the
// simulated robot's pose. Most run under the replay clock (virtual time, deterministic: a tick is
// exactly 1/rate); the liveliness cases run in real time because DDS leases are real time.
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "beckon/host/runtime.hpp"
#include "test_util.hpp"

#ifndef BECKON_BUILD_PLUGIN_DIR
#error "BECKON_BUILD_PLUGIN_DIR must be defined"
#endif

namespace beckon::test {
namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double rad) { return rad * 180 / kPi; }
// a - b in degrees, in [-180, 180].
double angle_diff_deg(double a, double b) { return std::remainder(a - b, 360.0); }
bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

struct SeenTwist {
  double t;  // host clock, s since start (replay: virtual)
  double linear_x, linear_y, linear_z, angular_x, angular_y, angular_z;
  bool zero() const {
    return linear_x == 0 && linear_y == 0 && linear_z == 0 && angular_x == 0 && angular_y == 0 && angular_z == 0;
  }
};

struct Options {
  std::string params;              // backend.turtlebot params, YAML flow mapping body
  bool sim = true;                 // run backend.diffdrive_sim as the robot
  bool realtime = false;
  bool keywords = false;           // intent.keywords writes the commands (from utterances)
  bool inline_dispatch = false;    // the backend's callbacks on the DDS thread (its own listener)
  std::string qos;                 // extra `qos:` entries, "topic: {...}" lines
};

Options with(std::string params) {
  Options o;
  o.params = std::move(params);
  return o;
}
Options without_sim(std::string params) {
  Options o = with(std::move(params));
  o.sim = false;
  return o;
}
Options in_real_time(std::string params) {
  Options o = with(std::move(params));
  o.realtime = true;
  return o;
}

class TurtleBot : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* lib : {"libbeckon_turtlebot.so", "libbeckon_diffdrive_sim.so", "libbeckon_intent_keywords.so"}) {
      try {
        registry_.add_library(fs::path(BECKON_BUILD_PLUGIN_DIR) / lib);
      } catch (const std::exception& e) {
        FAIL() << "cannot load " << lib << ": " << e.what();
      }
    }
  }
  void TearDown() override { stop(); }

  // The test's endpoints first, then the deployment (and its participant).
  void stop() {
    commands_.reset();
    twists_.reset();
    stamped_.reset();
    poses_.reset();
    rt_.reset();
  }

  std::string deployment_yaml(const Options& o) const {
    std::string yaml = "beckon: 1\ndomain: " + std::to_string(BECKON_TEST_DOMAIN) + "\nclock: " +
                       (o.realtime ? "realtime" : "replay") + "\nlinger: 0\n";
    if (!o.qos.empty()) yaml += "qos:\n" + o.qos;
    yaml += "instances:\n";
    if (o.keywords)
      yaml += "  - name: keywords\n    plugin: intent.keywords\n    remap: {utterance: " + utterance_topic_ +
              ", intent: " + command_topic_ + "}\n";
    yaml += "  - name: tb\n    plugin: backend.turtlebot\n    params: {print_period: 0" +
            (o.params.empty() ? "" : ", " + o.params) + "}\n" + (o.inline_dispatch ? "    dispatch: inline\n" : "") +
            "    remap: {command: " + command_topic_ +
            ", cmd_vel: " + cmd_vel_topic_ + ", cmd_vel_stamped: " + stamped_topic_ + ", odom: " + odom_topic_ + "}\n";
    // The simulator's own limits are well above any model's, and its acceleration high, so what
    // the robot does is what the backend commanded.
    if (o.sim)
      yaml += "  - name: sim\n    plugin: backend.diffdrive_sim\n    params: {max_linear: 2.0, max_angular: 6.0, "
              "max_linear_accel: 20, max_angular_accel: 60, print_period: 0}\n    remap: {cmd_vel: " +
              cmd_vel_topic_ + ", odom: " + odom_topic_ + ", pose: " + pose_topic_ + ", intent: " + sim_intent_topic_ +
              "}\n";
    return yaml;
  }

  // Builds and starts the deployment; false (with the reason recorded) when it does not start.
  bool start(const Options& o) {
    options_ = o;
    host::Runtime::Options ro;
    ro.log_level = BECKON_LOG_INFO;
    ro.publish_health = false;
    rt_ = std::make_unique<host::Runtime>(host::load_deployment(dir_.write("d.yaml", deployment_yaml(o)), registry_), ro);
    const host::QosPtr reliable = host::make_qos(BECKON_QOS_COMMAND);
    dds_qset_history(reliable.get(), DDS_HISTORY_KEEP_ALL, 0);
    twists_ = std::make_unique<TestReader<geometry_msgs_msg_dds__Twist_>>(rt_->participant(), cmd_vel_topic_, reliable.get());
    stamped_ = std::make_unique<TestReader<geometry_msgs_msg_dds__TwistStamped_>>(rt_->participant(), stamped_topic_,
                                                                                  reliable.get());
    const host::QosPtr sensor = host::make_qos(BECKON_QOS_SENSOR);
    poses_ = std::make_unique<TestReader<beckon_msg_Odometry>>(rt_->participant(), pose_topic_, sensor.get());
    commands_ = std::make_unique<TestWriter<beckon_msg_Intent>>(rt_->participant(), command_topic_, reliable.get());
    if (!twists_->ok() || !stamped_->ok() || !poses_->ok() || !commands_->ok()) return false;
    return rt_->start();
  }

  double now() const { return rt_->clock().elapsed_s(); }

  // Spins the deployment (virtual time under replay) and collects what went over the bus.
  void run(double seconds, double step = 0.005) {
    const long n = std::lround(seconds / step);
    for (long i = 0; i < n; ++i) {
      rt_->spin(step);
      drain();
    }
  }

  void drain() {
    const double t = now();
    twists_->take([&](const geometry_msgs_msg_dds__Twist_& m) {
      seen_.push_back({t, m.linear_.x_, m.linear_.y_, m.linear_.z_, m.angular_.x_, m.angular_.y_, m.angular_.z_});
    });
    stamped_->take([&](const geometry_msgs_msg_dds__TwistStamped_& m) {
      const auto& w = m.twist_;
      seen_.push_back({t, w.linear_.x_, w.linear_.y_, w.linear_.z_, w.angular_.x_, w.angular_.y_, w.angular_.z_});
      stamps_.push_back(stamp_ns(m.header_));
      frames_.emplace_back(str(m.header_.frame_id_));
    });
    poses_->take([&](const beckon_msg_Odometry& p) { pose_ = p; });
  }

  void send(const std::string& action, const Slots& slots = {}) {
    Sample<beckon_msg_Intent> intent = make_intent(action);
    assign(intent->slots, slots);
    ASSERT_TRUE(commands_->write(*intent));
  }

  // Twists seen from index `from` on.
  std::vector<SeenTwist> since(std::size_t from) const {
    return {seen_.begin() + static_cast<std::ptrdiff_t>(std::min(from, seen_.size())), seen_.end()};
  }
  double peak_linear(std::size_t from = 0) const {
    double m = 0;
    for (const SeenTwist& s : since(from)) m = std::max(m, std::fabs(s.linear_x));
    return m;
  }
  double peak_angular(std::size_t from = 0) const {
    double m = 0;
    for (const SeenTwist& s : since(from)) m = std::max(m, std::fabs(s.angular_z));
    return m;
  }
  std::size_t nonzero_count(std::size_t from = 0) const {
    const auto s = since(from);
    return static_cast<std::size_t>(std::count_if(s.begin(), s.end(), [](const SeenTwist& t) { return !t.zero(); }));
  }

  double x() const { return pose_ ? pose_->x : 1e9; }
  double y() const { return pose_ ? pose_->y : 1e9; }
  double yaw_deg() const { return pose_ ? deg(pose_->yaw) : 1e9; }

  // Everything on the wire is finite, within the limits, and only linear.x / angular.z move.
  void expect_within(double max_linear, double max_angular) const {
    for (const SeenTwist& s : seen_) {
      ASSERT_TRUE(std::isfinite(s.linear_x) && std::isfinite(s.angular_z)) << "at " << s.t;
      EXPECT_LE(std::fabs(s.linear_x), max_linear + 1e-12) << "at " << s.t;
      EXPECT_LE(std::fabs(s.angular_z), max_angular + 1e-12) << "at " << s.t;
      EXPECT_EQ(s.linear_y, 0.0);
      EXPECT_EQ(s.linear_z, 0.0);
      EXPECT_EQ(s.angular_x, 0.0);
      EXPECT_EQ(s.angular_y, 0.0);
    }
  }

  // Runs until the wire has been quiet (no Twist) for `quiet` s, at most `limit` s.
  void run_until_quiet(double limit, double quiet = 0.5) {
    const double end = now() + limit;
    while (now() < end) {
      const std::size_t before = seen_.size();
      run(quiet);
      if (seen_.size() == before) return;
    }
  }

  const std::string command_topic_ = unique_topic("tb/command");
  const std::string cmd_vel_topic_ = unique_topic("tb/cmd_vel");
  const std::string stamped_topic_ = unique_topic("tb/cmd_vel_stamped");
  const std::string odom_topic_ = unique_topic("tb/odom");
  const std::string pose_topic_ = unique_topic("tb/pose");
  const std::string sim_intent_topic_ = unique_topic("tb/sim_intent");
  const std::string utterance_topic_ = unique_topic("tb/utterance");

  host::Registry registry_;
  TempDir dir_;
  Options options_;
  std::unique_ptr<host::Runtime> rt_;
  std::unique_ptr<TestReader<geometry_msgs_msg_dds__Twist_>> twists_;
  std::unique_ptr<TestReader<geometry_msgs_msg_dds__TwistStamped_>> stamped_;
  std::unique_ptr<TestReader<beckon_msg_Odometry>> poses_;
  std::unique_ptr<TestWriter<beckon_msg_Intent>> commands_;
  std::vector<SeenTwist> seen_;
  std::vector<std::int64_t> stamps_;
  std::vector<std::string> frames_;
  std::optional<beckon_msg_Odometry> pose_;
};

// Captures what the host logs (info on stdout, warnings on stderr) while it lives.
class LogCapture {
 public:
  LogCapture() {
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
  }
  ~LogCapture() { text(); }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  // Stops capturing (once) and returns everything, also echoed so a failing test shows it.
  const std::string& text() {
    if (!done_) {
      done_ = true;
      text_ = testing::internal::GetCapturedStdout();
      text_ += testing::internal::GetCapturedStderr();
    }
    return text_;
  }

 private:
  bool done_ = false;
  std::string text_;
};

// --- motions closed on odometry -----------------------------------------------------------------
// The backend ends a motion within its goal tolerance (defaults 1 cm, 1 deg) at the odometry
// sample closest to the goal, and the simulator (acceleration limit far above the backend's)
// stops within a millimetre of that: so the goal tolerance is what the tests allow.

TEST_F(TurtleBot, ForwardAndBackwardDriveTheirDistanceOnOdometry) {
  LogCapture logs;
  ASSERT_TRUE(start({}));
  run(0.2);  // odometry flows
  send("forward", {{"distance", "0.5"}});
  run_until_quiet(10);
  EXPECT_NEAR(x(), 0.5, 0.01);
  EXPECT_NEAR(y(), 0.0, 1e-6);
  EXPECT_NEAR(yaw_deg(), 0.0, 1e-6);
  ASSERT_FALSE(seen_.empty());
  EXPECT_TRUE(seen_.back().zero()) << "the motion ends with zero velocity";
  EXPECT_NEAR(peak_linear(), 0.15, 1e-9) << "cruise speed, burger";

  const std::size_t mark = seen_.size();
  send("backward", {{"distance", "0.3"}});
  run_until_quiet(10);
  EXPECT_NEAR(x(), 0.2, 0.02) << "two goals of 1 cm each";
  EXPECT_TRUE(seen_.back().zero());
  for (const SeenTwist& s : since(mark)) EXPECT_LE(s.linear_x, 0.0) << "backward only, at " << s.t;
  expect_within(0.22, 2.84);

  const std::string& text = logs.text();
  EXPECT_TRUE(has(text, "forward 0.500 m at 0.15 m/s from pose x=0.000 y=0.000 yaw=0.0deg")) << text;
  EXPECT_TRUE(has(text, "done forward 0.500 m: pose x=0.50")) << text;
  EXPECT_TRUE(has(text, "backward 0.300 m at 0.15 m/s from pose x=0.50")) << text;
}

TEST_F(TurtleBot, TurnsByTheirAngleAcrossTheWrapAround) {
  ASSERT_TRUE(start({}));
  run(0.2);
  send("left");  // default 90
  run_until_quiet(10);
  EXPECT_NEAR(angle_diff_deg(yaw_deg(), 90), 0, 1.0);
  send("right", {{"angle", "45"}});
  run_until_quiet(10);
  EXPECT_NEAR(angle_diff_deg(yaw_deg(), 45), 0, 1.0);
  send("turn", {{"angle", "-135"}});
  run_until_quiet(10);
  EXPECT_NEAR(angle_diff_deg(yaw_deg(), -90), 0, 1.0);
  // +300 deg from -90 crosses +-180: the odometry's yaw jumps by 360, the unwrapped progress not.
  send("turn", {{"angle", "300"}});
  run_until_quiet(20);
  EXPECT_NEAR(angle_diff_deg(yaw_deg(), -150), 0, 1.0);
  EXPECT_NEAR(x(), 0, 1e-6);
  EXPECT_NEAR(y(), 0, 1e-6);
  EXPECT_NEAR(peak_angular(), 0.8, 1e-9) << "cruise turn speed";
  expect_within(0.22, 2.84);
}

TEST_F(TurtleBot, GoAndApproachTurnThenDrive) {
  LogCapture logs;
  ASSERT_TRUE(start(with("approach_distance: 0.4")));
  run(0.2);
  send("go", {{"angle", "90"}, {"distance", "0.5"}});
  run_until_quiet(15);
  EXPECT_NEAR(x(), 0.0, 0.01);
  EXPECT_NEAR(y(), 0.5, 0.01);
  EXPECT_NEAR(angle_diff_deg(yaw_deg(), 90), 0, 1.0);
  send("approach", {{"angle", "-90"}});  // distance: approach_distance
  run_until_quiet(15);
  EXPECT_NEAR(x(), 0.4, 0.01);
  EXPECT_NEAR(y(), 0.5, 0.01);
  EXPECT_NEAR(angle_diff_deg(yaw_deg(), 0), 0, 1.0);
  // go without a distance: turn, then drive until told otherwise.
  send("go", {{"angle", "-90"}});
  run(8);
  EXPECT_NEAR(angle_diff_deg(yaw_deg(), -90), 0, 1.0);
  EXPECT_LT(y(), 0.0) << "still driving after the turn";
  EXPECT_NEAR(seen_.back().linear_x, 0.15, 1e-9);
  send("stop");
  run_until_quiet(5);
  EXPECT_TRUE(seen_.back().zero());
  expect_within(0.22, 2.84);
  const std::string& text = logs.text();
  EXPECT_TRUE(has(text, "go: turn 90.0 deg, then forward 0.500 m")) << text;
  EXPECT_TRUE(has(text, "approach: turn -90.0 deg, then forward 0.400 m")) << text;
  EXPECT_TRUE(has(text, "go: turn -90.0 deg, then forward until the next command")) << text;
}

// --- republishing, stop, ramps ---------------------------------------------------------------

TEST_F(TurtleBot, RepublishesAtItsRateWhileMovingAndStopsAtOnce) {
  LogCapture logs;
  ASSERT_TRUE(start(with("rate: 20")));
  run(0.2);
  send("forward");  // no distance: until the next command
  run(3);
  const std::size_t window_start = seen_.size();
  run(2);
  const auto window = since(window_start);
  EXPECT_NEAR(static_cast<double>(window.size()), 40.0, 1.0) << "20 Hz for 2 s";
  for (const SeenTwist& s : window) EXPECT_NEAR(s.linear_x, 0.15, 1e-12);

  const double x_before = x();
  const std::size_t mark = seen_.size();
  const double stop_at = now();
  send("stop");
  run(0.001, 0.001);
  ASSERT_GT(seen_.size(), mark) << "the stop went out at once, not at the next tick";
  EXPECT_TRUE(seen_[mark].zero()) << "zero at once, not ramped down";
  EXPECT_LE(seen_[mark].t - stop_at, 0.0011);
  run(2);
  const auto after = since(mark);
  EXPECT_EQ(after.size(), 3u) << "stop_repeats zeros (default 3), then silence";
  for (const SeenTwist& s : after) EXPECT_TRUE(s.zero());
  EXPECT_LT(x() - x_before, 0.01) << "the robot stopped";
  EXPECT_TRUE(has(logs.text(), "stop at pose x=")) << logs.text();
}

TEST_F(TurtleBot, RateParameterSetsTheRepublishRate) {
  ASSERT_TRUE(start(with("rate: 10")));
  run(0.2);
  send("forward");
  run(2);
  const std::size_t from = seen_.size();
  run(3);
  EXPECT_NEAR(static_cast<double>(since(from).size()), 30.0, 1.0);
}

TEST_F(TurtleBot, RampsLimitEveryStepOfAccelerationAndBraking) {
  ASSERT_TRUE(start(with("linear_accel: 0.2, angular_accel: 1.0, rate: 20")));
  run(0.2);
  const double dv = 0.2 / 20, dw = 1.0 / 20;  // per tick
  send("forward");
  run(2);
  ASSERT_GE(seen_.size(), 16u);
  EXPECT_NEAR(seen_[0].linear_x, dv, 1e-12) << "the first step of the ramp";
  EXPECT_NEAR(seen_[14].linear_x, 0.15, 1e-12) << "0.15 m/s after 0.15 / 0.2 = 0.75 s";
  send("backward");  // reverses through zero, on the ramp
  run(3);
  send("left", {{"angle", "90"}});  // ends the drive (ramped down) and turns
  run_until_quiet(10);
  ASSERT_GE(seen_.size(), 2u);
  for (std::size_t i = 1; i < seen_.size(); ++i) {
    const SeenTwist& a = seen_[i - 1];
    const SeenTwist& b = seen_[i];
    if (b.zero()) continue;  // a goal reached ends at zero at once, by design
    EXPECT_LE(std::fabs(b.linear_x - a.linear_x), dv + 1e-12) << "sample " << i << " at " << b.t;
    EXPECT_LE(std::fabs(b.angular_z - a.angular_z), dw + 1e-12) << "sample " << i << " at " << b.t;
  }
  EXPECT_NEAR(peak_linear(), 0.15, 1e-12);
  EXPECT_NEAR(angle_diff_deg(yaw_deg(), 90), 0, 1.0);
}

TEST_F(TurtleBot, SlowerAndFasterScaleTheCruiseSpeedWithinTheLimit) {
  LogCapture logs;
  ASSERT_TRUE(start({}));
  run(0.2);
  send("forward");
  run(2);
  EXPECT_NEAR(seen_.back().linear_x, 0.15, 1e-12);
  send("faster");
  run(1);
  EXPECT_NEAR(seen_.back().linear_x, 0.15 * 1.3, 1e-12) << "the motion continues at the new speed";
  send("faster");
  run(1);
  EXPECT_NEAR(seen_.back().linear_x, 0.22, 1e-12) << "0.2535 capped at the burger's 0.22";
  send("slower");
  run(1);
  EXPECT_NEAR(seen_.back().linear_x, 0.22 * 0.7, 1e-12);
  for (int i = 0; i < 20; ++i) send("slower");
  run(2);
  EXPECT_NEAR(seen_.back().linear_x, 0.05 * 0.22, 1e-12) << "never below 5 % of the limit";
  send("stop");
  run(0.5);
  EXPECT_TRUE(seen_.back().zero());
  expect_within(0.22, 2.84);
  EXPECT_TRUE(has(logs.text(), "faster: cruise 0.195 m/s")) << logs.text();
}

// --- limits per model ----------------------------------------------------------------------------

struct ModelCase {
  const char* params;
  double max_linear;
  double max_angular;
};

TEST_F(TurtleBot, EachModelsLimitsHoldEvenWhenAskedForMore) {
  const ModelCase cases[] = {
      {"model: burger", 0.22, 2.84},
      {"model: waffle", 0.26, 1.82},
      {"model: waffle_pi", 0.26, 1.82},
      {"model: turtlebot4", 0.26, 1.0},
      {"model: kobuki", 0.7, 3.14},
      {"model: burger, max_linear: 0.1, max_angular: 0.5", 0.1, 0.5},
      {"model: custom, max_linear: 0.4, max_angular: 1.5", 0.4, 1.5},
  };
  for (const ModelCase& c : cases) {
    SCOPED_TRACE(c.params);
    seen_.clear();
    // Cruise speeds far above every limit: capped at configure (with a warning).
    ASSERT_TRUE(start(with(std::string(c.params) + ", speed: 5, turn_speed: 10, linear_accel: 2, angular_accel: 8")));
    run(0.2);
    send("forward");
    run(2);
    for (int i = 0; i < 5; ++i) send("faster");
    run(1);
    EXPECT_NEAR(peak_linear(), c.max_linear, 1e-12);
    send("stop");
    run(0.3);
    send("turn", {{"angle", "-360"}});
    run_until_quiet(20);
    EXPECT_NEAR(peak_angular(), c.max_angular, 1e-12);
    expect_within(c.max_linear, c.max_angular);
    stop();
  }
}

TEST_F(TurtleBot, CustomModelWithoutLimitsIsRefusedAtConfigure) {
  LogCapture logs;
  EXPECT_FALSE(start(with("model: custom")));
  EXPECT_TRUE(has(logs.text(), "set max_linear and max_angular")) << logs.text();
  EXPECT_TRUE(seen_.empty());
}

// --- zero velocity whenever the robot is no longer driven ------------------------------------------

TEST_F(TurtleBot, DeactivateAndShutdownSendZero) {
  LogCapture logs;
  ASSERT_TRUE(start({}));
  run(0.2);
  send("forward");
  run(2);
  ASSERT_GT(nonzero_count(), 0u);
  std::size_t mark = seen_.size();
  ASSERT_EQ(rt_->transition("tb", host::Transition::deactivate), host::Outcome::success);
  run(1);
  ASSERT_FALSE(since(mark).empty());
  for (const SeenTwist& s : since(mark)) EXPECT_TRUE(s.zero());
  EXPECT_EQ(since(mark).size(), 3u) << "all stop_repeats zeros at once (no ticks while inactive)";
  // Active again: the old motion is gone.
  ASSERT_EQ(rt_->transition("tb", host::Transition::activate), host::Outcome::success);
  mark = seen_.size();
  run(1);
  EXPECT_EQ(nonzero_count(mark), 0u);
  // Shutdown straight from active.
  send("forward");
  run(1);
  ASSERT_GT(nonzero_count(mark), 0u);
  mark = seen_.size();
  ASSERT_EQ(rt_->transition("tb", host::Transition::shutdown), host::Outcome::success);
  run(0.5);
  ASSERT_FALSE(since(mark).empty());
  for (const SeenTwist& s : since(mark)) EXPECT_TRUE(s.zero());
  EXPECT_TRUE(has(logs.text(), "deactivated: stopped at pose")) << logs.text();
  EXPECT_TRUE(has(logs.text(), "shut down: stopped at pose")) << logs.text();
}

TEST_F(TurtleBot, StaleOdometryStopsAClosedLoopMotionOnly) {
  LogCapture logs;
  ASSERT_TRUE(start(with("odom_timeout: 0.5")));
  run(0.2);
  send("forward", {{"distance", "2"}});
  run(2);
  ASSERT_GT(nonzero_count(), 0u);
  // The robot's odometry stops (its driver went away); the backend must not drive blind.
  const double odom_gone = now();
  ASSERT_EQ(rt_->transition("sim", host::Transition::deactivate), host::Outcome::success);
  const std::size_t mark = seen_.size();
  run(2);
  const auto after = since(mark);
  const auto first_zero = std::find_if(after.begin(), after.end(), [](const SeenTwist& s) { return s.zero(); });
  ASSERT_NE(first_zero, after.end()) << "no zero after the odometry stopped";
  EXPECT_TRUE(std::all_of(first_zero, after.end(), [](const SeenTwist& s) { return s.zero(); }));
  // Replay time is exact: not before the timeout, and at the first tick after it.
  EXPECT_GE(first_zero->t - odom_gone, 0.5 - 0.02 - 1e-9);
  EXPECT_LE(first_zero->t - odom_gone, 0.5 + 0.05 + 0.01);

  // No odometry at all: closed-loop motions are refused, open-ended ones still run.
  const std::size_t mark2 = seen_.size();
  send("forward", {{"distance", "0.5"}});
  run(1);
  EXPECT_EQ(nonzero_count(mark2), 0u);
  send("forward");
  run(1);
  EXPECT_GT(nonzero_count(mark2), 0u);
  send("stop");
  run(0.3);
  EXPECT_TRUE(seen_.back().zero());
  const std::string& text = logs.text();  // ends the capture: last
  EXPECT_TRUE(has(text, "odometry stale for 0.5")) << text;
  EXPECT_TRUE(has(text, "refusing 'forward': odometry is stale")) << text;
}

TEST_F(TurtleBot, NoOdometryYetRefusesClosedLoopMotion) {
  LogCapture logs;
  ASSERT_TRUE(start(without_sim("")));
  run(0.2);
  send("left");
  send("forward", {{"distance", "0.5"}});
  run(1);
  EXPECT_EQ(nonzero_count(), 0u);
  EXPECT_TRUE(has(logs.text(), "no odometry yet")) << logs.text();
}

TEST_F(TurtleBot, CommandTimeoutStopsAMotionWithoutFreshCommands) {
  ASSERT_TRUE(start(with("command_timeout: 1.0")));
  run(0.2);
  const double sent = now();
  send("forward");
  run(3);
  ASSERT_GT(nonzero_count(), 0u);
  const auto last_moving = std::find_if(seen_.rbegin(), seen_.rend(), [](const SeenTwist& s) { return !s.zero(); });
  EXPECT_LE(last_moving->t - sent, 1.0 + 0.05 + 0.01);
  EXPECT_TRUE(seen_.back().zero());
}

// --- a command source that dies or goes silent (real time: DDS leases) -------------------------------

// A writer of commands on its own participant, as another process would have.
class CommandSource {
 public:
  CommandSource(const std::string& topic, dds_liveliness_kind_t kind, dds_duration_t lease) {
    participant_ = DdsEntity(dds_create_participant(BECKON_TEST_DOMAIN, nullptr, nullptr));
    const host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND);
    dds_qset_liveliness(q.get(), kind, lease);
    writer_ = std::make_unique<TestWriter<beckon_msg_Intent>>(participant_.get(), topic, q.get());
  }
  bool ok() const { return participant_.get() > 0 && writer_->ok(); }
  bool matched() const { return writer_->wait_for_readers(1); }
  bool send(const std::string& action) const { return writer_->write(*make_intent(action)); }
  void leave() {
    writer_.reset();
    participant_ = DdsEntity();
  }

 private:
  DdsEntity participant_;
  std::unique_ptr<TestWriter<beckon_msg_Intent>> writer_;
};

TEST_F(TurtleBot, ASilentCommandSourceLapsesAndTheRobotStops) {
  LogCapture logs;
  // Inline dispatch: the host's data listener and the liveliness watch share the reader.
  Options o = in_real_time("halt_on_source_exit: false");
  o.inline_dispatch = true;
  ASSERT_TRUE(start(o));
  // MANUAL_BY_TOPIC: only a write asserts liveliness, so a source that stops writing lapses
  // after its 300 ms lease, as a killed process with an AUTOMATIC lease does.
  CommandSource source(command_topic_, DDS_LIVELINESS_MANUAL_BY_TOPIC, DDS_MSECS(300));
  ASSERT_TRUE(source.ok());
  ASSERT_TRUE(source.matched());
  ASSERT_TRUE(source.send("forward"));
  ASSERT_TRUE(wait_until([&] { drain(); return nonzero_count() > 0; }, std::chrono::seconds(10)));
  ASSERT_TRUE(wait_until([&] { drain(); return !seen_.empty() && seen_.back().zero(); }, std::chrono::seconds(10)))
      << "the robot kept moving after its source went silent";
  run(0.5, 0.01);  // also lets the log line written after the zero out
  EXPECT_TRUE(seen_.back().zero()) << "and stays stopped";
  EXPECT_TRUE(has(logs.text(), "command source lost: liveliness lapsed")) << logs.text();
}

TEST_F(TurtleBot, ACommandSourceThatLeavesStopsTheRobotUnlessConfiguredOtherwise) {
  {
    LogCapture logs;
    ASSERT_TRUE(start(in_real_time("")));
    CommandSource source(command_topic_, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(400));
    ASSERT_TRUE(source.ok() && source.matched());
    ASSERT_TRUE(source.send("forward"));
    ASSERT_TRUE(wait_until([&] { drain(); return nonzero_count() > 0; }, std::chrono::seconds(10)));
    source.leave();
    ASSERT_TRUE(wait_until([&] { drain(); return seen_.back().zero(); }, std::chrono::seconds(10)));
    run(0.2, 0.01);  // the log line follows the zero
    EXPECT_TRUE(has(logs.text(), "command source left")) << logs.text();
    stop();
  }
  seen_.clear();
  {  // halt_on_source_exit: false: a one-shot sender (beckon pub) may leave; its motion goes on.
    ASSERT_TRUE(start(in_real_time("halt_on_source_exit: false")));
    CommandSource source(command_topic_, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(400));
    ASSERT_TRUE(source.ok() && source.matched());
    ASSERT_TRUE(source.send("forward"));
    ASSERT_TRUE(wait_until([&] { drain(); return nonzero_count() > 0; }, std::chrono::seconds(10)));
    source.leave();
    run(1.0, 0.01);
    EXPECT_FALSE(seen_.back().zero()) << "still driving";
    send("stop");  // the test's own writer
    ASSERT_TRUE(wait_until([&] { drain(); return seen_.back().zero(); }, std::chrono::seconds(10)));
  }
}

// The host's `liveliness_ms` QoS override gives a plugin's writer the lease (here intent.keywords
// writing the commands), and the backend stops when that writer goes.
TEST_F(TurtleBot, HostLivelinessOverrideReachesThePluginWriter) {
  LogCapture logs;
  Options o;
  o.keywords = true;
  o.qos = "  " + command_topic_ + ": {liveliness_ms: 350}\n";
  ASSERT_TRUE(start(o));
  // What the backend's reader sees of the keywords' writer: an AUTOMATIC 350 ms lease.
  bool found = false;
  dds_instance_handle_t handles[8];
  const DdsEntity probe_topic(
      dds_create_topic(rt_->participant(), &beckon_msg_Intent_desc, command_topic_.c_str(), nullptr, nullptr));
  const host::QosPtr rq = host::make_qos(BECKON_QOS_COMMAND);
  const DdsEntity probe(dds_create_reader(rt_->participant(), probe_topic.get(), rq.get(), nullptr));
  ASSERT_TRUE(wait_until([&] {
    const dds_return_t n = dds_get_matched_publications(probe.get(), handles, 8);
    for (dds_return_t i = 0; i < n && !found; ++i) {
      dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(probe.get(), handles[i]);
      if (!ep) continue;
      dds_liveliness_kind_t kind{};
      dds_duration_t lease = 0;
      if (dds_qget_liveliness(ep->qos, &kind, &lease) && kind == DDS_LIVELINESS_AUTOMATIC && lease == DDS_MSECS(350))
        found = true;
      dds_builtintopic_free_endpoint(ep);
    }
    return found;
  }));
  EXPECT_TRUE(found) << "no writer with a 350 ms AUTOMATIC lease on " << command_topic_;
  // The backend's own reader requests no lease, so the test's plain writer still matches it.
  run(0.3);
  TestWriter<beckon_msg_Utterance> utterances(rt_->participant(), utterance_topic_, rq.get());
  ASSERT_TRUE(utterances.ok());
  Sample<beckon_msg_Utterance> u;
  assign(u->text, "go forward");
  assign(u->modality, "text");
  assign(u->source, "unit-test");
  u->confidence = 1.0;
  ASSERT_TRUE(utterances.write(*u));
  run(1);
  ASSERT_GT(nonzero_count(), 0u) << logs.text();
  // The command source goes away (its instance is cleaned up): its writer leaves.
  ASSERT_EQ(rt_->transition("keywords", host::Transition::deactivate), host::Outcome::success);
  ASSERT_EQ(rt_->transition("keywords", host::Transition::cleanup), host::Outcome::success);
  run(0.5);
  EXPECT_TRUE(seen_.back().zero());
  EXPECT_TRUE(has(logs.text(), "command source left")) << logs.text();
}

// --- bad input -----------------------------------------------------------------------------------

TEST_F(TurtleBot, BadSlotsAreRefusedAndNeverMoveTheRobot) {
  LogCapture logs;
  ASSERT_TRUE(start(with("max_distance: 10, max_angle: 360")));
  run(0.2);
  const std::vector<std::pair<std::string, Slots>> bad = {
      {"forward", {{"distance", "nan"}}},     {"forward", {{"distance", "inf"}}},
      {"forward", {{"distance", "-0.5"}}},    {"backward", {{"distance", "1e9"}}},
      {"forward", {{"distance", "1e400"}}},   {"forward", {{"distance", "abc"}}},
      {"forward", {{"distance", ""}}},        {"forward", {{"distance", "0.5m"}}},
      {"forward", {{"distance", "10.5"}}},    {"left", {{"angle", "-30"}}},
      {"right", {{"angle", "NaN"}}},          {"turn", {{"angle", "1e6"}}},
      {"turn", {{"angle", "-361"}}},          {"turn", {}},
      {"go", {{"distance", "1"}}},            {"approach", {{"angle", "inf"}}},
      {"go", {{"angle", "10"}, {"distance", "-1"}}},
  };
  for (const auto& [action, slots] : bad) {
    send(action, slots);  // one at a time: the command reader keeps only the last 10 untaken
    run(0.1);
  }
  run(1);
  EXPECT_EQ(nonzero_count(), 0u) << "a refused command moved the robot";
  const std::string& text = logs.text();
  std::size_t refusals = 0;
  for (std::size_t at = text.find("refusing '"); at != std::string::npos; at = text.find("refusing '", at + 1)) ++refusals;
  EXPECT_EQ(refusals, bad.size()) << text;
  EXPECT_TRUE(has(text, "refusing 'forward': distance 'nan' is not a finite number")) << text;
  EXPECT_TRUE(has(text, "refusing 'forward': distance -0.500 m is negative")) << text;
  EXPECT_TRUE(has(text, "is above max_distance")) << text;
  EXPECT_TRUE(has(text, "is beyond max_angle")) << text;
  EXPECT_TRUE(has(text, "refusing 'turn': it needs an angle slot")) << text;
  EXPECT_NEAR(x(), 0, 1e-9);
  EXPECT_NEAR(yaw_deg(), 0, 1e-9);
}

TEST_F(TurtleBot, ABadCommandWhileMovingStopsTheRobot) {
  ASSERT_TRUE(start({}));
  run(0.2);
  send("forward");
  run(1);
  ASSERT_GT(nonzero_count(), 0u);
  const std::size_t mark = seen_.size();
  send("turn", {{"angle", "nan"}});
  run(0.001, 0.001);
  ASSERT_GT(seen_.size(), mark);
  EXPECT_TRUE(seen_[mark].zero());
  run(1);
  EXPECT_EQ(nonzero_count(mark), 0u);
}

TEST_F(TurtleBot, NonFiniteSamplesAreDroppedBeforeTheyCount) {
  ASSERT_TRUE(start(without_sim("")));
  run(0.1);
  // A NaN confidence: the SDK drops it on the command port.
  Sample<beckon_msg_Intent> nan_intent = make_intent("forward", std::nan(""));
  ASSERT_TRUE(commands_->write(*nan_intent));
  // Odometry with a NaN position, and a zero quaternion: the backend rejects them itself.
  const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
  TestWriter<nav_msgs_msg_dds__Odometry_> odom(rt_->participant(), odom_topic_, q.get());
  Sample<nav_msgs_msg_dds__Odometry_> bad;
  bad->pose_.pose_.position_.x_ = std::nan("");
  bad->pose_.pose_.orientation_.w_ = 1;
  ASSERT_TRUE(odom.write(*bad));
  Sample<nav_msgs_msg_dds__Odometry_> zero_quaternion;
  ASSERT_TRUE(odom.write(*zero_quaternion));
  run(0.5);
  EXPECT_EQ(nonzero_count(), 0u);
  std::uint32_t rejected = 0;
  for (const auto& s : rt_->status())
    if (s.name == "tb") rejected = s.rejected;
  EXPECT_EQ(rejected, 3u);
  // So there is still no odometry: closed-loop commands stay refused.
  send("forward", {{"distance", "0.2"}});
  run(0.5);
  EXPECT_EQ(nonzero_count(), 0u);
}

TEST_F(TurtleBot, UnknownActionsAreIgnored) {
  LogCapture logs;
  ASSERT_TRUE(start({}));
  run(0.2);
  send("dance");
  send("");
  run(1);
  EXPECT_TRUE(seen_.empty());
  EXPECT_TRUE(has(logs.text(), "ignoring intent 'dance'")) << logs.text();
}

// --- TwistStamped ------------------------------------------------------------------------------

TEST_F(TurtleBot, StampedWritesOnlyTwistStampedWithHostTimeAndFrame) {
  ASSERT_TRUE(start(without_sim("stamped: true, frame_id: base_footprint")));
  run(0.2);
  send("forward");
  run(1);
  send("stop");
  run(0.5);
  ASSERT_GE(stamps_.size(), 10u) << "TwistStamped on cmd_vel_stamped";
  EXPECT_EQ(stamps_.size(), seen_.size()) << "nothing on the plain Twist topic";
  dds_subscription_matched_status_t plain{};
  ASSERT_EQ(dds_get_subscription_matched_status(twists_->entity(), &plain), DDS_RETCODE_OK);
  EXPECT_EQ(plain.current_count, 0u) << "no Twist writer at all when stamped";
  for (const std::string& f : frames_) EXPECT_EQ(f, "base_footprint");
  for (std::size_t i = 1; i < stamps_.size(); ++i) EXPECT_GE(stamps_[i], stamps_[i - 1]);
  // Replay time: the steady stream is stamped exactly one period apart.
  EXPECT_EQ(stamps_[5] - stamps_[4], 50'000'000);
  EXPECT_NEAR(peak_linear(), 0.15, 1e-12);
  EXPECT_TRUE(seen_.back().zero());
  expect_within(0.22, 2.84);
}

TEST_F(TurtleBot, PlainTwistHasNoStampedWriter) {
  ASSERT_TRUE(start(without_sim("")));
  run(0.2);
  send("forward");
  run(0.5);
  EXPECT_TRUE(stamps_.empty());
  EXPECT_GT(seen_.size(), 5u);
  dds_subscription_matched_status_t st{};
  ASSERT_EQ(dds_get_subscription_matched_status(stamped_->entity(), &st), DDS_RETCODE_OK);
  EXPECT_EQ(st.current_count, 0u);
}

// --- the host's liveliness override ---------------------------------------------------------------

TEST(TurtleBotHost, LivelinessOverrideIsValidatedAndOfferedByWritersOnly) {
  TempDir dir;
  host::Registry registry;
  registry.add_library(fs::path(BECKON_BUILD_PLUGIN_DIR) / "libbeckon_turtlebot.so");
  const auto config = [&](const std::string& value) {
    return dir.write("c.yaml", "beckon: 1\nqos:\n  beckon/command: {liveliness_ms: " + value +
                                   "}\ninstances:\n  - name: tb\n    plugin: backend.turtlebot\n");
  };
  const host::Deployment d = host::load_deployment(config("400"), registry);
  ASSERT_TRUE(d.qos.count("beckon/command"));
  ASSERT_TRUE(d.qos.at("beckon/command").liveliness_ms.has_value());
  EXPECT_EQ(*d.qos.at("beckon/command").liveliness_ms, 400.0);
  for (const std::string bad : {"-1", "abc", "1e9"}) {
    try {
      host::load_deployment(config(bad), registry);
      ADD_FAILURE() << "liveliness_ms " << bad << " accepted";
    } catch (const host::ConfigError& e) {
      ASSERT_FALSE(e.diagnostics().empty());
      EXPECT_TRUE(has(e.diagnostics()[0].message, "liveliness_ms must be a number")) << e.diagnostics()[0].str();
    }
  }
  const host::QosPtr w = host::make_qos(BECKON_QOS_COMMAND, &d.qos.at("beckon/command"), BECKON_WRITES);
  const host::QosPtr r = host::make_qos(BECKON_QOS_COMMAND, &d.qos.at("beckon/command"), BECKON_READS);
  dds_liveliness_kind_t kind{};
  dds_duration_t lease = 0;
  ASSERT_TRUE(dds_qget_liveliness(w.get(), &kind, &lease));
  EXPECT_EQ(kind, DDS_LIVELINESS_AUTOMATIC);
  EXPECT_EQ(lease, DDS_MSECS(400));
  EXPECT_FALSE(dds_qget_liveliness(r.get(), &kind, &lease)) << "readers keep the default: they match any writer";
}

}  // namespace
}  // namespace beckon::test
