// backend.scitos's motor safety as a state machine (no DDS): velocity commands within the
// robot's limits, and seed 001's stop node, which behaves like the Scitos' own motor stop
// (REFERENCE.md §2): once engaged (a hazard such as the bumper, or a spoken stop) every motion is
// dropped and navigation is cancelled, until an explicit reset is asked for *and* every hazard has
// cleared. backend.scitos publishes `state()` latched (transient-local).
#pragma once

#include <set>
#include <string>

namespace beckon::scitos {

struct Limits {
  double linear = 1.4;   // m/s (REFERENCE.md: Scitos G5)
  double angular = 3.49;  // rad/s (200 deg/s)
};

struct Velocity {
  double linear = 0, angular = 0;
};

struct SafetyState {
  bool stopped = false;
  std::string reason;  // why it engaged ("bumper", "emergency button", "spoken emergency stop")
  std::set<std::string> hazards;  // still active: the reset waits for them
};

class MotorSafety {
 public:
  explicit MotorSafety(Limits limits = {}) : limits_(limits) {}

  // What reaches the motors for a requested velocity: zero while stopped or for a non-finite
  // request, otherwise clamped to the limits (direction kept: both scaled by the same factor).
  Velocity command(Velocity requested) const;
  // A navigation goal may start only while not stopped.
  bool may_navigate() const { return !state_.stopped; }

  // A hazard appears (bumper pressed, button pushed): engages the stop. Returns true when this
  // engaged it (the caller then cancels navigation and sends zero).
  bool hazard(const std::string& name, bool active);
  // An engagement without a lasting hazard (a spoken emergency stop).
  bool engage(const std::string& reason);
  // An explicit reset: clears the stop only when no hazard is active; otherwise `why` says which.
  bool reset(std::string* why = nullptr);

  const SafetyState& state() const { return state_; }

 private:
  Limits limits_;
  SafetyState state_;
};

}  // namespace beckon::scitos
