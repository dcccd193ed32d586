// fusion.interpreter: seed 001's interpreter, head, navigation and stop nodes in one plugin. Each
// understood sentence (an Intent from intent.grammar with scitos.gram) is decided by the
// Interpreter core at the robot's pose, and becomes a velocity, a navigation goal, a stop or reset
// for backend.scitos, RoboHead joints, and a reply for output.espeak. Every command is handled the
// moment it arrives — nothing waits for a goal to finish — so "stop" works while the robot drives
// to a room. The rooms file is read at configure and written back (atomically) on every label.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "beckon/geometry/ros.hpp"
#include "beckon/plugin.hpp"
#include "interpreter.hpp"

namespace {

namespace ip = beckon::interpreter;

// RoboHead positions for the spoken states, in scitos_drivers' units: degrees for the head and
// eyes, eyelids 0 (open) to 100 (fully closed). Where the head looks ahead and which way its pan
// turns left are parameters (check them on the robot: the driver's pan runs 0..360 degrees).
struct Joints {
  std::vector<std::string> names;
  std::vector<double> positions;
};

struct HeadPan {
  double ahead = 180;  // HeadPan looking straight ahead
  double turn = 45;    // added for "left", subtracted for "right"
};

std::optional<Joints> head_joints(const std::string& part, const std::string& state,
                                  const HeadPan& pan) {
  const auto value = state.substr(state.find('=') + 1);
  if (part == "head") {
    if (state == "pan=left") return Joints{{"HeadPan"}, {pan.ahead + pan.turn}};
    if (state == "pan=right") return Joints{{"HeadPan"}, {pan.ahead - pan.turn}};
    if (state == "pan=center") return Joints{{"HeadPan", "HeadTilt"}, {pan.ahead, 0}};
    if (state == "tilt=up") return Joints{{"HeadTilt"}, {20}};
    if (state == "tilt=down") return Joints{{"HeadTilt"}, {-7}};
  } else if (part == "eyes") {
    if (value == "left") return Joints{{"EyesPan"}, {50}};
    if (value == "right") return Joints{{"EyesPan"}, {-50}};
    if (value == "up") return Joints{{"EyesTilt"}, {50}};
    if (value == "down") return Joints{{"EyesTilt"}, {-50}};
    if (value == "center") return Joints{{"EyesPan", "EyesTilt"}, {0, 0}};
  } else if (part == "eyelids") {
    if (value == "open") return Joints{{"EyeLidLeft", "EyeLidRight"}, {0, 0}};
    if (value == "closed" || value == "blink")
      return Joints{{"EyeLidLeft", "EyeLidRight"}, {100, 100}};
    if (value == "wink") return Joints{{"EyeLidLeft"}, {100}};
  } else if (part == "leds" || part == "lights") {
    const char* joint = part == "leds" ? "Leds" : "HeadLight";
    if (value == "on") return Joints{{joint}, {1}};
    if (value == "off") return Joints{{joint}, {0}};
    if (value == "blink") return Joints{{joint}, {2}};
  }
  return std::nullopt;
}

// Actions that mean nothing without knowing where the robot is.
bool needs_pose(const std::string& action) {
  return action == "move" || action == "turn" || action == "navigate" || action == "label" ||
         action == "where" || action == "near" || action == "resume";
}

}  // namespace

