// Seed 004's command layer (lib/handsequence): the 3-vote, sequences of one hand, and every
// transition of the shipped state machine (configs/charlie/handsequence.yaml).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "beckon/charlie/protocol.hpp"
#include "beckon/handsequence/machine.hpp"
#include "beckon/text/diagnostic.hpp"

namespace beckon::handsequence {
namespace {

const std::string kShipped = std::string(BECKON_SOURCE_DIR) + "/configs/charlie/handsequence.yaml";

// Feeds classifications 0.1 s apart, as a 10 Hz classifier would.
struct Person {
  Sequencer machine;
  double t = 0;
  std::vector<Event> events;

  explicit Person(Machine m) : machine(std::move(m)) {}
  // One confirmed pose: three identical classifications, then one empty vote (hand relaxed)
  // so the next pose, even the same one, counts again.
  void pose(Hand hand, const std::string& name, Zone zone = Zone::neck_to_hips,
            double height = 1.0) {
    for (int i = 0; i < 3; ++i) frame(hand, name, zone, height);
    for (int i = 0; i < 3; ++i) frame(hand, "", zone, height);
  }
  void frame(Hand hand, const std::string& name, Zone zone = Zone::neck_to_hips,
             double height = 1.0) {
    t += 0.1;
    if (auto e = machine.observe(t, hand, name, zone, height)) events.push_back(*e);
  }
  std::vector<std::string> actions() const {
    std::vector<std::string> out;
    for (const Event& e : events) out.push_back(e.action);
    return out;
  }
};

Person unlocked() {
  Person p(load(kShipped));
  for (const char* name : {"five", "victory", "five"}) p.pose(Hand::left, name);
  EXPECT_EQ(p.machine.state(), "ON");
  p.events.clear();
  return p;
}

TEST(Voter, TheMostFrequentOfThree) {
  Voter v;
  EXPECT_FALSE(v.add("five"));
  EXPECT_FALSE(v.add("one"));
  EXPECT_EQ(v.add("five"), "five");
  EXPECT_FALSE(v.add("a"));
  EXPECT_FALSE(v.add("b"));
  EXPECT_EQ(v.add("c"), "") << "three different classifications confirm nothing";
  v.add("x");
  v.add("");
  EXPECT_EQ(v.add(""), "") << "mostly no pose is no pose";
}

// Every transition of the shipped machine, from each of its from-states.
TEST(HandSequence, EveryShippedTransitionFires) {
  struct Step {
    std::string from;
    Hand hand;
    Zone zone;
    std::vector<std::string> sequence;
    std::string to;
    std::string action;
  };
  // How to reach each state from ON.
  const auto reach = [](Person& p, const std::string& state) {
    if (state == "FORWARD") p.pose(Hand::right, "five");
    if (state == "FORWARD_LEFT") p.pose(Hand::right, "five"), p.pose(Hand::left, "five");
    if (state == "FORWARD_RIGHT") p.pose(Hand::right, "five"), p.pose(Hand::left, "victory");
    if (state == "TURN_LEFT") p.pose(Hand::left, "one");
    if (state == "TURN_RIGHT") p.pose(Hand::right, "one");
    if (state == "TILT") p.pose(Hand::left, "victory", Zone::above_neck);
    ASSERT_EQ(p.machine.state(), state);
    p.events.clear();
  };
  std::vector<Step> steps{
      {"ON", Hand::left, Zone::neck_to_hips, {"five", "victory", "five"}, "OFF", "stop"},
      {"ON", Hand::right, Zone::neck_to_hips, {"five"}, "FORWARD", "forward"},
      {"ON", Hand::left, Zone::neck_to_hips, {"one"}, "TURN_LEFT", "turn_left"},
      {"ON", Hand::right, Zone::neck_to_hips, {"one"}, "TURN_RIGHT", "turn_right"},
      {"ON", Hand::left, Zone::above_neck, {"victory"}, "TILT", ""},
      {"FORWARD", Hand::left, Zone::neck_to_hips, {"five"}, "FORWARD_LEFT", "forward_left"},
      {"FORWARD", Hand::left, Zone::neck_to_hips, {"victory"}, "FORWARD_RIGHT", "forward_right"},
      {"FORWARD_RIGHT", Hand::left, Zone::neck_to_hips, {"five"}, "FORWARD_LEFT", "forward_left"},
      {"FORWARD_LEFT",
       Hand::left,
       Zone::neck_to_hips,
       {"victory"},
       "FORWARD_RIGHT",
       "forward_right"},
  };
  for (const char* s : {"FORWARD_LEFT", "FORWARD_RIGHT", "TURN_LEFT", "TURN_RIGHT"})
    steps.push_back({s, Hand::right, Zone::neck_to_hips, {"five"}, "FORWARD", "forward"});
  for (const char* s :
       {"ON", "FORWARD", "FORWARD_LEFT", "FORWARD_RIGHT", "TURN_LEFT", "TURN_RIGHT", "TILT"})
    for (const Hand hand : {Hand::left, Hand::right})
      for (const Zone zone : {Zone::neck_to_hips, Zone::above_neck})
        steps.push_back({s, hand, zone, {"closed"}, "ON", "stop"});
  for (const Step& step : steps) {
    Person p = unlocked();
    reach(p, step.from);
    for (const std::string& pose : step.sequence) p.pose(step.hand, pose, step.zone);
    const std::string what = step.from + " --" + pointing::to_string(step.hand) + " " +
                             pointing::to_string(step.zone) + "--> " + step.to;
    EXPECT_EQ(p.machine.state(), step.to) << what;
    ASSERT_EQ(p.events.size(), 1u) << what;
    EXPECT_EQ(p.events[0].from, step.from) << what;
    EXPECT_EQ(p.events[0].action, step.action) << what;
    EXPECT_EQ(p.events[0].sequence, step.sequence) << what;
  }
}

TEST(HandSequence, TheUnlockNeedsItsWholeSequenceAndNothingElseMovesTheRobotWhenOff) {
  Person p(load(kShipped));
  for (const Hand hand : {Hand::left, Hand::right})
    for (const char* pose : {"closed", "one", "victory", "five"})
      for (const Zone zone : {Zone::neck_to_hips, Zone::above_neck}) p.pose(hand, pose, zone);
  EXPECT_TRUE(p.events.empty()) << "a pose moved a locked robot: " << p.events.front().action;
  EXPECT_EQ(p.machine.state(), "OFF");
  p.pose(Hand::left, "five");
  p.pose(Hand::left, "victory");
  EXPECT_EQ(p.machine.pending(Hand::left), (std::vector<std::string>{"five", "victory"}));
  p.pose(Hand::right, "five");  // the other hand does not break it
  p.pose(Hand::left, "five");
  EXPECT_EQ(p.machine.state(), "ON");
}

// Holding a pose counts it once; the same pose counts again only after a break.
TEST(HandSequence, AHeldPoseCountsOnce) {
  Person p = unlocked();
  for (int i = 0; i < 30; ++i) p.frame(Hand::right, "five");
  EXPECT_EQ(p.actions(), (std::vector<std::string>{"forward"}));
  p.pose(Hand::left, "five");
  EXPECT_EQ(p.machine.state(), "FORWARD_LEFT");
  for (int i = 0; i < 30; ++i) p.frame(Hand::left, "five");
  EXPECT_EQ(p.events.size(), 2u);
  // Each pose of the lock held for 3 s (no break between them) still makes five victory five.
  p.pose(Hand::left, "closed");
  ASSERT_EQ(p.machine.state(), "ON");
  for (const char* pose : {"five", "victory", "five"})
    for (int i = 0; i < 30; ++i) p.frame(Hand::left, pose);
  EXPECT_EQ(p.machine.state(), "OFF");
}

// One misclassification in three does not change the vote; two do not make a pose either way.
TEST(HandSequence, OneWrongClassificationInThreeIsOutvoted) {
  Person p = unlocked();
  p.frame(Hand::right, "five");
  p.frame(Hand::right, "closed");
  p.frame(Hand::right, "five");
  EXPECT_EQ(p.machine.state(), "FORWARD");
  p.frame(Hand::right, "closed");
  p.frame(Hand::right, "five");
  p.frame(Hand::right, "one");
  EXPECT_EQ(p.machine.state(), "FORWARD") << "three different classifications confirm nothing";
}

TEST(HandSequence, ARestingHandOrTheResetTimeDropsAPartialSequence) {
  Person p = unlocked();
  p.pose(Hand::left, "five");
  p.pose(Hand::left, "victory");
  ASSERT_EQ(p.machine.pending(Hand::left).size(), 2u);
  p.frame(Hand::left, "five", Zone::below_hips);
  EXPECT_TRUE(p.machine.pending(Hand::left).empty());
  p.pose(Hand::left, "five");
  p.frame(Hand::left, "five", Zone::unknown);  // joints lost: the hand counts as resting
  EXPECT_TRUE(p.machine.pending(Hand::left).empty());
  p.pose(Hand::left, "five");
  EXPECT_EQ(p.machine.pending(Hand::left).size(), 1u);
  p.t += 11;  // reset_s is 10 in the shipped table: five is dropped before victory joins
  p.pose(Hand::left, "victory");
  p.pose(Hand::left, "five");
  EXPECT_EQ(p.machine.state(), "ON") << "five, 11 s, victory, five is not the lock";
  EXPECT_EQ(p.machine.pending(Hand::left), (std::vector<std::string>{"five"}));
  p.pose(Hand::left, "victory");
  p.pose(Hand::left, "five");
  EXPECT_EQ(p.machine.state(), "OFF") << "within the reset time it is";
}

// A pose that begins nothing is dropped, and a later tail that completes a transition fires.
TEST(HandSequence, TheLongestTailThatCompletesATransitionFires) {
  Person p = unlocked();
  p.pose(Hand::left, "five");  // begins the lock
  p.pose(Hand::left, "one");   // five one: nothing; one alone turns left
  EXPECT_EQ(p.actions(), (std::vector<std::string>{"turn_left"}));
}

// 2 cm of hand height = 5 degrees, from where the V sign started, within 0 .. 135 degrees. The
// height is the median of the last three frames showing the pose, so each is held for three.
TEST(HandSequence, TheCameraTiltFollowsTheHandsHeight) {
  Person p = unlocked();
  p.pose(Hand::left, "victory", Zone::above_neck, 1.50);
  ASSERT_EQ(p.machine.state(), "TILT");
  p.events.clear();
  const auto hold = [&](double height) {
    for (int i = 0; i < 3; ++i) p.frame(Hand::left, "victory", Zone::above_neck, height);
  };
  hold(1.50);  // the tilt starts here
  hold(1.519);
  EXPECT_TRUE(p.events.empty()) << "1.9 cm is less than a step";
  hold(1.52);
  ASSERT_EQ(p.events.size(), 1u);
  EXPECT_EQ(p.events.back().action, "tilt");
  EXPECT_EQ(p.events.back().tilt_degrees, 50);
  hold(1.42);  // 8 cm down: 4 steps below the start
  EXPECT_EQ(p.events.back().tilt_degrees, 25);
  hold(1.00);
  EXPECT_EQ(p.events.back().tilt_degrees, 0) << "the servo's lower limit";
  hold(2.20);
  EXPECT_EQ(p.events.back().tilt_degrees, 135)
      << "the servo's upper limit (54 cm above the 0 degree height)";
  p.pose(Hand::left, "closed", Zone::above_neck, 2.20);
  EXPECT_EQ(p.machine.state(), "ON");
  EXPECT_EQ(p.machine.tilt_degrees(), 135) << "the camera stays where it was put";
}

// One frame of tracking jitter or one misclassified frame does not move the camera, nor the
// height the tilt counts from; three frames without the pose end the tilt.
TEST(HandSequence, OneBadFrameNeitherTiltsNorMovesTheOrigin) {
  Person p = unlocked();
  p.pose(Hand::left, "victory", Zone::above_neck, 1.50);
  p.events.clear();
  for (int i = 0; i < 3; ++i) p.frame(Hand::left, "victory", Zone::above_neck, 1.50);
  p.frame(Hand::left, "victory", Zone::above_neck, 1.58);  // a 8 cm jump for one frame
  p.frame(Hand::left, "victory", Zone::above_neck, 1.50);
  EXPECT_TRUE(p.events.empty());
  p.frame(Hand::left, "one", Zone::above_neck, 1.60);  // misclassified once
  for (int i = 0; i < 3; ++i) p.frame(Hand::left, "victory", Zone::above_neck, 1.52);
  ASSERT_EQ(p.events.size(), 1u);
  EXPECT_EQ(p.events.back().tilt_degrees, 50) << "counted from 1.50, not from where the bad frame was";
  for (int i = 0; i < 3; ++i) p.frame(Hand::left, "", Zone::above_neck, 1.52);  // the pose is gone
  for (int i = 0; i < 3; ++i) p.frame(Hand::left, "victory", Zone::above_neck, 1.60);
  EXPECT_EQ(p.events.back().tilt_degrees, 50) << "a new tilt starts where the camera is";
  for (int i = 0; i < 3; ++i) p.frame(Hand::left, "victory", Zone::above_neck, 1.62);
  EXPECT_EQ(p.events.back().tilt_degrees, 55);
}

// A hand held near a step's boundary (its height jittering by millimetres) moves the camera once:
// turning back needs a quarter of a step beyond the boundary, going on does not.
TEST(HandSequence, AHandAtAStepBoundaryDoesNotMakeTheCameraFlicker) {
  Person p = unlocked();
  p.pose(Hand::left, "victory", Zone::above_neck, 1.50);
  p.events.clear();
  const auto hold = [&](double height) {
    for (int i = 0; i < 3; ++i) p.frame(Hand::left, "victory", Zone::above_neck, height);
  };
  hold(1.50);
  hold(1.521);  // just past 1 step
  ASSERT_EQ(p.events.size(), 1u);
  EXPECT_EQ(p.events.back().tilt_degrees, 50);
  for (const double h : {1.518, 1.522, 1.517, 1.523, 1.516}) hold(h);  // 2 to 4 mm below and above
  EXPECT_EQ(p.events.size(), 1u) << "jitter round the boundary: still 50 degrees";
  hold(1.541);  // on up: at the next boundary at once
  ASSERT_EQ(p.events.size(), 2u);
  EXPECT_EQ(p.events.back().tilt_degrees, 55);
  hold(1.538);
  EXPECT_EQ(p.events.size(), 2u) << "back 3 mm: within the hysteresis";
  hold(1.534);
  ASSERT_EQ(p.events.size(), 3u) << "back 7 mm: the hand really went down";
  EXPECT_EQ(p.events.back().tilt_degrees, 50);
}

// A deployment may start unlocked; an unknown state is named with the machine's states.
TEST(HandSequence, AMachineCanStartInAnotherState) {
  Person p(load(kShipped));
  p.machine.start_in("ON");
  EXPECT_EQ(p.machine.state(), "ON");
  p.pose(Hand::right, "five");
  EXPECT_EQ(p.actions(), std::vector<std::string>{"forward"});
  p.machine.reset();
  EXPECT_EQ(p.machine.state(), "OFF") << "a reset still locks it";
  try {
    p.machine.start_in("UNLOCKED");
    ADD_FAILURE() << "an unknown state was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no state 'UNLOCKED' in the machine (OFF, ON, FORWARD"), std::string::npos)
        << e.what();
  }
}

