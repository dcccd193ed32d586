// backend.diffdrive_sim: a simulated differential-drive base. Unicycle kinematics integrated on
// exact arcs, velocity and acceleration limits, a cmd_vel watchdog, and goal motions from intents
// ("forward 2 m", "left 90 degrees") that brake so they stop on the goal. Only the host clock is
// read, so the replay clock reproduces every run exactly.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "beckon/geometry/angles.hpp"
#include "beckon/geometry/ros.hpp"
#include "beckon/nav/motion.hpp"
#include "beckon/plugin.hpp"
#include "beckon/text/format.hpp"

namespace {

constexpr double kGoalTolerance = 1e-9;  // m or rad left that counts as arrived

using beckon::geometry::degrees;
using beckon::geometry::radians;
using beckon::text::fixed;

// "1.5" -> 1.5; nothing for text that is not a finite number >= 0.
std::optional<double> non_negative_number(std::string_view text) {
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value) || value < 0)
    return std::nullopt;
  return value;
}

// A motion that ends by itself once its distance or angle is covered.
struct Goal {
  std::string description;  // "forward 2 m", for the log
  bool turn = false;        // rotate in place, else drive straight
  double direction = 1;     // +1 forward / counter-clockwise, -1 backward / clockwise
  double amount = 0;        // m or rad to cover, >= 0
  double covered = 0;       // m or rad covered so far along direction
};

}  // namespace

