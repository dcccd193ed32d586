// backend.turtlebot: drives a ROS 2 TurtleBot 3/4 or Kobuki with nothing of ROS installed, over
// ROS 2's own DDS types: geometry_msgs/Twist (or TwistStamped) out on rt/cmd_vel, nav_msgs/Odometry
// in from rt/odom to close the loop on "turn by an angle" and "drive N metres". Intents from the
// fusion policy become motion plans (turn, then drive); the commanded velocity follows per-model
// limits and acceleration ramps and is republished at a steady rate while the robot moves. The
// robot gets zero velocity on stop, deactivate, shutdown, stale odometry, a silent or dead command
// source (DDS liveliness) and any command that cannot be executed safely.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "beckon/geometry/ros.hpp"
#include "beckon/nav/motion.hpp"
#include "beckon/plugin.hpp"
#include "beckon/text/format.hpp"

namespace {

constexpr double kForever = std::numeric_limits<double>::infinity();  // "until the next command"
constexpr double kHeadingGain = 1.0;       // 1/s: rad/s of correction per rad of heading error
constexpr double kHeadingShare = 0.25;     // of max_angular at most, for that correction
constexpr double kCruiseFloorShare = 0.05; // `slower` never takes a cruise speed below 5 % of the limit

using beckon::geometry::degrees;
using beckon::geometry::radians;
using beckon::geometry::wrap_radians;
using beckon::nav::ramp;
using beckon::text::fixed;

// Speed limits of the supported bases (REFERENCE.md §2 and the plugin's README).
struct Model {
  std::string_view name;
  double max_linear;   // m/s
  double max_angular;  // rad/s
};
constexpr Model kModels[] = {
    {"burger", 0.22, 2.84},  {"waffle", 0.26, 1.82}, {"waffle_pi", 0.26, 1.82},
    {"turtlebot4", 0.26, 1.0}, {"kobuki", 0.7, 3.14}, {"custom", 0, 0},
};

// A command that must not be executed; what() says why, for the log.
class BadCommand : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The number in slot `key`, or nothing when the intent has no such slot. Throws BadCommand for a
// value that is empty, not a number, or not finite.
std::optional<double> number_slot(const beckon_msg_Intent& intent, std::string_view key) {
  for (std::uint32_t i = 0; i < intent.slots._length; ++i) {
    if (beckon::str(intent.slots._buffer[i].key) != key) continue;
    std::string_view text = beckon::str(intent.slots._buffer[i].value);
    while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
    while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
    double value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value))
      throw BadCommand(std::string(key) + " '" + beckon::printable(text, 40) + "' is not a finite number");
    return value;
  }
  return std::nullopt;
}

// Where the robot is according to its odometry; its yaw is unwrapped (continuous across ±180°),
// so a turn of more than half a circle is measured whole.
using Pose = beckon::geometry::Pose2D;

// One part of a motion plan.
struct Segment {
  bool turn = false;       // rotate in place, else drive straight
  double direction = 1;    // +1 forward / counter-clockwise, -1 backward / clockwise
  double amount = 0;       // m or rad to cover, >= 0; kForever = until the next command
  // Set when the segment starts: where it started, and how much it has covered since.
  Pose start;
  double covered = 0;
  double last_step = 0;  // covered between the last two odometry samples

  bool closed_loop() const { return amount != kForever; }
};

struct Plan {
  std::string description;  // "forward 0.500 m", for the log
  std::deque<Segment> segments;
};

}  // namespace

