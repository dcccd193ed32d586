// backend.scitos: the MetraLabs Scitos G5 over ROS 2's own DDS types (REFERENCE.md §1-2), and the
// only place fusion.interpreter's decisions reach the robot. Velocity becomes geometry_msgs/Twist
// on rt/cmd_vel within the Scitos limits; navigation goals become nav2's geometry_msgs/PoseStamped
// on rt/goal_pose (frame map); RoboHead joint commands go to rt/head/commanded_state. Seed 001's
// stop node is a latched state (MotorSafety) that a spoken stop or the bumper engages: it drops
// every motion and cancels navigation until a reset is asked for and the bumper has cleared, and
// is published transient-local, so a late subscriber still sees it. (The robot's own firmware
// motor stop is separate: see the README.)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "beckon/geometry/ros.hpp"
#include "beckon/plugin.hpp"
#include "beckon/text/format.hpp"
#include "safety.hpp"

namespace {

using beckon::geometry::Pose2D;
using beckon::text::fixed;

// RoboHead joints (scitos_drivers' ScitosHead) and the range each command is clamped to: degrees
// for the head and eyes (seed 001 §3: the head tilts +20°/-7° and turns 350°), percent open for
// the eyelids. HeadLight and Leds are beckon's own names (0 off, 1 on, 2 blink); the real driver
// takes lights as a scitos_msgs type, so they go out on their own topic.
struct JointRange {
  std::string_view name;
  double min, max;
  bool light;
};
constexpr JointRange kHeadJoints[] = {
    {"HeadPan", 0, 360, false},     {"HeadTilt", -7, 20, false},   {"EyesPan", -100, 100, false},
    {"EyesTilt", -100, 100, false}, {"EyeLidLeft", 0, 100, false}, {"EyeLidRight", 0, 100, false},
    {"HeadLight", 0, 2, true},      {"Leds", 0, 2, true},
};

}  // namespace

