// fusion.interpreter's decisions (plugins/fusion/interpreter/interpreter.hpp): sentences of
// configs/grammars/scitos.gram parsed by the grammar library, their slots interpreted at a pose.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "beckon/grammar/grammar.hpp"
#include "interpreter.hpp"

namespace fs = std::filesystem;
using namespace beckon;
using namespace beckon::interpreter;
using Kind = Action::Kind;

namespace {

const grammar::Grammar& scitos() {
  static const grammar::Grammar g = grammar::Grammar::load(fs::path(BECKON_SOURCE_DIR) / "configs/grammars/scitos.gram");
  return g;
}

Slots slots_of(const std::string& sentence) {
  const grammar::Match m = scitos().match(sentence);
  EXPECT_TRUE(m.matched) << sentence;
  Slots out;
  for (const grammar::Slot& s : m.slots) out[s.name] = s.text();
  return out;
}

struct Robot {
  rooms::RoomMap rooms;
  Interpreter brain{Config{}, rooms};
  Pose2D pose;
  Action say(const std::string& sentence) { return brain.interpret(slots_of(sentence), pose); }
};

constexpr double kPi = std::numbers::pi;

TEST(Interpreter, MoveNMetresIsTheCurrentPoseComposedWithTheStep) {
  Robot r;
  r.pose = {1, 2, kPi / 2};  // facing +y
  const Action right = r.say("drive right for two meters");
  ASSERT_EQ(right.kind, Kind::goal) << right.reply;
  EXPECT_NEAR(right.goal.x, 3, 1e-12);  // the robot's right is +x when it faces +y
  EXPECT_NEAR(right.goal.y, 2, 1e-12);
  EXPECT_NEAR(right.goal.yaw, 0, 1e-12);  // seed 001: times the quaternion of -pi/2 (right)
  const Action ahead = r.say("move two meters forward");
  EXPECT_NEAR(ahead.goal.x, 1, 1e-12);
  EXPECT_NEAR(ahead.goal.y, 4, 1e-12);
  EXPECT_NEAR(ahead.goal.yaw, kPi / 2, 1e-12);  // forward keeps the heading
  const Action left = r.say("move to the left for two meters");
  EXPECT_NEAR(left.goal.x, -1, 1e-12);
  EXPECT_NEAR(std::remainder(left.goal.yaw - kPi, 2 * kPi), 0, 1e-12);  // facing -x at the target
  EXPECT_EQ(ahead.reply, "Moving 2 meters forward");
  r.pose = {0, 0, 0};
  const Action timed = r.say("forward for one second");  // as far as the cruise speed goes
  EXPECT_NEAR(timed.goal.x, Config{}.cruise_speed, 1e-12);
  const Slots cm{{"action", "move"}, {"distance", "50"}, {"unit", "cm"}, {"direction", "backward"}};
  EXPECT_NEAR(r.brain.interpret(cm, r.pose).goal.x, -0.5, 1e-12);
}

// "go to that door" grounded by fusion.grounding: its angle and distance from the robot (already
// short of the object), or the point itself; without either, a question, and nothing moves.
TEST(Interpreter, GoToAGroundedPointDrivesThereFacingIt) {
  Robot r;
  r.pose = {1, 2, kPi / 2};
  Slots words = slots_of("go to that door");
  EXPECT_EQ(words.at("action"), "go");
  EXPECT_EQ(words.at("object"), "door");
  EXPECT_EQ(slots_of("go there").at("deixis"), "there");
  EXPECT_EQ(slots_of("the red one").at("action"), "answer");
  words.merge(Slots{{"target", "door_lab"}, {"x", "4"}, {"y", "6"}, {"angle", "-36.87"}, {"distance", "4.5"}});
  const Action door = r.brain.interpret(words, r.pose);
  ASSERT_EQ(door.kind, Kind::goal) << door.reply;
  // 36.87 degrees to the right of +y is the direction (0.6, 0.8): 4.5 m along it.
  EXPECT_NEAR(door.goal.x, 1 + 4.5 * 0.6, 1e-4);
  EXPECT_NEAR(door.goal.y, 2 + 4.5 * 0.8, 1e-4);
  EXPECT_NEAR(door.goal.yaw, std::atan2(0.8, 0.6), 1e-4);
  EXPECT_EQ(door.reply, "Going to the door");
  const Action point = r.brain.interpret({{"action", "go"}, {"deixis", "there"}, {"x", "1"}, {"y", "5"}}, r.pose);
  EXPECT_NEAR(point.goal.y, 5, 1e-12);
  EXPECT_NEAR(point.goal.yaw, kPi / 2, 1e-12);
  EXPECT_EQ(point.reply, "Going there");
  const Action unknown = r.say("go there");  // not grounded: no point in its slots
  EXPECT_EQ(unknown.kind, Kind::none);
  EXPECT_TRUE(unknown.refused);
  const Action far = r.brain.interpret({{"action", "go"}, {"x", "100"}, {"y", "2"}}, r.pose);
  EXPECT_TRUE(far.refused) << far.reply;
}

TEST(Interpreter, AbsurdOrVagueMovesAreRefusedAndNothingMoves) {
  Robot r;
  for (const Slots& bad : {Slots{{"action", "move"}, {"distance", "25"}, {"direction", "forward"}},
                           Slots{{"action", "move"}, {"distance", "-2"}, {"direction", "forward"}},
                           Slots{{"action", "move"}, {"distance", "nan"}, {"direction", "left"}},
                           Slots{{"action", "move"}, {"direction", "right"}},
                           Slots{{"action", "move"}, {"distance", "2"}},
                           Slots{{"action", "turn"}, {"angle", "9000"}},
                           Slots{{"action", "navigate"}, {"room", "garage"}},
                           Slots{{"action", "fly"}},
                           Slots{}}) {
    const Action a = r.brain.interpret(bad, r.pose);
    EXPECT_TRUE(a.refused) << a.reply;
    EXPECT_EQ(a.kind, Kind::none) << a.reply;
    EXPECT_FALSE(a.reply.empty());
  }
  EXPECT_EQ(r.say("move to right").reply, "Please tell me how far");
  EXPECT_EQ(r.say("move zero meters left").reply, "Please tell me a distance greater than zero");
  EXPECT_EQ(r.brain.interpret({{"action", "navigate"}, {"room", "garage"}}, r.pose).reply, "I do not know the garage");
}

TEST(Interpreter, DrivingSpeedsAndTurns) {
  Robot r;
  const Action forward = r.say("drive forward");
  EXPECT_EQ(forward.kind, Kind::velocity);
  EXPECT_DOUBLE_EQ(forward.linear, 0.5);
  EXPECT_DOUBLE_EQ(forward.duration, 0);  // until the next command
  const Action faster = r.say("drive faster");  // while driving: the drive goes on faster
  EXPECT_EQ(faster.kind, Kind::velocity);
  EXPECT_DOUBLE_EQ(faster.linear, 0.625);
  EXPECT_DOUBLE_EQ(r.say("drive backward").linear, -0.625);
  EXPECT_DOUBLE_EQ(r.say("slower").linear, -0.5);
  for (int i = 0; i < 20; ++i) r.say("drive faster");
  EXPECT_DOUBLE_EQ(r.brain.speed(), 1.4);  // the Scitos' limit
  EXPECT_EQ(r.say("stop").kind, Kind::stop);
  EXPECT_EQ(r.say("faster").kind, Kind::none);  // not driving: only the speed changes
  r.pose.yaw = 3;
  const Action around = r.say("turn around");
  ASSERT_EQ(around.kind, Kind::goal);
  EXPECT_NEAR(around.goal.yaw, std::remainder(3 + kPi, 2 * kPi), 1e-12);
  r.pose.yaw = 0;
  const Action quarter = r.brain.interpret({{"action", "turn"}, {"angle", "90"}, {"direction", "right"}}, r.pose);
  EXPECT_NEAR(quarter.goal.yaw, -kPi / 2, 1e-12);
}

TEST(Interpreter, RoomsAreVisitedLabelledAndTold) {
  Robot r;
  r.rooms.label("kitchen", {10, 0});
  r.pose = {0, 0, 0};
  const Action go = r.say("drive to kitchen");
  ASSERT_EQ(go.kind, Kind::goal);
  EXPECT_DOUBLE_EQ(go.goal.x, 10);
  EXPECT_EQ(go.reply, "Going to the kitchen");
  EXPECT_EQ(r.say("where are you").reply, "I am near the kitchen, which is 10 meters away");
  r.pose = {4, 5, 1};
  const Action label = r.say("this is the kitchen");  // moved: the kitchen is here now
  EXPECT_EQ(label.kind, Kind::label);
  EXPECT_EQ(label.room, "kitchen");
  EXPECT_DOUBLE_EQ(r.rooms.find("kitchen")->x, 4);
  EXPECT_EQ(r.say("where are you").reply, "I am in the kitchen");
  r.rooms.label("office", {6, 5});
  EXPECT_EQ(r.brain.interpret({{"action", "near"}}, r.pose).reply,
            "Near me are the kitchen (0 meters) and the office (2 meters)");
}

TEST(Interpreter, HeadHelpSmallTalkAndExit) {
  Robot r;
  const Action head = r.say("head right");
  EXPECT_EQ(head.kind, Kind::head);
  EXPECT_EQ(head.part, "head");
  EXPECT_EQ(head.state, "pan=right");
  const Action eyes = r.say("close your eyes");
  EXPECT_EQ(eyes.part, "eyelids");
  EXPECT_EQ(eyes.state, "state=closed");
  EXPECT_NE(r.brain.interpret({{"action", "help"}}, r.pose).reply.find("Say stop at any time"), std::string::npos);
  EXPECT_EQ(r.brain.interpret({{"action", "smalltalk"}, {"topic", "name"}}, r.pose).reply, "My name is Scitos");
  EXPECT_EQ(r.brain.interpret({{"action", "exit"}}, r.pose).kind, Kind::exit);
}

TEST(Interpreter, AStopRefusesMotionUntilResetAndResumeSendsTheInterruptedGoalAgain) {
  Robot r;
  r.rooms.label("kitchen", {4, 0});
  const Action go = r.say("go to the kitchen");
  ASSERT_EQ(go.kind, Kind::goal);
  r.pose = {1.5, 0, 0};  // on the way
  r.brain.update(r.pose);
  ASSERT_TRUE(r.brain.goal());
  EXPECT_EQ(r.say("stop").kind, Kind::stop);
  r.brain.set_stopped(true);  // the backend's latched state
  r.brain.update(r.pose);
  for (const char* motion : {"go to the kitchen", "drive forward", "move two meters forward", "resume"}) {
    const Action refused = r.say(motion);
    EXPECT_TRUE(refused.refused) << motion;
    EXPECT_EQ(refused.kind, Kind::none) << motion;
    EXPECT_NE(refused.reply.find("Say reset"), std::string::npos) << motion;
  }
  EXPECT_EQ(r.say("where are you").kind, Kind::none);  // talking still works
  EXPECT_EQ(r.say("reset the emergency stop").kind, Kind::reset);
  r.brain.set_stopped(false);
  EXPECT_TRUE(r.say("reset").reply.find("not on") != std::string::npos);
  const Action resumed = r.say("continue");
  ASSERT_EQ(resumed.kind, Kind::goal);
  EXPECT_DOUBLE_EQ(resumed.goal.x, 4);
  EXPECT_EQ(resumed.room, "kitchen");
  EXPECT_EQ(resumed.reply, "Resuming. Going to the kitchen");
  r.pose = {3.9, 0.1, 0.05};  // arrived: nothing left to resume
  r.brain.update(r.pose);
  EXPECT_FALSE(r.brain.goal());
  const Action nothing = r.say("resume");
  EXPECT_TRUE(nothing.refused);
  EXPECT_EQ(nothing.reply, "There is nothing to resume");
}

TEST(Interpreter, AShortMoveIsNotReachedWhereItStarts) {
  Robot r;
  const Action step = r.brain.interpret({{"action", "move"}, {"distance", "20"}, {"unit", "cm"}, {"direction", "forward"}},
                                         r.pose);
  ASSERT_EQ(step.kind, Kind::goal);
  r.brain.update(r.pose);  // 0.2 m away, within arrive_distance, but nothing done yet
  EXPECT_TRUE(r.brain.goal());
  r.pose.x = 0.15;
  r.brain.update(r.pose);
  EXPECT_FALSE(r.brain.goal());
}

TEST(Interpreter, DrivingByHandReplacesTheGoalAndATurnIsReachedOnlyWhenItsYawIs) {
  Robot r;
  ASSERT_EQ(r.say("turn around").kind, Kind::goal);
  r.brain.update(r.pose);  // same place, wrong heading: not there yet
  EXPECT_TRUE(r.brain.goal());
  EXPECT_EQ(r.say("drive forward").kind, Kind::velocity);
  EXPECT_FALSE(r.brain.goal());
}

}  // namespace