// Seed 004's Experiment 4 through the shipped machine: unlock with three left-hand poses, drive
// to the entrance, halt, tilt the camera up to the visitor's face, halt, lock. What reaches the
// robot is exactly Table 7's commands, in order, and nothing while the hands rest between steps.
TEST(HandSequence, Experiment4SendsExactlyItsCommands) {
  Person p(load(kShipped));
  const auto rest = [&] {
    for (int i = 0; i < 20; ++i)
      p.frame(Hand::left, "five", Zone::below_hips), p.frame(Hand::right, "five", Zone::below_hips);
  };
  for (const char* pose : {"five", "victory", "five"}) p.pose(Hand::left, pose);  // step 2: unlock
  rest();
  p.pose(Hand::right, "five");    // step 3: forward ...
  p.pose(Hand::left, "five");     // ... bear left round the sofa ...
  p.pose(Hand::right, "five");    // ... straight on ...
  p.pose(Hand::left, "victory");  // ... bear right to the door
  p.pose(Hand::right, "closed");  // halt at the entrance
  rest();
  p.pose(Hand::left, "victory", Zone::above_neck, 1.40);  // step 4: tilt mode
  for (int mm = 0; mm <= 100; mm += 5)
    p.frame(Hand::left, "victory", Zone::above_neck, 1.40 + mm / 1000.0);  // 10 cm up
  for (int i = 0; i < 2; ++i) p.frame(Hand::left, "victory", Zone::above_neck, 1.50);  // held at the top
  p.pose(Hand::left, "closed", Zone::above_neck, 1.50);                    // halt
  p.pose(Hand::left, "one");  // step 5: turn left out of the way
  p.pose(Hand::left, "closed");
  rest();
  for (const char* pose : {"five", "victory", "five"}) p.pose(Hand::left, pose);  // step 6: lock
  std::vector<std::string> sent;
  for (const Event& e : p.events)
    if (!e.action.empty())
      sent.push_back(charlie::to_string(charlie::command_for(e.action, e.tilt_degrees)));
  const std::vector<std::string> expected{"0",     "1 191", "5 63 191", "1 191", "5 191 63",
                                          "0",     "35 50", "35 55",    "35 60", "35 65",
                                          "35 70", "0",     "6",        "0",     "0"};
  EXPECT_EQ(sent, expected);
  EXPECT_EQ(p.machine.state(), "OFF");
}