class TurtleBot : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    std::vector<std::string> models;
    for (const Model& m : kModels) models.emplace_back(m.name);
    return {
        .name = "backend.turtlebot",
        .kind = beckon::Kind::backend,
        .version = "1.0.0",
        .description =
            "Drives a ROS 2 TurtleBot 3/4 or Kobuki over ROS 2's DDS types (no ROS needed): "
            "intents "
            "(forward, backward, left, right, turn, go, approach, stop, slower, faster) become "
            "Twist or "
            "TwistStamped velocity on rt/cmd_vel within the model's limits and acceleration ramps, "
            "closed "
            "on rt/odom; zero velocity on stop, deactivate, shutdown, stale odometry and a dead "
            "command source.",
        .license = "Apache-2.0",
        .params =
            {Param::string("model", "burger", "robot model: its speed limits").one_of(models),
             Param::real("max_linear", 0, "linear speed limit; 0 = the model's")
                 .range(0, 5)
                 .unit("m/s"),
             Param::real("max_angular", 0, "angular speed limit; 0 = the model's")
                 .range(0, 10)
                 .unit("rad/s"),
             Param::real("speed", 0.15,
                         "cruise linear speed (slower/faster scale it), capped at the limit")
                 .range(0, 5)
                 .unit("m/s"),
             Param::real("turn_speed", 0.8,
                         "cruise angular speed (slower/faster scale it), capped at the limit")
                 .range(0, 10)
                 .unit("rad/s"),
             Param::real("linear_accel", 0.5, "linear acceleration and braking ramp")
                 .range(0.01, 10)
                 .unit("m/s^2"),
             Param::real("angular_accel", 2.0, "angular acceleration and braking ramp")
                 .range(0.01, 30)
                 .unit("rad/s^2"),
             Param::real("rate", 20, "velocity republish and control rate while moving")
                 .range(1, 100)
                 .unit("Hz"),
             Param::boolean(
                 "stamped", false,
                 "write TwistStamped on port cmd_vel_stamped instead of Twist on cmd_vel "
                 "(TurtleBot3's enable_stamped_cmd_vel; Jazzy)"),
             Param::string("frame_id", "base_link", "header.frame_id of TwistStamped"),
             Param::real("default_angle", 90, "left/right angle when the intent gives none")
                 .range(0, 360)
                 .unit("deg"),
             Param::real("approach_distance", 1.0, "approach distance when the intent gives none")
                 .range(0, 10)
                 .unit("m"),
             Param::real("max_distance", 10, "distances above this are refused")
                 .range(0, 1000)
                 .unit("m"),
             Param::real("max_angle", 360, "angles above this (either sign) are refused")
                 .range(0, 3600)
                 .unit("deg"),
             Param::real("distance_tolerance", 0.01, "a drive is done this close to its goal")
                 .range(0.001, 0.5)
                 .unit("m"),
             Param::real("angle_tolerance", 1.0, "a turn is done this close to its goal")
                 .range(0.1, 30)
                 .unit("deg"),
             Param::real("odom_timeout", 0.5,
                         "stop a closed-loop motion when odometry is older than this")
                 .range(0.05, 10)
                 .unit("s"),
             Param::real("command_timeout", 0,
                         "stop any motion this long after the last command; 0 = never")
                 .range(0, 3600)
                 .unit("s"),
             Param::boolean(
                 "halt_on_source_exit", true,
                 "also stop when a command writer leaves in an orderly way (not only when its "
                 "liveliness lease lapses)"),
             Param::integer("stop_repeats", 3,
                            "zero velocity is written this many times (ticks) on a stop")
                 .range(1, 20),
             Param::real("print_period", 1.0,
                         "log the pose this often while moving; 0 = only on events")
                 .range(0, 3600)
                 .unit("s")},
        .topics = {
            beckon::reads<beckon_msg_Intent>("command", "beckon/command", beckon::Qos::command,
                                             "intents from the fusion policy"),
            beckon::reads<nav_msgs_msg_dds__Odometry_>(
                "odom", "rt/odom", beckon::Qos::sensor,
                "ROS 2 nav_msgs/Odometry (best effort: matches any writer)"),
            beckon::writes<geometry_msgs_msg_dds__Twist_>(
                "cmd_vel", "rt/cmd_vel", beckon::Qos::command,
                "ROS 2 geometry_msgs/Twist (stamped: false)"),
            beckon::writes<geometry_msgs_msg_dds__TwistStamped_>(
                "cmd_vel_stamped", "rt/cmd_vel_stamped", beckon::Qos::command,
                "ROS 2 geometry_msgs/TwistStamped (stamped: true); remap to rt/cmd_vel for Jazzy "
                "robots")}};
  }

  void on_configure() override {
    const std::string model = param<std::string>("model");
    const Model* m = std::find_if(std::begin(kModels), std::end(kModels), [&](const Model& k) { return k.name == model; });
    max_linear_ = param<double>("max_linear") > 0 ? param<double>("max_linear") : m->max_linear;
    max_angular_ = param<double>("max_angular") > 0 ? param<double>("max_angular") : m->max_angular;
    if (max_linear_ <= 0 || max_angular_ <= 0)
      throw beckon::Refused("model '" + model + "' has no limits of its own: set max_linear and max_angular");
    if (m->max_linear > 0 && (max_linear_ > m->max_linear || max_angular_ > m->max_angular))
      log_warn("limits ", fixed(max_linear_, 2), " m/s ", fixed(max_angular_, 2), " rad/s are above the ", model,
               "'s ", fixed(m->max_linear, 2), " m/s ", fixed(m->max_angular, 2), " rad/s");
    cruise_linear_ = capped("speed", param<double>("speed"), max_linear_);
    cruise_angular_ = capped("turn_speed", param<double>("turn_speed"), max_angular_);
    linear_accel_ = param<double>("linear_accel");
    angular_accel_ = param<double>("angular_accel");
    period_s_ = 1.0 / param<double>("rate");
    stamped_ = param<bool>("stamped");
    frame_id_ = param<std::string>("frame_id");
    default_angle_ = radians(param<double>("default_angle"));
    approach_distance_ = param<double>("approach_distance");
    max_distance_ = param<double>("max_distance");
    max_angle_ = radians(param<double>("max_angle"));
    distance_tolerance_ = param<double>("distance_tolerance");
    angle_tolerance_ = radians(param<double>("angle_tolerance"));
    odom_timeout_ns_ = beckon::to_nanoseconds(param<double>("odom_timeout")).count();
    command_timeout_ns_ = beckon::to_nanoseconds(param<double>("command_timeout")).count();
    halt_on_exit_ = param<bool>("halt_on_source_exit");
    stop_repeats_ = param<int>("stop_repeats");
    print_period_ns_ = beckon::to_nanoseconds(param<double>("print_period")).count();

    plan_.reset();
    linear_ = angular_ = 0;
    zeros_pending_ = 0;
    odom_.reset();
    twist_out_ = {};
    stamped_out_ = {};
    // Only the configured message type gets a writer: a ROS node sees one velocity publisher.
    if (stamped_)
      stamped_out_ = publisher<geometry_msgs_msg_dds__TwistStamped_>("cmd_vel_stamped");
    else
      twist_out_ = publisher<geometry_msgs_msg_dds__Twist_>("cmd_vel");
    subscribe<beckon_msg_Intent>("command", [this](const beckon_msg_Intent& i) { on_command(i); });
    subscribe<nav_msgs_msg_dds__Odometry_>("odom", [this](const nav_msgs_msg_dds__Odometry_& o) { on_odometry(o); });
    watch_liveliness("command", [this](const beckon::Liveliness& l) { on_source_liveliness(l); });
    tick_timer_ = every(beckon::to_nanoseconds(period_s_), [this] { tick(); });
    log_info(model, ": limits ", fixed(max_linear_, 2), " m/s ", fixed(max_angular_, 2), " rad/s, cruise ",
             fixed(cruise_linear_, 2), " m/s ", fixed(cruise_angular_, 2), " rad/s, ",
             stamped_ ? "TwistStamped" : "Twist", " at ", fixed(1.0 / period_s_, 0), " Hz");
  }

  void on_activate() override {
    active_ = true;
    plan_.reset();
    linear_ = angular_ = 0;
    last_tick_ns_ = last_command_ns_ = last_print_ns_ = now_ns();
  }

  void on_deactivate() override {
    halt("deactivated");
    flush_zeros();  // no more ticks while inactive: every zero goes out now
    active_ = false;
  }

  void on_shutdown() override {
    if (!configured()) return;
    halt("shut down");
    flush_zeros();
    active_ = false;
  }

  void on_cleanup() override {
    twist_out_ = {};  // the SDK releases the writers after this
    stamped_out_ = {};
  }

  bool on_error() override {
    if (configured()) {  // a callback threw: the robot must not keep the last velocity
      plan_.reset();
      linear_ = angular_ = 0;
      write_twist(0, 0);
    }
    active_ = false;
    return true;
  }

 private:
  bool configured() const { return twist_out_.valid() || stamped_out_.valid(); }
  bool moving() const { return plan_.has_value() || linear_ != 0 || angular_ != 0; }

  double capped(const char* what, double value, double limit) const {
    if (value <= limit) return value;
    log_warn(what, " ", fixed(value, 2), " is above the limit ", fixed(limit, 2), "; using ", fixed(limit, 2));
    return limit;
  }

  std::string pose_text() const {
    if (!odom_) return "pose unknown (no odometry)";
    return "pose x=" + fixed(odom_->x, 3) + " y=" + fixed(odom_->y, 3) +
           " yaw=" + fixed(degrees(wrap_radians(odom_->yaw)), 1) + "deg";
  }

  bool odometry_fresh() const { return odom_ && now_ns() - last_odom_ns_ <= odom_timeout_ns_; }

  // --- commands ------------------------------------------------------------------------------

  void on_command(const beckon_msg_Intent& intent) {
    last_command_ns_ = now_ns();
    const std::string action(beckon::str(intent.action));
    try {
      if (action == "stop") {
        halt("stop");
      } else if (action == "slower" || action == "faster") {
        change_speed(action == "slower" ? 0.7 : 1.3, action);
      } else if (action == "forward" || action == "backward") {
        const auto distance = distance_slot(intent, std::nullopt);
        Plan plan;
        plan.segments.push_back(drive(action == "forward" ? 1 : -1, distance.value_or(kForever)));
        plan.description = action + (distance ? " " + fixed(*distance, 3) + " m" : " until the next command");
        start(std::move(plan), "at " + fixed(cruise_linear_, 2) + " m/s");
      } else if (action == "left" || action == "right") {
        const double angle = angle_slot(intent, false).value_or(default_angle_);
        if (angle < 0) throw BadCommand("angle " + fixed(degrees(angle), 1) + " is negative (use turn for a signed angle)");
        turn_then_drive(action + " " + fixed(degrees(angle), 1) + " deg", action == "left" ? angle : -angle,
                        std::nullopt, false);
      } else if (action == "turn") {
        const auto angle = angle_slot(intent, true);
        turn_then_drive("turn " + fixed(degrees(*angle), 1) + " deg", *angle, std::nullopt, false);
      } else if (action == "go" || action == "approach") {
        const auto angle = angle_slot(intent, true);
        const auto distance = distance_slot(intent, action == "approach" ? std::optional(approach_distance_) : std::nullopt);
        turn_then_drive(action + ": turn " + fixed(degrees(*angle), 1) + " deg, then forward " +
                            (distance ? fixed(*distance, 3) + " m" : "until the next command"),
                        *angle, distance, true);
      } else {
        log_info("ignoring intent '", beckon::printable(action, 60), "' at ", pose_text());
      }
    } catch (const BadCommand& e) {
      // Never motion from a command that cannot be executed safely, nor the previous one's.
      log_warn("refusing '", beckon::printable(action, 60), "': ", e.what());
      halt("refused command");
    }
  }

  std::optional<double> distance_slot(const beckon_msg_Intent& intent, std::optional<double> fallback) const {
    auto d = number_slot(intent, "distance");
    if (!d) d = fallback;  // checked as well: approach_distance may exceed max_distance
    if (!d) return std::nullopt;
    if (*d < 0) throw BadCommand("distance " + fixed(*d, 3) + " m is negative");
    if (*d > max_distance_)
      throw BadCommand("distance " + fixed(*d, 3) + " m is above max_distance " + fixed(max_distance_, 3) + " m");
    return *d;
  }

  // Radians; required: absent is refused.
  std::optional<double> angle_slot(const beckon_msg_Intent& intent, bool required) const {
    const auto a = number_slot(intent, "angle");
    if (!a) {
      if (required) throw BadCommand("it needs an angle slot (degrees, positive = left)");
      return std::nullopt;
    }
    if (std::fabs(*a) > degrees(max_angle_))
      throw BadCommand("angle " + fixed(*a, 1) + " deg is beyond max_angle " + fixed(degrees(max_angle_), 1) + " deg");
    return radians(*a);
  }

  static Segment drive(double direction, double metres) { return Segment{false, direction, metres, {}, 0, 0}; }
  static Segment turn(double signed_rad) {
    return Segment{true, signed_rad < 0 ? -1.0 : 1.0, std::fabs(signed_rad), {}, 0, 0};
  }

  void turn_then_drive(std::string description, double signed_rad, std::optional<double> distance, bool then_drive) {
    Plan plan;
    plan.description = std::move(description);
    if (signed_rad != 0 || !then_drive) plan.segments.push_back(turn(signed_rad));
    if (then_drive) plan.segments.push_back(drive(1, distance.value_or(kForever)));
    start(std::move(plan), "at " + fixed(cruise_angular_, 2) + " rad/s" +
                               (then_drive ? ", " + fixed(cruise_linear_, 2) + " m/s" : ""));
  }

  void start(Plan plan, const std::string& how) {
    const bool needs_odometry =
        std::any_of(plan.segments.begin(), plan.segments.end(), [](const Segment& s) { return s.closed_loop(); });
    if (needs_odometry && !odometry_fresh())
      throw BadCommand(odom_ ? "odometry is stale (closed-loop motion needs rt/odom)"
                             : "no odometry yet (closed-loop motion needs rt/odom)");
    log_info(plan.description, " ", how, " from ", pose_text());
    plan_ = std::move(plan);
    zeros_pending_ = 0;
    begin_segment();
    finish_segments();  // a zero-length goal is done at once
  }

  void begin_segment() {
    if (!plan_ || plan_->segments.empty()) return;
    Segment& s = plan_->segments.front();
    s.start = odom_.value_or(Pose{});
    s.covered = s.last_step = 0;
  }

  void change_speed(double factor, const std::string& action) {
    cruise_linear_ = std::clamp(cruise_linear_ * factor, kCruiseFloorShare * max_linear_, max_linear_);
    cruise_angular_ = std::clamp(cruise_angular_ * factor, kCruiseFloorShare * max_angular_, max_angular_);
    log_info(action, ": cruise ", fixed(cruise_linear_, 3), " m/s, ", fixed(cruise_angular_, 3), " rad/s at ",
             pose_text());
  }

  // Zero now, whatever was going on, and say where: never a ramp down, never coasting.
  void halt(const std::string& why) {
    const bool was_moving = moving();
    plan_.reset();
    linear_ = angular_ = 0;
    write_twist(0, 0);
    zeros_pending_ = stop_repeats_ - 1;  // the rest on the next ticks: a lossy best-effort link
    if (why == "stop")
      log_info("stop at ", pose_text());
    else if (was_moving || why == "deactivated" || why == "shut down")
      log_info(why, ": stopped at ", pose_text());
  }

  void flush_zeros() {
    for (; zeros_pending_ > 0; --zeros_pending_) write_twist(0, 0);
  }

  // --- liveliness of the command source --------------------------------------------------------

  void on_source_liveliness(const beckon::Liveliness& l) {
    if (!active_) return;
    const std::string writers = " (" + std::to_string(l.alive) + " alive, " + std::to_string(l.not_alive) + " lapsed)";
    if (l.lapsed() || l.left()) {
      const std::string why = l.lapsed() ? "command source lost: liveliness lapsed" : "command source left";
      if (moving() && (l.lapsed() || halt_on_exit_))
        halt(why + writers);
      else
        log_info(why, writers, moving() ? ", motion continues (halt_on_source_exit: false)" : "", " at ", pose_text());
    } else if (l.alive_change > 0) {
      log_info("command source alive", writers);
    }
  }

  // --- odometry -----------------------------------------------------------------------------

  void on_odometry(const nav_msgs_msg_dds__Odometry_& odom) {
    const auto& p = odom.pose_.pose_.position_;
    const auto& q = odom.pose_.pose_.orientation_;
    const double norm = std::sqrt(q.x_ * q.x_ + q.y_ * q.y_ + q.z_ * q.z_ + q.w_ * q.w_);
    if (!std::isfinite(p.x_) || !std::isfinite(p.y_) || !std::isfinite(norm)) {
      reject("odom", "non-finite pose");
      return;
    }
    if (norm < 1e-6) {
      reject("odom", "zero quaternion");
      return;
    }
    // Yaw of the quaternion (ZYX convention), unwrapped against the previous sample.
    const double raw_yaw = beckon::geometry::yaw_of(q);
    const double yaw = odom_ ? odom_->yaw + wrap_radians(raw_yaw - raw_yaw_) : raw_yaw;
    raw_yaw_ = raw_yaw;
    odom_ = Pose{p.x_, p.y_, yaw};
    last_odom_ns_ = now_ns();
    if (!active_ || !plan_) return;
    update_progress();
    finish_segments();
  }

  void update_progress() {
    Segment& s = plan_->segments.front();
    if (!odom_) return;
    const double covered =
        s.turn ? s.direction * (odom_->yaw - s.start.yaw)
               // along the heading it started with, so an overshoot counts as past the goal
               : s.direction * ((odom_->x - s.start.x) * std::cos(s.start.yaw) + (odom_->y - s.start.y) * std::sin(s.start.yaw));
    s.last_step = covered - s.covered;
    s.covered = covered;
  }

  // Ends the segments whose goal is reached: passed, or within tolerance and as close as it will
  // get (the next odometry sample would be farther: remaining <= half a step), or within tolerance
  // and no longer approaching (a robot that stalls short of the goal).
  void finish_segments() {
    while (plan_ && !plan_->segments.empty()) {
      const Segment& s = plan_->segments.front();
      if (!s.closed_loop()) return;
      const double remaining = s.amount - s.covered;
      const bool close = remaining <= (s.turn ? angle_tolerance_ : distance_tolerance_);
      if (remaining > 0 && !(close && (s.last_step <= 0 || remaining <= s.last_step / 2))) return;
      // The finished axis stops now, so a turn does not bleed into the drive that follows.
      (s.turn ? angular_ : linear_) = 0;
      plan_->segments.pop_front();
      if (plan_->segments.empty()) {
        log_info("done ", plan_->description, ": ", pose_text());
        plan_.reset();
        linear_ = angular_ = 0;
        write_twist(0, 0);
        zeros_pending_ = stop_repeats_ - 1;
        return;
      }
      begin_segment();
    }
  }

  // --- control loop ---------------------------------------------------------------------------

  void tick() {
    const std::int64_t now = now_ns();
    const double dt = std::clamp(static_cast<double>(now - last_tick_ns_) * 1e-9, 0.0, 2 * period_s_);
    last_tick_ns_ = now;

    if (plan_ && command_timeout_ns_ > 0 && now - last_command_ns_ > command_timeout_ns_) {
      halt("no command for " + fixed(static_cast<double>(command_timeout_ns_) * 1e-9, 2) + " s");
      return;
    }
    if (plan_ && plan_->segments.front().closed_loop() && !odometry_fresh()) {
      halt("odometry stale for " + fixed(static_cast<double>(now - last_odom_ns_) * 1e-9, 2) + " s during '" +
           plan_->description + "'");
      return;
    }

    double target_linear = 0;
    double target_angular = 0;
    if (plan_) {
      const Segment& s = plan_->segments.front();
      // Braking curve sqrt(2 a d), from where the robot will be at the next tick (this command
      // holds until then), so it reaches the goal at the ramp's own deceleration.
      const double ahead = s.amount - s.covered - std::fabs(s.turn ? angular_ : linear_) * period_s_;
      // The last bit at a creep speed (half the curve's speed at the tolerance), so the robot
      // neither stops short nor crawls towards the goal for ever.
      if (s.turn) {
        const double creep = 0.5 * std::sqrt(2 * angular_accel_ * angle_tolerance_);
        const double w = s.closed_loop() ? std::max(creep, std::sqrt(2 * angular_accel_ * std::max(ahead, 0.0))) : kForever;
        target_angular = s.direction * std::min(cruise_angular_, w);
      } else {
        const double creep = 0.5 * std::sqrt(2 * linear_accel_ * distance_tolerance_);
        const double v = s.closed_loop() ? std::max(creep, std::sqrt(2 * linear_accel_ * std::max(ahead, 0.0))) : kForever;
        target_linear = s.direction * std::min(cruise_linear_, v);
        if (s.closed_loop() && odom_) {  // hold the heading it started with
          const double limit = kHeadingShare * max_angular_;
          target_angular = std::clamp(kHeadingGain * (s.start.yaw - odom_->yaw), -limit, limit);
        }
      }
    }
    linear_ = ramp(linear_, target_linear, linear_accel_ * dt);
    angular_ = ramp(angular_, target_angular, angular_accel_ * dt);

    if (plan_ || linear_ != 0 || angular_ != 0) {
      write_twist(linear_, angular_);
      if (print_period_ns_ > 0 && now - last_print_ns_ >= print_period_ns_) {
        log_info(pose_text(), " v=", fixed(linear_, 2), " m/s w=", fixed(angular_, 2), " rad/s");
        last_print_ns_ = now;
      }
    } else if (zeros_pending_ > 0) {
      write_twist(0, 0);
      --zeros_pending_;
      last_print_ns_ = now;
    } else {
      last_print_ns_ = now;  // the first pose line comes print_period after motion starts
    }
  }

  // The only place a velocity reaches the wire: finite and within the limits, or zero.
  void write_twist(double v, double w) {
    if (!std::isfinite(v) || !std::isfinite(w)) {
      log_error("non-finite velocity v=", v, " w=", w, " computed: writing zero");
      v = w = 0;
      plan_.reset();
      linear_ = angular_ = 0;
    }
    v = std::clamp(v, -max_linear_, max_linear_);
    w = std::clamp(w, -max_angular_, max_angular_);
    if (stamped_) {
      beckon::Sample<geometry_msgs_msg_dds__TwistStamped_> t;
      beckon::set_stamp(t->header_, now_ns(), frame_id_);
      t->twist_.linear_.x_ = v;
      t->twist_.angular_.z_ = w;
      stamped_out_.publish(*t);
    } else {
      geometry_msgs_msg_dds__Twist_ t{};
      t.linear_.x_ = v;
      t.angular_.z_ = w;
      twist_out_.publish(t);
    }
  }

  // Configuration.
  double max_linear_ = 0;
  double max_angular_ = 0;
  double linear_accel_ = 1;
  double angular_accel_ = 1;
  double period_s_ = 0.05;
  bool stamped_ = false;
  std::string frame_id_;
  double default_angle_ = 0;
  double approach_distance_ = 0;
  double max_distance_ = 0;
  double max_angle_ = 0;
  double distance_tolerance_ = 0.01;
  double angle_tolerance_ = 0.01;
  std::int64_t odom_timeout_ns_ = 0;
  std::int64_t command_timeout_ns_ = 0;
  bool halt_on_exit_ = true;
  int stop_repeats_ = 1;
  std::int64_t print_period_ns_ = 0;

  // State.
  double cruise_linear_ = 0;   // m/s, changed by slower/faster
  double cruise_angular_ = 0;  // rad/s
  double linear_ = 0;          // commanded now, m/s
  double angular_ = 0;         // rad/s
  int zeros_pending_ = 0;      // zero Twists still to write after a stop
  std::optional<Plan> plan_;
  std::optional<Pose> odom_;   // latest odometry, yaw unwrapped
  double raw_yaw_ = 0;         // the latest sample's yaw as it came, for unwrapping
  std::int64_t last_odom_ns_ = 0;
  std::int64_t last_tick_ns_ = 0;
  std::int64_t last_command_ns_ = 0;
  std::int64_t last_print_ns_ = 0;
  bool active_ = false;

  beckon::Publisher<geometry_msgs_msg_dds__Twist_> twist_out_;
  beckon::Publisher<geometry_msgs_msg_dds__TwistStamped_> stamped_out_;
  beckon::Timer tick_timer_;  // the control tick, while configured
};

BECKON_PLUGIN(TurtleBot)
