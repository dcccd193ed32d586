#include "interpreter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

namespace beckon::interpreter {

namespace {

std::string get(const Slots& s, const char* key) {
  const auto it = s.find(key);
  return it == s.end() ? std::string() : it->second;
}

// A slot's number; nullopt when absent or not a finite number.
std::optional<double> number(const Slots& s, const char* key) {
  const std::string text = get(s, key);
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string metres(double m) {
  const double rounded = std::round(m * 10) / 10;
  std::string text = std::to_string(rounded);
  text.erase(text.find_last_not_of('0') + 1);
  if (text.back() == '.') text.pop_back();
  return text + (rounded == 1 ? " meter" : " meters");
}

Action reply(std::string text, bool refused = false) {
  Action a;
  a.reply = std::move(text);
  a.refused = refused;
  return a;
}


}  // namespace

// "go there" / "go to that door" once fusion.grounding found it: `angle` and `distance` from the
// robot (already short of an object), else the point `x`, `y` itself. The robot ends facing it.
Action Interpreter::go_to_point(const Slots& s, const Pose2D& pose) const {
  const auto angle = number(s, "angle"), distance = number(s, "distance");
  const auto x = number(s, "x"), y = number(s, "y");
  Action a;
  a.kind = Action::Kind::goal;
  if (angle && distance) {
    const double heading = geometry::wrap_radians(pose.yaw + geometry::radians(*angle));
    a.goal = {pose.x + *distance * std::cos(heading), pose.y + *distance * std::sin(heading), heading};
  } else if (x && y) {
    a.goal = {*x, *y, std::atan2(*y - pose.y, *x - pose.x)};
  } else {
    return reply("Where should I go? Please point while you say it", true);
  }
  const double far = std::hypot(a.goal.x - pose.x, a.goal.y - pose.y);
  if (!std::isfinite(far)) return reply("Where should I go? Please point while you say it", true);
  if (far > config_.max_move)
    return reply("I will not go " + metres(far) + " away; I go at most " + metres(config_.max_move), true);
  const std::string object = get(s, "object");
  a.reply = get(s, "target").empty() || object.empty() || object == "one" ? "Going there"
                                                                          : "Going to the " + object;
  return a;
}

Action Interpreter::move(const Slots& s, const Pose2D& pose) const {
  const std::string direction = get(s, "direction");
  double distance = 0;
  if (const auto d = number(s, "distance")) {
    distance = get(s, "unit") == "cm" ? *d / 100 : *d;
  } else if (!get(s, "duration").empty()) {
    // "for two seconds": as far as the current speed goes in that time ("a while": 3 s).
    const auto t = get(s, "duration") == "while" ? std::optional<double>(3.0) : number(s, "duration");
    if (!t || *t <= 0) return reply("I cannot move for that long", true);
    distance = speed_ * *t;
  } else {
    return reply("Please tell me how far", true);
  }
  if (!(distance > 0)) return reply("Please tell me a distance greater than zero", true);
  if (distance > config_.max_move)
    return reply("I will not move " + metres(distance) + "; I move at most " + metres(config_.max_move), true);
  // Seed 001 §4.4.2: the target's orientation is the current one times the quaternion of the
  // direction's yaw (left +pi/2, right -pi/2); backward keeps the heading (the robot backs up).
  double ahead = 0, left = 0, turn = 0;
  if (direction == "forward") ahead = distance;
  else if (direction == "backward") ahead = -distance;
  else if (direction == "left") left = distance, turn = std::numbers::pi / 2;
  else if (direction == "right") left = -distance, turn = -std::numbers::pi / 2;
  else return reply("Which way should I move?", true);
  Action a;
  a.kind = Action::Kind::goal;
  a.goal = geometry::compose(pose, ahead, left);
  a.goal.yaw = geometry::wrap_radians(pose.yaw + turn);
  a.reply = "Moving " + metres(distance) + " " + direction;
  return a;
}

Action Interpreter::interpret(const Slots& s, const Pose2D& pose) {
  Action a = decide(s, pose);
  const bool motion = a.kind == Action::Kind::velocity || a.kind == Action::Kind::goal;
  if (motion && stopped_)
    return reply("My emergency stop is on. Say reset to release it", true);
  if (a.kind == Action::Kind::goal) {
    goal_ = a;
    // A short move is reached only once it is mostly done, not at once from where it starts.
    goal_reach_ = std::min(config_.arrive_distance, 0.5 * std::hypot(a.goal.x - pose.x, a.goal.y - pose.y));
    driving_ = 0;
  }
  if (a.kind == Action::Kind::velocity) {
    goal_.reset();  // driving by hand replaces the goal
    driving_ = a.linear > 0 ? 1 : a.linear < 0 ? -1 : 0;
  }
  if (a.kind == Action::Kind::stop) driving_ = 0;
  return a;
}

void Interpreter::update(const Pose2D& pose) {
  if (!goal_ || stopped_) return;  // a stopped goal stays, to be resumed
  const Pose2D& g = goal_->goal;
  if (std::hypot(g.x - pose.x, g.y - pose.y) <= goal_reach_ &&
      std::fabs(geometry::wrap_radians(g.yaw - pose.yaw)) <= config_.arrive_yaw)
    goal_.reset();
}

Action Interpreter::decide(const Slots& s, const Pose2D& pose) {
  const std::string action = get(s, "action");
  Action a;
  if (action == "forward" || action == "backward") {
    a.kind = Action::Kind::velocity;
    a.linear = action == "forward" ? speed_ : -speed_;
    a.reply = "Driving " + action;
  } else if (action == "faster" || action == "slower") {
    const double k = action == "faster" ? config_.speed_step : 1 / config_.speed_step;
    speed_ = std::clamp(speed_ * k, 0.05, config_.max_speed);
    a = reply(std::string(action == "faster" ? "Faster" : "Slower") + ": " + metres(speed_) + " per second");
    if (driving_ != 0) {  // a drive in progress goes on at the new speed
      a.kind = Action::Kind::velocity;
      a.linear = driving_ * speed_;
    }
  } else if (action == "stop") {
    a.kind = Action::Kind::stop;
    a.reply = "Stopping";
  } else if (action == "reset") {
    if (!stopped_) return reply("My stop is not on");
    a.kind = Action::Kind::reset;
    a.reply = "Releasing my stop";
  } else if (action == "resume") {
    if (!goal_) return reply("There is nothing to resume", true);
    a = *goal_;
    a.reply = "Resuming. " + a.reply;
  } else if (action == "turn") {
    const auto angle = number(s, "angle");
    if (!angle || *angle <= 0 || *angle > 360) return reply("How far should I turn?", true);
    const double sign = get(s, "direction") == "right" ? -1 : 1;  // "turn around": to the left
    a.kind = Action::Kind::goal;
    a.goal = pose;
    a.goal.yaw = geometry::wrap_radians(pose.yaw + sign * geometry::radians(*angle));
    a.reply = "Turning";
  } else if (action == "move") {
    a = move(s, pose);
  } else if (action == "navigate") {
    const std::string room = get(s, "room");
    const auto at = rooms_.find(room);
    if (!at) return reply("I do not know the " + rooms::spoken(room), true);
    a.kind = Action::Kind::goal;
    // Facing the way it came; a robot already there keeps its heading.
    const bool there = std::hypot(at->y - pose.y, at->x - pose.x) < config_.arrive_distance;
    a.goal = {at->x, at->y, there ? pose.yaw : std::atan2(at->y - pose.y, at->x - pose.x)};
    a.room = room;
    a.reply = "Going to the " + rooms::spoken(room);
  } else if (action == "go") {
    a = go_to_point(s, pose);
  } else if (action == "label") {
    const std::string room = get(s, "room");
    try {
      rooms_.label(room, {pose.x, pose.y});
    } catch (const std::invalid_argument&) {
      return reply("I cannot remember that place", true);
    }
    a.kind = Action::Kind::label;
    a.room = room;
    a.reply = "This is the " + rooms::spoken(room) + ". I will remember it";
  } else if (action == "where") {
    a = reply(rooms::where_am_i(rooms_, {pose.x, pose.y}));
  } else if (action == "near") {
    a = reply(rooms::places_near(rooms_, {pose.x, pose.y}));
  } else if (action == "head" || action == "eyes" || action == "eyelids" || action == "leds" || action == "lights") {
    a.kind = Action::Kind::head;
    a.part = action;
    for (const char* key : {"pan", "tilt", "state"})
      if (const std::string v = get(s, key); !v.empty()) a.state = std::string(key) + "=" + v;
    if (a.state.empty()) return reply("What should I do with my " + action + "?", true);
  } else if (action == "help") {
    a = reply("I can drive forward or backward, faster or slower, turn, move a number of meters, go to a room "
              "I know, learn where a room is, tell you where I am and which places are near, and move my head, "
              "eyes and lights. Say stop at any time, then reset and resume.");
  } else if (action == "smalltalk") {
    const std::string topic = get(s, "topic");
    a = reply(topic == "greeting"    ? "Hello, nice to meet you"
              : topic == "wellbeing" ? "I am fine, thank you"
              : topic == "name"      ? "My name is Scitos"
              : topic == "thanks"    ? "You are welcome"
              : topic == "goodbye"   ? "Goodbye"
                                     : "Hello");
  } else if (action == "exit") {
    a.kind = Action::Kind::exit;
    a.reply = "Goodbye";
  } else {
    return reply("I did not understand that", true);
  }
  return a;
}

}  // namespace beckon::interpreter