class InterpreterPlugin : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    using beckon::Qos;
    return {
        .name = "fusion.interpreter",
        .kind = beckon::Kind::fusion,
        .version = "1.0.0",
        .description =
            "Seed 001's voice interpreter for the Scitos G5: intents of scitos.gram become "
            "velocity, "
            "nav2 goals "
            "(rooms by name, moves composed with the pose), the latched stop and its reset, "
            "RoboHead "
            "joints and "
            "spoken replies (where am I, places near, help, small talk); rooms are learnt by "
            "'this is the X' and saved atomically.",
        .license = "Apache-2.0",
        .params =
            {Param::path(
                 "rooms", "",
                 "rooms file (seed 001's YAML: rooms: {name: [x, y]}), rewritten on every label")
                 .required(beckon::Json("rooms.yaml")),
             Param::path(
                 "initial_rooms", "",
                 "rooms read when the rooms file does not exist yet (a floor's known rooms); "
                 "empty = none"),
             Param::real("cruise_speed", 0.5, "speed of 'drive forward'")
                 .range(0.05, 1.4)
                 .unit("m/s"),
             Param::real("speed_step", 1.25,
                         "'faster' multiplies the speed by this, 'slower' divides")
                 .range(1.01, 4),
             Param::real("max_move", 20, "a longer 'move N meters' is refused")
                 .range(0.1, 1000)
                 .unit("m"),
             Param::real("arrive_distance", 0.3,
                         "a goal this close counts as reached (nothing left to resume)")
                 .range(0.01, 5)
                 .unit("m"),
             Param::real("blink_time", 0.3, "eyelids stay closed this long in a blink or wink")
                 .range(0.05, 5)
                 .unit("s"),
             Param::real("pose_timeout", 1.0,
                         "a pose older than this is unknown (no moves composed with it)")
                 .range(0.05, 60)
                 .unit("s"),
             Param::real("head_pan_ahead", 180, "HeadPan that looks straight ahead")
                 .range(0, 360)
                 .unit("deg"),
             Param::real("head_turn", 45,
                         "HeadPan added for 'left' (negative if the pan runs the other way)")
                 .range(-180, 180)
                 .unit("deg"),
             Param::string(
                 "frame_id", "map",
                 "frame of the pose (odometry in another frame is ignored) and of goals")},
        .topics = {beckon::reads<beckon_msg_Intent>("intent", "beckon/intent", Qos::command,
                                                    "understood sentences (intent.grammar)"),
                   beckon::reads<nav_msgs_msg_dds__Odometry_>("odom", "rt/odom", Qos::sensor,
                                                              "the robot's pose in the map frame"),
                   beckon::reads<std_msgs_msg_dds__Bool_>("stopped", "rt/motor_stop", Qos::state,
                                                          "backend.scitos's latched motor stop"),
                   beckon::writes<beckon_msg_VelocityCommand>("velocity", "beckon/velocity",
                                                              Qos::command, "drive commands"),
                   beckon::writes<geometry_msgs_msg_dds__PoseStamped_>(
                       "goal", "beckon/goal", Qos::command, "navigation goals, frame map"),
                   beckon::writes<beckon_msg_Intent>("command", "beckon/command", Qos::command,
                                                     "stop and reset"),
                   beckon::writes<sensor_msgs_msg_dds__JointState_>(
                       "head", "beckon/head", Qos::command, "RoboHead joints"),
                   beckon::writes<std_msgs_msg_dds__String_>("say", "rt/beckon/say", Qos::command,
                                                             "spoken replies")}};
  }

  void on_configure() override {
    rooms_file_ = param<std::string>("rooms");
    const std::string initial = param<std::string>("initial_rooms");
    const bool fresh = !std::filesystem::exists(rooms_file_);
    try {
      rooms_ =
          beckon::rooms::RoomMap::load(fresh && !initial.empty() ? initial : rooms_file_, true);
    } catch (const std::exception& e) {
      throw beckon::Refused(
          e.what());  // names the file and line; a corrupt file is not overwritten
    }
    if (fresh)
      log_warn(rooms_file_, " does not exist yet: ",
               initial.empty() ? "no rooms known"
                               : "rooms from " + initial + "; labels are saved to it");
    ip::Config c;
    c.cruise_speed = param<double>("cruise_speed");
    c.speed_step = param<double>("speed_step");
    c.max_move = param<double>("max_move");
    c.arrive_distance = param<double>("arrive_distance");
    brain_.emplace(c, rooms_);
    blink_time_ = param<double>("blink_time");
    pose_timeout_ns_ = beckon::to_nanoseconds(param<double>("pose_timeout")).count();
    head_pan_ = {param<double>("head_pan_ahead"), param<double>("head_turn")};
    frame_id_ = param<std::string>("frame_id");
    pose_.reset();
    warned_pose_ = false;

    velocity_ = publisher<beckon_msg_VelocityCommand>("velocity");
    goal_ = publisher<geometry_msgs_msg_dds__PoseStamped_>("goal");
    command_ = publisher<beckon_msg_Intent>("command");
    head_ = publisher<sensor_msgs_msg_dds__JointState_>("head");
    say_ = publisher<std_msgs_msg_dds__String_>("say");
    subscribe<beckon_msg_Intent>("intent", [this](const beckon_msg_Intent& i) { on_intent(i); });
    subscribe<nav_msgs_msg_dds__Odometry_>(
        "odom", [this](const nav_msgs_msg_dds__Odometry_& o) { on_odom(o); });
    subscribe<std_msgs_msg_dds__Bool_>("stopped", [this](const std_msgs_msg_dds__Bool_& b) {
      brain_->set_stopped(b.data_);
      if (pose_) brain_->update(*pose_);
    });
    log_info(rooms_.rooms().size(), " rooms known from ", rooms_file_);
  }

 private:
  void on_odom(const nav_msgs_msg_dds__Odometry_& o) {
    std::string why;
    const auto pose = beckon::geometry::planar_pose(o, frame_id_, &why);
    if (!pose) {
      // Odometry's own frame drifts from the map: rooms and goals would be wrong.
      if (!warned_pose_) log_warn("odometry ignored: ", why, " (remap 'odom' to a localised pose)");
      warned_pose_ = true;
      reject("odom", why);
      return;
    }
    pose_ = *pose;
    pose_ns_ = now_ns();
    brain_->update(*pose_);
  }

  bool pose_fresh() const { return pose_ && now_ns() - pose_ns_ <= pose_timeout_ns_; }

  void on_intent(const beckon_msg_Intent& intent) {
    ip::Slots slots;
    for (const auto& [key, value] : beckon::slots_of(intent.slots)) slots[key] = value;
    const std::string action(beckon::str(intent.action));
    slots["action"] = action;
    if (!pose_fresh() && needs_pose(action)) {
      log_warn("'", beckon::printable(beckon::str(intent.text)),
               "' refused: ", pose_ ? "the pose is out of date" : "no pose in the map frame yet");
      say("I do not know where I am yet");
      return;
    }
    const ip::Action a = brain_->interpret(slots, pose_.value_or(ip::Pose2D{}));
    using Kind = ip::Action::Kind;
    switch (a.kind) {
      case Kind::stop:
        send_command("stop", intent);  // first: nothing may delay a stop
        brain_->set_stopped(true);     // until the backend's latched state says otherwise
        break;
      case Kind::reset:
        send_command("reset",
                     intent);  // the backend says whether it could (the bumper may be pressed)
        break;
      case Kind::velocity:
        send_velocity(a);
        break;
      case Kind::goal:
        send_goal(a.goal);
        break;
      case Kind::head:
        send_head(a);
        break;
      case Kind::label:
        save_rooms();
        break;
      case Kind::exit:
        send_command("stop", intent);  // nothing drives on while the deployment winds down
        input_finished();
        break;
      case Kind::none:
        break;
    }
    log_info("'", beckon::printable(beckon::str(intent.text)), "' -> ",
             a.refused ? "refused: " : "", a.reply.empty() ? a.part + " " + a.state : a.reply);
    if (a.kind != Kind::reset) say(a.reply);
  }

  void send_command(const char* action, const beckon_msg_Intent& from) {
    beckon::Sample<beckon_msg_Intent> c;
    beckon::set_stamp(c->header, now_ns(), "");
    beckon::assign(c->action, action);
    c->confidence = from.confidence;
    beckon::assign(c->source, name());
    beckon::assign(c->text, beckon::str(from.text));
    command_.publish(*c);
  }

  void send_velocity(const ip::Action& a) {
    beckon::Sample<beckon_msg_VelocityCommand> v;
    beckon::set_stamp(v->header, now_ns(), "base_link");
    v->linear = a.linear;
    v->angular = a.angular;
    v->duration = a.duration;
    beckon::assign(v->source, name());
    velocity_.publish(*v);
  }

  void send_goal(const ip::Pose2D& goal) {
    beckon::Sample<geometry_msgs_msg_dds__PoseStamped_> g;
    beckon::set_stamp(g->header_, now_ns(), frame_id_);
    g->pose_.position_.x_ = goal.x;
    g->pose_.position_.y_ = goal.y;
    g->pose_.orientation_ = beckon::geometry::yaw_quaternion(goal.yaw);
    goal_.publish(*g);
  }

  void send_head(const ip::Action& a) {
    const auto joints = head_joints(a.part, a.state, head_pan_);
    if (!joints) {
      log_warn("no RoboHead motion for ", a.part, " ", a.state);
      return;
    }
    publish_joints(*joints);
    if (a.part == "eyelids" &&
        (a.state == "state=blink" || a.state == "state=wink"))  // the lids open again
      blink_timer_ = after(beckon::to_nanoseconds(blink_time_), [this, wink = a.state == "state=wink"] {
        publish_joints(wink ? Joints{{"EyeLidLeft"}, {0}}
                            : Joints{{"EyeLidLeft", "EyeLidRight"}, {0, 0}});
      });
  }

  void publish_joints(const Joints& j) {
    beckon::Sample<sensor_msgs_msg_dds__JointState_> s;
    beckon::set_stamp(s->header_, now_ns(), "");
    beckon::assign(s->name_, j.names);
    beckon::assign(s->position_, j.positions);
    head_.publish(*s);
  }

  void save_rooms() {
    try {
      rooms_.save(rooms_file_);
      log_info("saved ", rooms_.rooms().size(), " rooms to ", rooms_file_);
    } catch (const std::exception& e) {
      log_error("cannot save the rooms: ", e.what());
      say("I could not write down the rooms");
    }
  }

  void say(const std::string& text) {
    if (text.empty()) return;
    beckon::Sample<std_msgs_msg_dds__String_> s;
    beckon::assign(s->data_, text);
    say_.publish(*s);
  }

  std::string rooms_file_;
  beckon::rooms::RoomMap rooms_;
  std::optional<ip::Interpreter> brain_;  // refers to rooms_
  std::optional<ip::Pose2D> pose_;
  std::int64_t pose_ns_ = 0;  // host time of pose_
  std::int64_t pose_timeout_ns_ = 0;
  bool warned_pose_ = false;
  HeadPan head_pan_;
  double blink_time_ = 0.3;
  std::string frame_id_ = "map";

  beckon::Publisher<beckon_msg_VelocityCommand> velocity_;
  beckon::Publisher<geometry_msgs_msg_dds__PoseStamped_> goal_;
  beckon::Publisher<beckon_msg_Intent> command_;
  beckon::Publisher<sensor_msgs_msg_dds__JointState_> head_;
  beckon::Publisher<std_msgs_msg_dds__String_> say_;
  beckon::Timer blink_timer_;  // the head lights back after a blink or wink
};

BECKON_PLUGIN(InterpreterPlugin)