std::string load_error(const std::string& yaml) {
  try {
    parse(yaml, "m.yaml");
  } catch (const text::DiagnosticError& e) {
    return e.what();
  }
  return "";
}

TEST(HandSequence, BadMachinesAreNamedByFileAndLine) {
  EXPECT_NE(
      load_error("states: [A, B]\ntransitions:\n  - {from: A, hand: left, sequence: [x], to: C}\n")
          .find("m.yaml:3:"),
      std::string::npos);
  EXPECT_NE(
      load_error("states: [A, B]\ntransitions:\n  - {from: A, hand: left, sequence: [x], to: C}\n")
          .find("unknown state 'C'"),
      std::string::npos);
  EXPECT_NE(
      load_error("states: [A]\ntransitions:\n  - {from: A, hand: middle, sequence: [x], to: A}\n")
          .find("hand must be"),
      std::string::npos);
  EXPECT_NE(
      load_error(
          "states: [A]\ntransitions:\n  - {from: A, zone: below_hips, sequence: [x], to: A}\n")
          .find("zone must be"),
      std::string::npos);
  EXPECT_NE(load_error("states: [A]\ntransitions:\n  - {from: A, sequence: [a, b, c, d], to: A}\n")
                .find("1 to 3 poses"),
            std::string::npos);
  EXPECT_NE(load_error("states: [A]\ntransitions:\n  - {from: A, sequence: [a], to: A, speed: 3}\n")
                .find("unknown key 'speed'"),
            std::string::npos);
  // One sequence beginning another for the same state and hand: the longer could never fire.
  const std::string prefix = load_error(
      "states: [A, B]\ntransitions:\n  - {from: A, hand: left, sequence: [a], to: B}\n"
      "  - {from: [A, B], hand: any, sequence: [a, b], to: A}\n");
  EXPECT_NE(prefix.find("m.yaml:4:"), std::string::npos) << prefix;
  EXPECT_NE(prefix.find("line 3"), std::string::npos) << prefix;
  EXPECT_EQ(
      load_error("states: [A, B]\ntransitions:\n  - {from: A, hand: left, sequence: [a], to: B}\n"
                 "  - {from: A, hand: right, sequence: [a, b], to: A}\n"),
      "")
      << "different hands do not conflict";
  EXPECT_NE(load_error("states: [A\n").find("m.yaml:"), std::string::npos);
  EXPECT_NO_THROW(load(kShipped));
  EXPECT_EQ(load(kShipped).poses, (std::vector<std::string>{"closed", "five", "one", "victory"}));
}

}  // namespace
}  // namespace beckon::handsequence
