// Seed 001's voice interpreter as a decision core: the slots of one understood sentence
// (configs/grammars/scitos.gram) and the robot's pose become one action for the robot and a reply
// to speak. No DDS and no clock: fusion.interpreter feeds it intents, odometry and the robot's stop
// state, and publishes what it decides.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "beckon/geometry/pose.hpp"
#include "rooms.hpp"

namespace beckon::interpreter {

// Poses are in the map frame: metres, and yaw in rad counter-clockwise.
using geometry::Pose2D;

struct Config {
  double cruise_speed = 0.5;   // m/s for "drive forward"
  double speed_step = 1.25;    // "faster" multiplies the speed, "slower" divides it
  double max_speed = 1.4;      // the Scitos' limit (REFERENCE.md): 1.4 m/s
  double max_move = 20;        // m: a longer "move N metres" is refused as a mishearing
  double arrive_distance = 0.3;  // m: a goal this close (and arrive_yaw) counts as reached
  double arrive_yaw = 0.2;       // rad
};

struct Action {
  enum class Kind {
    none,      // only a reply (where, help, small talk, a refusal)
    velocity,  // drive: linear, angular for duration (0: until the next command)
    goal,      // navigate: goal in the map frame
    stop,      // zero velocity, cancel any goal, engage the latched stop
    reset,     // ask the robot to release its stop
    head,      // RoboHead: part (head, eyes, eyelids, leds, lights) and state
    label,     // the current pose was saved as room `room` (the caller saves the file)
    exit,
  };
  Kind kind = Kind::none;
  double linear = 0, angular = 0, duration = 0;
  Pose2D goal;
  std::string room;
  std::string part, state;  // head: "head" with "pan=left" / "tilt=up", "eyelids" with "blink", ...
  std::string reply;        // what the robot says (may be empty)
  bool refused = false;     // bad input: nothing moves
};

using Slots = std::map<std::string, std::string>;

class Interpreter {
 public:
  Interpreter(Config config, rooms::RoomMap& rooms) : config_(config), rooms_(rooms) {}
  // One sentence's slots (at least `action`) at the robot's pose.
  Action interpret(const Slots& slots, const Pose2D& pose);
  // The robot's pose moved: a goal it reached is no longer there to resume.
  void update(const Pose2D& pose);
  // The robot's latched stop (published by the backend): while on, motion is refused with a reply
  // that says how to release it.
  void set_stopped(bool stopped) { stopped_ = stopped; }
  bool stopped() const { return stopped_; }
  double speed() const { return speed_; }
  // The goal being driven to, or the one a stop interrupted (what "resume" sends again).
  const std::optional<Action>& goal() const { return goal_; }

 private:
  Action decide(const Slots& s, const Pose2D& pose);
  Action move(const Slots& s, const Pose2D& pose) const;
  Action go_to_point(const Slots& s, const Pose2D& pose) const;
  Config config_;
  rooms::RoomMap& rooms_;
  double speed_ = config_.cruise_speed;
  bool stopped_ = false;
  std::optional<Action> goal_;
  double goal_reach_ = 0;  // m: the goal counts as reached this close (less for a short move)
  int driving_ = 0;        // +1 forward, -1 backward while driving by hand; faster/slower apply
};

}  // namespace beckon::interpreter
