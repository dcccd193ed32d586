// Seed 004's gesture command layer (sections 2.4.3 and 3.4, Figure 16):
//  - a pose counts only when the most frequent of three consecutive classifications of a hand
//    confirms it (Voter);
//  - confirmed poses of one hand in one zone form a sequence of one to three; holding a pose adds
//    it once; the same pose again needs a break (another pose, no pose, a resting hand) in between;
//  - a state machine read from YAML fires the transition whose from-states hold the current
//    state and whose hand, zone and sequence match, and emits its action.
// No time limit between the poses of a sequence (the seed), but a partial sequence is dropped
// after reset_s seconds without a new pose, and when the hand rests (below the hips).
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "beckon/pointing/pointing.hpp"

namespace beckon::handsequence {

// A hand and where it is (seed 004, section 2.4.3), as lib/pointing finds them from a skeleton:
// above the neck (camera), between neck and hips (commands), below the hips (resting). A hand
// whose zone is unknown counts as resting.
using Hand = pointing::Side;
using Zone = pointing::Zone;

// The most frequent of three consecutive classifications (seed 004, section 3.4). add() returns
// the winner every third classification, or an empty string when the three differ (or the
// winner is the empty label: no pose, or a rejection).
class Voter {
 public:
  std::optional<std::string> add(const std::string& label);
  void clear() { count_ = 0; }

 private:
  std::array<std::string, 3> window_;
  int count_ = 0;
};

// The continuous camera tilt of a state (Figure 16's camera tilting): while the hand shows the
// pose in the zone, every cm_per_step of height from where it started moves the camera
// degrees_per_step (seed: 2 cm = 5 degrees), within 0 .. max_degrees (135).
struct Tilt {
  Hand hand = Hand::left;
  std::string pose;
  Zone zone = Zone::above_neck;
  double cm_per_step = 2.0;
  int degrees_per_step = 5;
  int max_degrees = 135;
  int start_degrees = 45;  // where the camera is before the first tilt
  // Turning back needs this fraction of a step beyond the boundary: a hand held near one does
  // not make the camera flicker between two angles (the skeleton's hand jitters by millimetres).
  double reverse_hysteresis = 0.25;
};

struct Transition {
  std::vector<std::string> from;  // states; "*" is every state but the initial one
  std::optional<Hand> hand;       // empty: either hand
  std::optional<Zone> zone;       // empty: above the neck or between neck and hips
  std::vector<std::string> sequence;
  std::string to;
  std::string action;  // empty: no robot command (the seed's ON/Halt is host side)
  int line = 0;        // in the YAML file, for messages
};

struct State {
  std::string name;
  std::optional<Tilt> tilt;
};

struct Machine {
  std::vector<State> states;  // the first is the initial state
  std::vector<Transition> transitions;
  double reset_s = 10.0;           // 0: a partial sequence is never dropped for time
  std::vector<std::string> poses;  // every pose a transition or tilt names
};

// Reads and checks a machine (states, transitions, tilt): unknown states, hands, zones, a
// sequence of 0 or more than 3 poses, and two transitions where one's sequence begins the
// other's for the same state, hand and zone (the shorter would always fire first) are
// DiagnosticErrors naming the file and line.
Machine load(const std::filesystem::path& file);
Machine parse(const std::string& yaml, const std::string& file_name);

// What a step of the machine did.
struct Event {
  std::string from;
  std::string to;
  std::string action;     // empty: none
  int tilt_degrees = -1;  // >= 0: the camera's new angle (action "tilt")
  std::vector<std::string> sequence;
  Hand hand = Hand::left;
};

// Runs a machine on one person's confirmed poses.
class Sequencer {
 public:
  explicit Sequencer(Machine machine);

  // One classification of one hand at time t (s): its pose label ("" for none or rejected), its
  // zone and height (m, up). Votes, builds sequences and returns what fired, if anything.
  std::optional<Event> observe(double t, Hand hand, const std::string& pose, Zone zone,
                               double height_m);

  const std::string& state() const { return state_; }
  // The partial sequence of a hand (confirmed poses waiting for the rest of a transition).
  const std::vector<std::string>& pending(Hand hand) const { return hands_[index(hand)].sequence; }
  int tilt_degrees() const { return tilt_degrees_; }
  // Back to the initial state with nothing pending (after a reset of the robot link, say).
  void reset();
  // Into `state` with nothing pending (a deployment that starts unlocked); std::invalid_argument
  // naming the states when the machine has no such state.
  void start_in(const std::string& state);

 private:
  struct HandState {
    Voter voter;
    std::vector<std::string> sequence;
    std::optional<Zone> sequence_zone;
    std::string last;                     // the last confirmed pose, while it is held
    double last_t = 0;                    // when the last pose joined the sequence
    std::optional<double> tilt_origin_m;  // height where the tilt pose started
    int tilt_origin_degrees = 0;
    std::vector<double> tilt_heights;  // the last three heights showing the tilt pose
    int tilt_misses = 0;               // frames in a row without it
    int tilt_steps = 0;                // whole steps from the origin the camera was moved
    int tilt_direction = 0;            // the last move's sign: +1 up, -1 down, 0 none yet
    void end_tilt() {
      tilt_origin_m.reset();
      tilt_heights.clear();
      tilt_misses = 0;
      tilt_steps = 0;
      tilt_direction = 0;
    }
  };
  static std::size_t index(Hand hand) { return hand == Hand::left ? 0 : 1; }
  std::optional<Event> confirmed(double t, Hand hand, const std::string& pose, Zone zone);
  std::optional<Event> match(Hand hand);
  std::optional<Event> tilt(Hand hand, const std::string& pose, Zone zone, double height_m);
  const State& current() const;

  Machine machine_;
  std::string state_;
  std::array<HandState, 2> hands_;
  int tilt_degrees_ = 45;
};

}  // namespace beckon::handsequence