class DiffDriveSim : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "backend.diffdrive_sim",
        .kind = beckon::Kind::backend,
        .version = "1.0.0",
        .description =
            "Simulated differential-drive robot: drives from cmd_vel (with a watchdog) or from "
            "intents "
            "(forward/backward a distance, left/right an angle, stop, slower, faster), within "
            "velocity "
            "and acceleration limits, and publishes its odometry.",
        .license = "Apache-2.0",
        .params =
            {Param::real("max_linear", 0.5, "linear speed limit").range(0, 10).unit("m/s"),
             Param::real("max_angular", 2.0, "angular speed limit").range(0, 20).unit("rad/s"),
             Param::real("max_linear_accel", 1.0, "linear acceleration limit")
                 .range(0.01, 100)
                 .unit("m/s^2"),
             Param::real("max_angular_accel", 3.0, "angular acceleration limit")
                 .range(0.01, 100)
                 .unit("rad/s^2"),
             Param::real("rate", 50, "integration and odometry rate").range(1, 1000).unit("Hz"),
             Param::real("watchdog", 0.5, "stop this long after the last cmd_vel Twist")
                 .range(0.01, 60)
                 .unit("s"),
             Param::real("speed", 0.2, "linear speed of intent motions (slower/faster scale it)")
                 .range(0, 10)
                 .unit("m/s"),
             Param::real("turn_speed", 0.8,
                         "angular speed of intent turns (slower/faster scale it)")
                 .range(0, 20)
                 .unit("rad/s"),
             Param::real("default_distance", 0.5,
                         "forward/backward distance when the intent gives none")
                 .range(0, 100)
                 .unit("m"),
             Param::real("default_angle", 90, "left/right angle when the intent gives none")
                 .range(0, 3600)
                 .unit("deg"),
             Param::real("print_period", 1.0,
                         "log the pose this often while moving; 0 = only on events")
                 .range(0, 3600)
                 .unit("s"),
             Param::string("frame_id", "odom", "odometry frame (header.frame_id)"),
             Param::string("child_frame_id", "base_link", "robot frame (child_frame_id)")},
        .topics = {
            beckon::reads<geometry_msgs_msg_dds__Twist_>(
                "cmd_vel", "rt/cmd_vel", beckon::Qos::command,
                "streamed velocity: linear.x m/s, angular.z rad/s"),
            beckon::reads<beckon_msg_Intent>(
                "intent", "beckon/intent", beckon::Qos::command,
                "forward, backward, left, right, stop, slower, faster"),
            beckon::writes<nav_msgs_msg_dds__Odometry_>("odom", "rt/odom", beckon::Qos::sensor,
                                                        "pose (yaw quaternion) and twist, at rate"),
            beckon::writes<beckon_msg_Odometry>("pose", "beckon/odom", beckon::Qos::sensor,
                                                "planar pose and velocity, at rate")}};
  }

  void on_configure() override {
    max_linear_ = param<double>("max_linear");
    max_angular_ = param<double>("max_angular");
    linear_accel_ = param<double>("max_linear_accel");
    angular_accel_ = param<double>("max_angular_accel");
    period_s_ = 1.0 / param<double>("rate");
    watchdog_ns_ = beckon::to_nanoseconds(param<double>("watchdog")).count();
    speed_ = limited("speed", param<double>("speed"), max_linear_, "max_linear");
    turn_speed_ = limited("turn_speed", param<double>("turn_speed"), max_angular_, "max_angular");
    default_distance_ = param<double>("default_distance");
    default_angle_ = radians(param<double>("default_angle"));
    print_period_ns_ = beckon::to_nanoseconds(param<double>("print_period")).count();
    frame_id_ = param<std::string>("frame_id");
    child_frame_id_ = param<std::string>("child_frame_id");

    // A fresh configuration starts at the origin, at rest.
    pose_ = {};
    linear_ = angular_ = 0;
    mode_ = Mode::idle;
    goal_.reset();
    announce_rest_ = false;

    odom_ = publisher<nav_msgs_msg_dds__Odometry_>("odom");
    pose_out_ = publisher<beckon_msg_Odometry>("pose");
    subscribe<geometry_msgs_msg_dds__Twist_>("cmd_vel", [this](const geometry_msgs_msg_dds__Twist_& t) { on_twist(t); });
    subscribe<beckon_msg_Intent>("intent", [this](const beckon_msg_Intent& i) { on_intent(i); });
    step_timer_ = every(beckon::to_nanoseconds(period_s_), [this] { step(); });
  }

  void on_activate() override {
    active_ = true;
    last_step_ns_ = last_print_ns_ = now_ns();
    publish_odometry();
  }

  void on_deactivate() override { halt("deactivated"); }
  void on_shutdown() override {
    if (active_) halt("shut down");  // shutdown straight from active
  }
  bool on_error() override {
    active_ = false;
    linear_ = angular_ = 0;
    return true;
  }

 private:
  enum class Mode { idle, stream, goal };

  double limited(const char* what, double value, double limit, const char* limit_name) const {
    if (value <= limit) return value;
    log_warn(what, " ", value, " is above ", limit_name, " ", limit, "; using ", limit);
    return limit;
  }

  std::string pose_text() const {
    return "pose x=" + fixed(pose_.x, 3) + " y=" + fixed(pose_.y, 3) + " yaw=" + fixed(degrees(pose_.yaw), 1) + "deg";
  }

  // Stop dead (no ramp) and say where: the robot must not coast once it is not being driven.
  void halt(const char* why) {
    active_ = false;
    linear_ = angular_ = 0;
    mode_ = Mode::idle;
    goal_.reset();
    publish_odometry();
    log_info(why, ": stopped at ", pose_text());
  }

  void on_twist(const geometry_msgs_msg_dds__Twist_& twist) {
    const double v = twist.linear_.x_;
    const double w = twist.angular_.z_;
    if (!std::isfinite(v) || !std::isfinite(w)) {  // the SDK drops these on command QoS; a remap may not
      reject("cmd_vel", "non-finite velocity");
      return;
    }
    if (mode_ == Mode::goal) log_info("cmd_vel takes over from '", goal_->description, "'");
    goal_.reset();
    mode_ = Mode::stream;
    stream_linear_ = std::clamp(v, -max_linear_, max_linear_);
    stream_angular_ = std::clamp(w, -max_angular_, max_angular_);
    last_twist_ns_ = now_ns();
  }

  void on_intent(const beckon_msg_Intent& intent) {
    const std::string action(beckon::str(intent.action));
    if (action == "forward" || action == "backward") {
      const auto distance = slot_amount(intent, "distance", default_distance_, 1.0);
      if (!distance) return;
      start_goal({action + " " + fixed(*distance, 3) + " m", false, action == "forward" ? 1.0 : -1.0, *distance, 0},
                 "at " + fixed(speed_, 2) + " m/s");
    } else if (action == "left" || action == "right") {
      const auto angle = slot_amount(intent, "angle", default_angle_, std::numbers::pi / 180.0);
      if (!angle) return;
      start_goal({action + " " + fixed(degrees(*angle), 1) + " deg", true, action == "left" ? 1.0 : -1.0, *angle, 0},
                 "at " + fixed(turn_speed_, 2) + " rad/s");
    } else if (action == "stop") {
      mode_ = Mode::idle;
      goal_.reset();
      announce_rest_ = linear_ != 0 || angular_ != 0;
      log_info("stop at ", pose_text());
    } else if (action == "slower" || action == "faster") {
      const double factor = action == "slower" ? 0.7 : 1.3;
      speed_ = std::min(speed_ * factor, max_linear_);
      turn_speed_ = std::min(turn_speed_ * factor, max_angular_);
      log_info(action, ": speed ", fixed(speed_, 2), " m/s, turn speed ", fixed(turn_speed_, 2), " rad/s at ",
               pose_text());
    } else {
      log_info("ignoring intent '", beckon::printable(action), "' at ", pose_text());
    }
  }

  // The slot's value times unit, or fallback when absent; nothing (and a warning) when unusable.
  std::optional<double> slot_amount(const beckon_msg_Intent& intent, std::string_view key, double fallback,
                                    double unit) const {
    const std::string text = beckon::slot(intent.slots, key);
    if (text.empty()) return fallback;
    const auto value = non_negative_number(text);
    if (!value) {
      log_warn("ignoring '", beckon::printable(beckon::str(intent.action)), "': ", key, " '", beckon::printable(text),
               "' is not a number >= 0");
      return std::nullopt;
    }
    return *value * unit;
  }

  void start_goal(Goal goal, const std::string& how) {
    log_info(goal.description, " ", how, " from ", pose_text());
    goal_ = std::move(goal);
    mode_ = Mode::goal;
    announce_rest_ = false;
  }

  // One integration step: pick the target velocity, ramp towards it, move, publish.
  void step() {
    const std::int64_t now = now_ns();
    // Host time between ticks, bounded so a stalled executor cannot teleport the robot.
    const double dt = std::clamp(static_cast<double>(now - last_step_ns_) * 1e-9, 0.0, 4 * period_s_);
    last_step_ns_ = now;

    if (mode_ == Mode::stream && now - last_twist_ns_ > watchdog_ns_) {
      log_info("cmd_vel silent for ", fixed(static_cast<double>(watchdog_ns_) * 1e-9, 2), " s: stopping at ",
               pose_text());
      mode_ = Mode::idle;
      announce_rest_ = true;
    }

    double target_linear = 0;
    double target_angular = 0;
    if (mode_ == Mode::stream) {
      target_linear = stream_linear_;
      target_angular = stream_angular_;
    } else if (mode_ == Mode::goal) {
      const double remaining = goal_->amount - goal_->covered;
      if (goal_->turn)
        target_angular = goal_->direction * std::min(turn_speed_, beckon::nav::braking_speed(remaining, angular_accel_, period_s_));
      else
        target_linear = goal_->direction * std::min(speed_, beckon::nav::braking_speed(remaining, linear_accel_, period_s_));
    }
    const bool was_moving = linear_ != 0 || angular_ != 0;
    const double previous = goal_ && goal_->turn ? angular_ : linear_;
    linear_ = beckon::nav::ramp(linear_, target_linear, linear_accel_ * dt);
    angular_ = beckon::nav::ramp(angular_, target_angular, angular_accel_ * dt);

    bool arrived = false;
    if (mode_ == Mode::goal) {
      const double remaining = goal_->amount - goal_->covered;
      double& velocity = goal_->turn ? angular_ : linear_;
      const double accel = goal_->turn ? angular_accel_ : linear_accel_;
      if (goal_->direction * velocity * dt >= remaining) {
        // Cover just what is left, unless that would brake harder than accel allows (a goal
        // shorter than the stopping distance): then overshoot, as a real robot would.
        if (dt > 0) {
          const double needed = std::max(remaining, 0.0) / dt;
          const double slowest = std::max(goal_->direction * previous - accel * dt, 0.0);
          velocity = goal_->direction * std::max(needed, slowest);
        }
        arrived = true;
      } else if (remaining <= kGoalTolerance) {
        arrived = true;  // nothing left (a zero goal, say); any residual motion ramps down idle
      }
      goal_->covered += goal_->direction * velocity * dt;
    }
    pose_ = beckon::nav::drive(pose_, linear_, angular_, dt);
    publish_odometry();

    const bool moving = linear_ != 0 || angular_ != 0;
    if (arrived) {
      log_info("done ", goal_->description, ": ", pose_text());
      goal_.reset();
      mode_ = Mode::idle;
      // It still moves at one braking step's speed; the next step brings it to rest.
    } else if (!moving && was_moving && announce_rest_) {
      log_info("at rest: ", pose_text());
      announce_rest_ = false;
    } else if (moving && print_period_ns_ > 0) {
      if (!was_moving) last_print_ns_ = now;
      if (now - last_print_ns_ >= print_period_ns_) {
        log_info(pose_text(), " v=", fixed(linear_, 2), " m/s w=", fixed(angular_, 2), " rad/s");
        last_print_ns_ = now;
      }
    }
  }

  void publish_odometry() {
    const std::int64_t now = now_ns();
    beckon::Sample<nav_msgs_msg_dds__Odometry_> odom;
    beckon::set_stamp(odom->header_, now, frame_id_);
    beckon::assign(odom->child_frame_id_, child_frame_id_);
    odom->pose_.pose_.position_.x_ = pose_.x;
    odom->pose_.pose_.position_.y_ = pose_.y;
    odom->pose_.pose_.orientation_ = beckon::geometry::yaw_quaternion(pose_.yaw);
    odom->twist_.twist_.linear_.x_ = linear_;
    odom->twist_.twist_.angular_.z_ = angular_;
    odom_.publish(*odom);

    beckon::Sample<beckon_msg_Odometry> pose;
    beckon::set_stamp(pose->header, now, frame_id_);
    pose->x = pose_.x;
    pose->y = pose_.y;
    pose->yaw = pose_.yaw;
    pose->linear = linear_;
    pose->angular = angular_;
    pose_out_.publish(*pose);
  }

  // Configuration.
  double max_linear_ = 0;
  double max_angular_ = 0;
  double linear_accel_ = 1;
  double angular_accel_ = 1;
  double period_s_ = 0.02;
  std::int64_t watchdog_ns_ = 0;
  double default_distance_ = 0;
  double default_angle_ = 0;
  std::int64_t print_period_ns_ = 0;
  std::string frame_id_;
  std::string child_frame_id_;

  // Simulation state.
  beckon::geometry::Pose2D pose_;  // yaw in [-pi, pi]
  double linear_ = 0;   // m/s, current
  double angular_ = 0;  // rad/s, current
  double speed_ = 0;       // intent motion speeds, changed by slower/faster
  double turn_speed_ = 0;
  Mode mode_ = Mode::idle;
  std::optional<Goal> goal_;
  double stream_linear_ = 0;
  double stream_angular_ = 0;
  std::int64_t last_twist_ns_ = 0;
  std::int64_t last_step_ns_ = 0;
  std::int64_t last_print_ns_ = 0;
  bool announce_rest_ = false;  // log the pose once the robot has come to rest after a stop
  bool active_ = false;

  beckon::Publisher<nav_msgs_msg_dds__Odometry_> odom_;
  beckon::Publisher<beckon_msg_Odometry> pose_out_;
  beckon::Timer step_timer_;  // the integration step, while configured
};

BECKON_PLUGIN(DiffDriveSim)