class Scitos : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    using beckon::Qos;
    return {
        .name = "backend.scitos",
        .kind = beckon::Kind::backend,
        .version = "1.0.0",
        .description =
            "Drives a MetraLabs Scitos G5 over ROS 2's DDS types: velocity as Twist on rt/cmd_vel "
            "within "
            "1.4 m/s and 200 deg/s, navigation goals as nav2 PoseStamped on rt/goal_pose (frame "
            "map), "
            "RoboHead "
            "joints on rt/head/commanded_state; a spoken stop or the bumper latches a motor stop "
            "(published "
            "transient-local) that drops all motion and cancels navigation until a reset with the "
            "bumper clear.",
        .license = "Apache-2.0",
        .params = {Param::real("max_linear", 1.4,
                               "linear speed limit (the Scitos G5's 1.4 m/s at most)")
                       .range(0.01, 1.4)
                       .unit("m/s"),
                   Param::real("max_angular", 3.49,
                               "angular speed limit (the Scitos G5's 200 deg/s at most)")
                       .range(0.01, 3.49)
                       .unit("rad/s"),
                   Param::real("rate", 20, "velocity republish rate while driving")
                       .range(1, 100)
                       .unit("Hz"),
                   Param::integer("stop_repeats", 3,
                                  "zero velocity is written this many times (ticks) on a stop")
                       .range(1, 20),
                   Param::string("frame_id", "map", "frame of navigation goals (nav2: map)"),
                   Param::real("pose_timeout", 1.0,
                               "odometry older than this is unknown: goals are refused without it")
                       .range(0.05, 60)
                       .unit("s"),
                   Param::boolean(
                       "speak", true,
                       "say why a reset was refused and that the bumper stopped the robot")},
        .topics = {
            beckon::reads<beckon_msg_VelocityCommand>(
                "velocity", "beckon/velocity", Qos::command,
                "drive at linear/angular for duration s (0: until the next command)"),
            beckon::reads<geometry_msgs_msg_dds__PoseStamped_>("goal", "beckon/goal", Qos::command,
                                                               "navigation goal, frame map"),
            beckon::reads<beckon_msg_Intent>(
                "command", "beckon/command", Qos::command,
                "action stop (engages the latched stop) or reset (releases it)"),
            beckon::reads<sensor_msgs_msg_dds__JointState_>(
                "head_command", "beckon/head", Qos::command,
                "RoboHead joints by name, degrees / percent"),
            beckon::reads<std_msgs_msg_dds__Bool_>(
                "bumper", "rt/bumper", Qos::sensor,
                "the robot's bumper (std_msgs/Bool): true while pressed"),
            beckon::reads<nav_msgs_msg_dds__Odometry_>(
                "odom", "rt/odom", Qos::sensor, "pose, to cancel a goal where the robot stands"),
            beckon::writes<geometry_msgs_msg_dds__Twist_>("cmd_vel", "rt/cmd_vel", Qos::command,
                                                          "ROS 2 geometry_msgs/Twist"),
            beckon::writes<geometry_msgs_msg_dds__PoseStamped_>(
                "goal_pose", "rt/goal_pose", Qos::command,
                "nav2 goal (geometry_msgs/PoseStamped, frame map)"),
            beckon::writes<std_msgs_msg_dds__Bool_>(
                "stopped", "rt/motor_stop", Qos::state,
                "the latched motor stop: true while on (transient-local)"),
            beckon::writes<sensor_msgs_msg_dds__JointState_>(
                "head", "rt/head/commanded_state", Qos::command,
                "RoboHead joints (scitos_drivers' ScitosHead)"),
            beckon::writes<sensor_msgs_msg_dds__JointState_>(
                "lights", "rt/head/lights", Qos::command,
                "HeadLight and Leds: 0 off, 1 on, 2 blink"),
            beckon::writes<std_msgs_msg_dds__String_>("say", "rt/beckon/say", Qos::command,
                                                      "what the robot says about its stop")}};
  }

  void on_configure() override {
    // A stop stays on across a cleanup and configure: only a reset releases it.
    const bool was_stopped = safety_.state().stopped;
    safety_ =
        beckon::scitos::MotorSafety({param<double>("max_linear"), param<double>("max_angular")});
    if (was_stopped) safety_.engage("kept across a reconfigure");
    period_s_ = 1.0 / param<double>("rate");
    stop_repeats_ = param<int>("stop_repeats");
    frame_id_ = param<std::string>("frame_id");
    pose_timeout_ns_ = beckon::to_nanoseconds(param<double>("pose_timeout")).count();
    speak_ = param<bool>("speak");
    driving_.reset();
    goal_.reset();
    odom_.reset();
    warned_pose_ = false;
    zeros_pending_ = 0;

    cmd_vel_ = publisher<geometry_msgs_msg_dds__Twist_>("cmd_vel");
    goal_out_ = publisher<geometry_msgs_msg_dds__PoseStamped_>("goal_pose");
    stopped_out_ = publisher<std_msgs_msg_dds__Bool_>("stopped");
    head_out_ = publisher<sensor_msgs_msg_dds__JointState_>("head");
    lights_out_ = publisher<sensor_msgs_msg_dds__JointState_>("lights");
    say_out_ = publisher<std_msgs_msg_dds__String_>("say");
    subscribe<beckon_msg_Intent>("command", [this](const beckon_msg_Intent& i) { on_command(i); });
    subscribe<beckon_msg_VelocityCommand>(
        "velocity", [this](const beckon_msg_VelocityCommand& v) { on_velocity(v); });
    subscribe<geometry_msgs_msg_dds__PoseStamped_>(
        "goal", [this](const geometry_msgs_msg_dds__PoseStamped_& g) { on_goal(g); });
    subscribe<sensor_msgs_msg_dds__JointState_>(
        "head_command", [this](const sensor_msgs_msg_dds__JointState_& j) { on_head(j); });
    subscribe<std_msgs_msg_dds__Bool_>(
        "bumper", [this](const std_msgs_msg_dds__Bool_& b) { on_bumper(b.data_); });
    subscribe<nav_msgs_msg_dds__Odometry_>(
        "odom", [this](const nav_msgs_msg_dds__Odometry_& o) { on_odom(o); });
    watch_liveliness("velocity", [this](const beckon::Liveliness& l) {
      if (driving_ && (l.lapsed() || l.left())) halt_driving("the velocity source is gone");
    });
    tick_timer_ = every(beckon::to_nanoseconds(period_s_), [this] { tick(); });
    publish_state();
  }

  void on_deactivate() override { halt_now("deactivated"); }

  void on_shutdown() override {
    if (cmd_vel_.valid()) halt_now("shut down");
  }

  bool on_error() override {
    if (cmd_vel_.valid()) halt_now("error");  // a callback threw: nothing keeps moving
    return true;
  }

 private:
  // --- inputs ----------------------------------------------------------------------------------

  void on_command(const beckon_msg_Intent& intent) {
    const std::string_view action = beckon::str(intent.action);
    if (action == "stop") {
      // Zero first: the stop's latency is how soon the wire sees it.
      const bool engaged = safety_.engage("spoken stop");
      halt_all("stop");
      if (engaged) publish_state();
    } else if (action == "reset") {
      std::string why;
      if (!safety_.state().stopped) {
        log_info("reset: the stop is not on");
      } else if (safety_.reset(&why)) {
        log_info("stop released");
        publish_state();
        say("My stop is released");
      } else {
        log_warn("reset refused: ", why);
        say("I cannot release my stop: " + why.substr(why.find(": ") + 2));
      }
    } else {
      reject("command", "unknown action '" + beckon::printable(action, 40) + "' (stop or reset)");
    }
  }

  void on_velocity(const beckon_msg_VelocityCommand& v) {
    if (safety_.state().stopped) {
      reject("velocity", "the motor stop is on");
      return;
    }
    if (v.duration < 0) {
      reject("velocity", "negative duration");
      return;
    }
    if (goal_) cancel_goal("velocity command");
    const beckon::scitos::Velocity limited = safety_.command({v.linear, v.angular});
    if (limited.linear != v.linear || limited.angular != v.angular)
      log_warn("velocity ", fixed(v.linear, 2), " m/s ", fixed(v.angular, 2), " rad/s limited to ",
               fixed(limited.linear, 2), " m/s ", fixed(limited.angular, 2), " rad/s");
    if (limited.linear == 0 && limited.angular == 0) {
      halt_driving("zero velocity");
      return;
    }
    driving_ = Drive{limited, v.duration > 0 ? now_ns() + beckon::to_nanoseconds(v.duration).count() : 0};
    write_twist(limited);
  }

  void on_goal(const geometry_msgs_msg_dds__PoseStamped_& goal) {
    if (safety_.state().stopped) {
      reject("goal", "the motor stop is on");
      return;
    }
    const std::string_view frame = beckon::str(goal.header_.frame_id_);
    if (!frame.empty() && frame != frame_id_) {
      reject("goal", "frame '" + beckon::printable(frame, 40) + "' is not " + frame_id_);
      return;
    }
    const double yaw = beckon::geometry::yaw_of(goal.pose_.orientation_);
    if (!std::isfinite(yaw)) {
      reject("goal", "zero quaternion");
      return;
    }
    if (!pose_fresh()) {
      // Without it a stop could not cancel the goal.
      reject("goal", odom_ ? "the pose is out of date" : "no pose in the map frame yet");
      return;
    }
    if (driving_) halt_driving("navigation goal");
    goal_ = Pose2D{goal.pose_.position_.x_, goal.pose_.position_.y_, yaw};
    send_goal(*goal_);
    log_info("goal x=", fixed(goal_->x, 2), " y=", fixed(goal_->y, 2),
             " yaw=", fixed(beckon::geometry::degrees(yaw), 0), "deg");
  }

  void on_head(const sensor_msgs_msg_dds__JointState_& in) {
    const std::uint32_t n = in.name_._length;
    if (in.position_._length != n) {
      reject("head_command", "name and position have different lengths");
      return;
    }
    std::vector<std::string> head_names, light_names;
    std::vector<double> head_pos, light_pos;
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::string_view name = beckon::str(in.name_._buffer[i]);
      const auto* joint = std::find_if(std::begin(kHeadJoints), std::end(kHeadJoints),
                                       [&](const JointRange& j) { return j.name == name; });
      if (joint == std::end(kHeadJoints)) {
        reject("head_command", "unknown joint '" + beckon::printable(name, 40) + "'");
        return;
      }
      const double position = std::clamp(in.position_._buffer[i], joint->min, joint->max);
      (joint->light ? light_names : head_names).emplace_back(name);
      (joint->light ? light_pos : head_pos).push_back(position);
    }
    if (!head_names.empty()) publish_joints(head_out_, head_names, head_pos);
    if (!light_names.empty()) publish_joints(lights_out_, light_names, light_pos);
  }

  void on_bumper(bool pressed) {
    const bool was = safety_.state().hazards.count("bumper") > 0;
    if (safety_.hazard("bumper", pressed)) {
      halt_all("bumper");
      publish_state();
      say("My bumper was hit. I stopped. Say reset when the way is clear");
    } else if (was && !pressed) {
      log_info("bumper released",
               safety_.state().stopped ? "; the stop stays on until a reset" : "");
    }
  }

  void on_odom(const nav_msgs_msg_dds__Odometry_& o) {
    std::string why;
    const auto pose = beckon::geometry::planar_pose(o, frame_id_, &why);
    if (!pose) {
      // A cancel is a goal where the robot stands, in the goals' frame: a pose in another frame
      // would send the robot somewhere else.
      if (!warned_pose_) log_warn("odometry ignored: ", why, " (remap 'odom' to a localised pose)");
      warned_pose_ = true;
      reject("odom", why);
      return;
    }
    odom_ = *pose;
    odom_ns_ = now_ns();
  }

  bool pose_fresh() const { return odom_ && now_ns() - odom_ns_ <= pose_timeout_ns_; }

  // --- outputs ---------------------------------------------------------------------------------

  void tick() {
    if (driving_) {
      if (driving_->until_ns > 0 && now_ns() >= driving_->until_ns) {
        halt_driving("duration over");
        return;
      }
      write_twist(driving_->velocity);
    } else if (zeros_pending_ > 0) {
      write_twist({});
      --zeros_pending_;
    }
  }

  // Stops direct driving: zero now and on the next stop_repeats - 1 ticks.
  void halt_driving(const std::string& why) {
    if (driving_) log_info("halt (", why, ")");
    driving_.reset();
    write_twist({});
    zeros_pending_ = stop_repeats_ - 1;
  }

  // No more ticks follow (deactivate, shutdown, error): every zero goes out now.
  void halt_now(const std::string& why) {
    halt_all(why);
    for (; zeros_pending_ > 0; --zeros_pending_) write_twist({});
  }

  void halt_all(const std::string& why) {
    halt_driving(why);
    if (goal_) cancel_goal(why);
  }

  // nav2 takes a new goal as a pre-emption of the old; one where the robot stands ends at once.
  // The goal stays "sent" until this: it is never taken as reached here, since the robot may
  // still be turning or on its last centimetres, and a goal where the robot stands costs nothing.
  void cancel_goal(const std::string& why) {
    goal_.reset();
    if (pose_fresh()) {
      send_goal(*odom_);
      log_info("navigation cancelled (", why, ")");
    } else {
      log_error("navigation cancel (", why,
                ") without a current pose: no goal to pre-empt it with");
    }
  }

  void send_goal(const Pose2D& p) {
    beckon::Sample<geometry_msgs_msg_dds__PoseStamped_> g;
    beckon::set_stamp(g->header_, now_ns(), frame_id_);
    g->pose_.position_.x_ = p.x;
    g->pose_.position_.y_ = p.y;
    g->pose_.orientation_ = beckon::geometry::yaw_quaternion(p.yaw);
    goal_out_.publish(*g);
  }

  // The only place a velocity reaches the wire: through the motor safety (zero while stopped).
  void write_twist(beckon::scitos::Velocity v) {
    const beckon::scitos::Velocity safe = safety_.command(v);
    geometry_msgs_msg_dds__Twist_ t{};
    t.linear_.x_ = safe.linear;
    t.angular_.z_ = safe.angular;
    cmd_vel_.publish(t);
  }

  void publish_state() {
    const std_msgs_msg_dds__Bool_ b{safety_.state().stopped};
    stopped_out_.publish(b);
    log_info("motor stop ", b.data_ ? "on (" + safety_.state().reason + ")" : std::string("off"));
  }

  void publish_joints(const beckon::Publisher<sensor_msgs_msg_dds__JointState_>& out,
                      const std::vector<std::string>& names, const std::vector<double>& positions) {
    beckon::Sample<sensor_msgs_msg_dds__JointState_> j;
    beckon::set_stamp(j->header_, now_ns(), "");
    beckon::assign(j->name_, names);
    beckon::assign(j->position_, positions);
    out.publish(*j);
  }

  void say(const std::string& text) {
    if (!speak_) return;
    beckon::Sample<std_msgs_msg_dds__String_> s;
    beckon::assign(s->data_, text);
    say_out_.publish(*s);
  }

  struct Drive {
    beckon::scitos::Velocity velocity;
    std::int64_t until_ns = 0;  // 0: until the next command
  };

  beckon::scitos::MotorSafety safety_;
  double period_s_ = 0.05;
  int stop_repeats_ = 3;
  std::string frame_id_ = "map";
  std::int64_t pose_timeout_ns_ = 0;
  bool speak_ = true;
  std::optional<Drive> driving_;
  std::optional<Pose2D> goal_;  // the navigation goal sent last, until it is cancelled
  std::optional<Pose2D> odom_;
  std::int64_t odom_ns_ = 0;  // host time of odom_
  bool warned_pose_ = false;
  int zeros_pending_ = 0;

  beckon::Publisher<geometry_msgs_msg_dds__Twist_> cmd_vel_;
  beckon::Publisher<geometry_msgs_msg_dds__PoseStamped_> goal_out_;
  beckon::Publisher<std_msgs_msg_dds__Bool_> stopped_out_;
  beckon::Publisher<sensor_msgs_msg_dds__JointState_> head_out_;
  beckon::Publisher<sensor_msgs_msg_dds__JointState_> lights_out_;
  beckon::Publisher<std_msgs_msg_dds__String_> say_out_;
  beckon::Timer tick_timer_;  // the control tick, while configured
};

BECKON_PLUGIN(Scitos)
