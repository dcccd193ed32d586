// Scenarios (tools/scenario): reading the format and its errors, the tracks a case becomes (the
// pointings and synthetic gestures measured by gesture.pointing's and gesture.dtw's own code),
// and the verdicts on a bus log.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "beckon/audio/audio.hpp"
#include "beckon/msgs.hpp"
#include "beckon/recording/recording.hpp"
#include "beckon/gesture/database.hpp"
#include "beckon/pointing/pointing.hpp"
#include "beckon/gesture/recognizer.hpp"
#include "scenario.hpp"
#include "beckon/gesture/segmenter.hpp"
#include "beckon/pointing/body.hpp"
#include "beckon/skeleton/bridge.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace beckon;
using namespace beckon::scenario;

namespace {

using beckon::test::TempDir;

// A scenario file next to a (dummy) deployment file.
fs::path scenario_file(const TempDir& dir, const std::string& cases) {
  dir.write("deploy.yaml", "beckon: 1\ninstances: []\n");
  return dir.write("s.yaml", "beckon-scenario: 1\ndeployment: deploy.yaml\ncases:\n" + cases);
}

std::string error_of(const fs::path& file) {
  try {
    read_scenario(file);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioFormat, ReadsCasesEventsAndExpectations) {
  TempDir dir;
  const Scenario s = read_scenario(scenario_file(dir, R"(
  - name: go-there
    group: complementary
    events:
      - {at: 0.5, say: go}
      - {at: 1.5, point: 30, hold: 2}
      - {at: 4, gesture: side_boxing, variant: 3}
      - {at: 9, speech: words/go.wav}
    expect: [{action: go, angle: -30, distance: 1, modalities: [speech, pointing]}]
    pose: {x: 1, yaw: -30}
  - name: conflict
    events: [{at: 0, say: left}]
    winner: {speech: left, gesture: right}
)"));
  ASSERT_EQ(s.cases.size(), 2u);
  const Case& c = s.cases[0];
  EXPECT_EQ(c.group, "complementary");
  ASSERT_EQ(c.events.size(), 4u);
  EXPECT_EQ(c.events[0].kind, Event::Kind::say);
  EXPECT_EQ(c.events[1].kind, Event::Kind::point);
  EXPECT_DOUBLE_EQ(c.events[1].angle_deg, 30);
  EXPECT_DOUBLE_EQ(c.events[1].hold_s, 2);
  EXPECT_EQ(c.events[2].gesture, "side_boxing");
  EXPECT_EQ(c.events[2].variant, 3);
  EXPECT_EQ(c.events[3].file, dir.path() / "words/go.wav");  // relative to the scenario
  ASSERT_EQ(c.expect.size(), 1u);
  EXPECT_EQ(*c.expect[0].angle_deg, -30);
  EXPECT_EQ((std::vector<std::string>{"pointing", "speech"}), c.expect[0].modalities);
  EXPECT_EQ(*c.pose->yaw_deg, -30);
  EXPECT_FALSE(c.pose->y);
  EXPECT_EQ(s.cases[1].winner->gesture, "right");
  EXPECT_EQ(s.deployment, dir.path() / "deploy.yaml");
}

TEST(ScenarioFormat, ErrorsNameTheFileLineAndWhat) {
  TempDir dir;
  const auto expect_error = [&](const std::string& cases, const std::string& where, const std::string& what) {
    const std::string e = error_of(scenario_file(dir, cases));
    EXPECT_NE(e.find((dir.path() / "s.yaml").string() + ":" + where), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  expect_error("  - {name: a, events: [{at: 0, say: go}], expect: [], colour: red}\n", "4:",
               "unknown key 'colour' in a case");
  expect_error("  - {name: a, events: [{at: 0, say: go, point: 3}], expect: []}\n", "4:", "exactly one of");
  expect_error("  - {name: a, events: [{at: -1, say: go}], expect: []}\n", "4:", "at must be from");
  expect_error("  - {name: a, events: [{at: x, say: go}], expect: []}\n", "4:", "at must be a number");
  expect_error("  - {name: a, events: [{at: 0, say: go}]}\n", "4:", "either 'expect'");
  expect_error("  - {name: a, events: [{at: 0, gesture: juggling}], expect: []}\n", "4:",
               "no synthetic gesture 'juggling'");
  expect_error("  - {name: a, events: [{at: 0, say: go}], expect: []}\n  - {name: a, events: [{at: 0, say: go}], expect: []}\n",
               "5:", "two cases are named 'a'");
  expect_error("  - {name: a, events: [{at: 0, say: go}], winner: {speech: left, gesture: left}}\n", "4:",
               "two different commands");
  const fs::path no_version = dir.write("v.yaml", "deployment: deploy.yaml\ncases: []\n");
  EXPECT_NE(error_of(no_version).find("beckon-scenario: 1"), std::string::npos);
  const fs::path missing = dir.write("m.yaml", "beckon-scenario: 1\ndeployment: nowhere.yaml\ncases: []\n");
  EXPECT_NE(error_of(missing).find("nowhere.yaml' is not a file"), std::string::npos) << error_of(missing);
  EXPECT_NE(error_of(dir.path() / "absent.yaml").find("cannot read"), std::string::npos);
}

// The pointing the track shows is the one gesture.pointing measures, for both arms.
TEST(ScenarioTracks, PointingsAreMeasuredAtTheirAngleByGesturePointing) {
  for (const double angle : {-60.0, -30.0, -5.0, 20.0, 45.0, 75.0}) {
    pointing::Tracker tracker;
    std::optional<pointing::Pointing> found;
    for (int k = 0; k < 20 && !found; ++k) {
      Sample<beckon_msg_Skeleton> msg;
      set_stamp(msg->header, std::int64_t(k) * 66'666'667, "kinect");
      skeleton::fill_joints(*msg, pointing_pose(standing_pose(), angle, 1.0));
      found = tracker.update(pointing::body_of(*msg)).pointing;
    }
    ASSERT_TRUE(found) << angle;
    EXPECT_NEAR(geometry::degrees(found->angle), angle, 1.0);
    EXPECT_EQ(found->side, angle < 0 ? pointing::Side::right : pointing::Side::left);
  }
}

// Variants the database was not made from are still recognised as their gesture, and the arm at
// rest between them is not a gesture.
TEST(ScenarioTracks, SyntheticGesturesAreRecognisedWithTheShippedDatabase) {
  const gesture::TemplateDatabase db =
      gesture::load_database(fs::path(BECKON_SOURCE_DIR) / "configs/scenarios/synthetic-gestures.json");
  const gesture::Recognizer recognizer(db, {});
  const skeleton::SkeletonFrame body = standing_pose();
  for (const std::string& label : synthetic_gestures())
    for (const int variant : {5, 6, 7, 11}) {
      std::vector<skeleton::SkeletonFrame> frames(15, body);
      const auto g = synthetic_gesture(label, body, variant);
      frames.insert(frames.end(), g.begin(), g.end());
      frames.insert(frames.end(), 15, body);
      gesture::RestSegmenter segmenter;
      int segments = 0;
      for (std::size_t k = 0; k < frames.size(); ++k)
        if (segmenter.push(frames[k], std::int64_t(k) * 66'666'667) == gesture::SegmentEvent::finished) {
          ++segments;
          const gesture::Recognition r = recognizer.recognize(segmenter.take().frames);
          EXPECT_FALSE(r.rejected) << label << " " << variant << ": " << r.reason;
          EXPECT_EQ(r.label, label) << variant;
        }
      EXPECT_EQ(segments, 1) << label << " " << variant;
    }
  EXPECT_THROW(synthetic_gesture("juggling", body, 0), ScenarioError);
}

TEST(ScenarioTracks, AudioAndSkeletonTracksPlaceEventsAtTheirTimes) {
  TempDir dir;
  const fs::path wav = dir.path() / "beep.wav";
  {
    // 0.25 s of a 440 Hz tone at 8 kHz: resampled to 16 kHz in the track.
    audio::Pcm16 tone{8000, 1, std::vector<std::int16_t>(2000)};
    for (std::size_t i = 0; i < tone.samples.size(); ++i)
      tone.samples[i] = std::int16_t(8000 * std::sin(2 * 3.14159 * 440 * double(i) / 8000.0));
    audio::write_wav(wav, tone);
  }
  const Scenario s = read_scenario(scenario_file(dir, R"(
  - name: a
    events: [{at: 1.0, speech: beep.wav}, {at: 0.5, point: 20, hold: 1}, {at: 2.5, gesture: forward_punch}]
    expect: []
)"));
  const Tracks t = write_tracks(s.cases[0], 1.0, dir.path() / "case");
  const audio::Pcm16 track = audio::read_sound(t.audio);
  EXPECT_EQ(track.sample_rate, 16000u);
  EXPECT_EQ(track.channels, 1);
  const auto first_sound = std::find_if(track.samples.begin(), track.samples.end(), [](std::int16_t v) { return std::abs(v) > 500; });
  EXPECT_NEAR(double(first_sound - track.samples.begin()) / 16000, 1.0, 0.01);
  // The skeleton: 15 Hz from 0 to the end of the last event plus the tail, a person throughout.
  const auto frames = skeleton::recorded_skeletons(t.skeleton);
  EXPECT_NEAR(double(frames.back().second) * 1e-9, t.duration_s, 0.07);
  const double forward_punch_s = double(synthetic_gesture("forward_punch", standing_pose(), 7).size() - 1) / kSkeletonRate;
  // Skeleton events start on the 15 Hz frame grid: 2.5 s is frame 37.5, so frame 38.
  EXPECT_NEAR(t.duration_s, 38 / kSkeletonRate + forward_punch_s + 1.0, 1e-6);
  for (std::size_t k = 1; k < frames.size(); ++k)
    EXPECT_NEAR(double(frames[k].second - frames[k - 1].second) * 1e-9, 1 / kSkeletonRate, 1e-3) << k;
  // Held pointing between 0.9 s and 1.9 s; at rest before it.
  const auto at = [&](double s_) {
    return *std::min_element(frames.begin(), frames.end(), [&](const auto& a, const auto& b) {
      return std::abs(a.second * 1e-9 - s_) < std::abs(b.second * 1e-9 - s_);
    });
  };
  EXPECT_NEAR(at(0.2).first[skeleton::left_hand].z, standing_pose()[skeleton::left_hand].z, 1e-4);
  EXPECT_GT(at(1.4).first[skeleton::left_hand].z, standing_pose()[skeleton::left_hand].z + 0.3);

  // Two skeleton events that overlap are refused, naming the second.
  const Scenario overlap = read_scenario(scenario_file(dir, R"(
  - name: a
    events: [{at: 0.5, point: 20}, {at: 1.0, gesture: forward_punch}]
    expect: []
)"));
  try {
    write_tracks(overlap.cases[0], 1.0, dir.path() / "overlap");
    FAIL() << "overlapping events accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("starts before the previous one ended"), std::string::npos) << e.what();
  }
}

// A session puts the cases one after another on the frame grid, 5 s apart here, and slicing the
// observations by the starts gives each case what happened in its stretch.
TEST(ScenarioTracks, ASessionPlaysTheCasesInTurnAndSlicesTheirObservations) {
  TempDir dir;
  const Scenario s = read_scenario(scenario_file(dir, R"(
  - name: a
    events: [{at: 0.5, point: 20, hold: 1}]
    expect: []
  - name: b
    events: [{at: 0.2, gesture: side_boxing}]
    expect: []
)"));
  const Session session = write_session(s, 5.0, dir.path() / "session");
  ASSERT_EQ(session.starts.size(), 2u);
  EXPECT_DOUBLE_EQ(session.starts[0], 0);
  const double a_end = 0.5 + 0.8 + 1.0 + 1.0;  // start, raise + hold + lower (on the grid), tail
  EXPECT_NEAR(session.starts[1], a_end + 5.0, 0.1);
  EXPECT_NEAR(std::fmod(session.starts[1] * kSkeletonRate + 1e-9, 1.0), 0.0, 1e-6);
  const auto frames = skeleton::recorded_skeletons(session.tracks.skeleton);
  for (std::size_t k = 1; k < frames.size(); ++k)
    ASSERT_NEAR(double(frames[k].second - frames[k - 1].second) * 1e-9, 1 / kSkeletonRate, 1e-3) << k;
  EXPECT_NEAR(frames.back().second * 1e-9, session.tracks.duration_s, 0.07);

  Observed all;
  Command early, late;
  early.t_s = 1.0, early.action = "left";
  late.t_s = session.starts[1] + 2, late.action = "right";
  all.commands = {early, late};
  all.heard = {"left 'left' (0.90)"};
  all.heard_at = {{1.0, 0.9}};
  all.seen = {"side_boxing (0.80)"};
  all.seen_at = {{session.starts[1] + 1.9, 0.8}};
  all.path = {{0.5, 0, 0, 0}, {session.starts[1] + 3, 1, 2, 0.5}};
  const Observed first = slice(all, session.starts[0], session.starts[1]);
  const Observed second = slice(all, session.starts[1], 1e18);
  ASSERT_EQ(first.commands.size(), 1u);
  EXPECT_EQ(first.commands[0].action, "left");
  EXPECT_DOUBLE_EQ(first.best_intent_confidence, 0.9);
  EXPECT_DOUBLE_EQ(first.best_gesture_confidence, -1);
  ASSERT_EQ(second.commands.size(), 1u);
  EXPECT_EQ(second.commands[0].action, "right");
  EXPECT_EQ(second.seen, std::vector<std::string>{"side_boxing (0.80)"});
  EXPECT_DOUBLE_EQ(*second.y, 2);
}

// --- verdicts ----------------------------------------------------------------------------

Command command(std::string action, std::vector<std::string> modalities, double confidence = 0.9) {
  Command c;
  c.action = std::move(action);
  c.modalities = std::move(modalities);
  c.confidence = confidence;
  return c;
}

TEST(ScenarioVerdict, CommandsMustMatchInOrderWithinTolerances) {
  Case c;
  ExpectedCommand go;
  go.action = "go";
  go.angle_deg = -30;
  go.distance_m = 1;
  go.modalities = {"pointing", "speech"};
  c.expect = {go};
  Observed o;
  o.commands.push_back(command("go", {"speech", "pointing"}));
  o.commands[0].angle_deg = -33;
  o.commands[0].distance_m = 1.02;
  EXPECT_TRUE(judge(c, o).pass);
  o.commands[0].angle_deg = -36;  // beyond 5 degrees
  EXPECT_FALSE(judge(c, o).pass);
  o.commands[0].angle_deg = -30;
  o.commands[0].modalities = {"speech"};  // "go" alone is not "go there"
  EXPECT_FALSE(judge(c, o).pass);
  o.commands[0].modalities = {"speech", "pointing"};
  o.commands.push_back(command("stop", {"gesture"}));
  const Verdict extra = judge(c, o);
  ASSERT_FALSE(extra.pass);
  EXPECT_NE(extra.problems[0].find("unexpected command 2: stop"), std::string::npos) << extra.problems[0];
  o.commands.clear();
  EXPECT_NE(judge(c, o).problems.at(0).find("missing command 1: go"), std::string::npos);
  c.expect.clear();  // expect: [] = nothing may move the robot
  EXPECT_TRUE(judge(c, o).pass);
}

TEST(ScenarioVerdict, AConflictIsWonByTheMoreConfidentModality) {
  Case c;
  c.winner = ExpectedWinner{"left", "right", 0.05};
  Observed o;
  o.best_intent_confidence = 0.6;
  o.best_gesture_confidence = 0.9;
  o.commands = {command("right", {"gesture"})};
  EXPECT_TRUE(judge(c, o).pass);
  o.commands = {command("left", {"speech"})};  // the less confident one won
  EXPECT_FALSE(judge(c, o).pass);
  o.best_gesture_confidence = 0.63;  // a near-tie: either may win
  EXPECT_TRUE(judge(c, o).pass);
  o.commands = {command("right", {"speech"})};  // speech heard the gesture's command: not this conflict
  EXPECT_FALSE(judge(c, o).pass);
  o.commands = {command("left", {"speech", "gesture"})};  // fused: both meant the same
  EXPECT_FALSE(judge(c, o).pass);
  o.commands = {command("left", {"speech"}), command("right", {"gesture"})};  // both executed
  EXPECT_FALSE(judge(c, o).pass);
}

TEST(ScenarioVerdict, TheFinalPoseIsCheckedWithYawWrapping) {
  Case c;
  ExpectedPose p;
  p.x = 1;
  p.yaw_deg = 179;
  c.pose = p;
  Observed o;
  EXPECT_FALSE(judge(c, o).pass);  // no odometry at all
  o.x = 1.03, o.y = 5, o.yaw_deg = -179;
  EXPECT_TRUE(judge(c, o).pass);  // y is not checked, -179 is 2 degrees from 179
  o.x = 1.1;
  EXPECT_FALSE(judge(c, o).pass);
}

TEST(ScenarioVerdict, ReadsCommandsIntentsGesturesAndOdometryFromABusLog) {
  TempDir dir;
  Scenario s;
  std::ofstream log(dir.path() / "bus.jsonl");
  const auto intent = [&](const std::string& topic, const std::string& action, double confidence,
                          const std::string& slots) {
    log << recording::sample_line(
               2'000'000'000, topic, "beckon::msg::Intent",
               json::parse(R"({"header":{"stamp":{"sec":2,"nanosec":0},"frame_id":""},"action":")" + action +
                           R"(","slots":)" + slots + R"(,"confidence":)" + std::to_string(confidence) +
                           R"(,"modalities":["speech","pointing"],"source":"fusion","text":"words"})"))
        << "\n";
  };
  intent("beckon/intent", "go", 0.8, "[]");
  intent("beckon/command", "go", 0.72, R"([{"key":"angle","value":"-30"},{"key":"distance","value":"1"}])");
  log << R"({"t":3000000000,"topic":"humans/bodies/gesture","type":"beckon::msg::Gesture","data":{"label":"side_boxing","confidence":0.7,"rejected":false,"reason":""}})"
      << "\n";
  log << R"({"t":4000000000,"topic":"rt/odom","type":"nav_msgs::msg::dds_::Odometry_","data":{"pose":{"pose":{"position":{"x":0.5,"y":-0.2,"z":0},"orientation":{"x":0,"y":0,"z":-0.258819,"w":0.965926}}}}})"
      << "\n";
  log.close();
  const Observed o = read_bus_log(s, dir.path() / "bus.jsonl");
  ASSERT_EQ(o.commands.size(), 1u);
  EXPECT_EQ(describe(o.commands[0]), "go angle=-30.0 distance=1.00 (0.72, speech+pointing)");
  EXPECT_DOUBLE_EQ(o.best_intent_confidence, 0.8);
  EXPECT_DOUBLE_EQ(o.best_gesture_confidence, 0.7);
  EXPECT_EQ(o.seen, std::vector<std::string>{"side_boxing (0.70)"});
  EXPECT_NEAR(*o.yaw_deg, -30, 1e-3);
  EXPECT_DOUBLE_EQ(*o.x, 0.5);
}

// A deployment that makes its own input (a scripted cloud.synthetic): no tracks, no events, a
// per-case set, the clock it needs; commands checked by their other slots too.
TEST(ScenarioFormat, InputsNoneCasesHaveSetsAndNoEvents) {
  TempDir dir;
  dir.write("deploy.yaml", "beckon: 1\ninstances: []\n");
  const fs::path file = dir.write(
      "own.yaml",
      "beckon-scenario: 1\ndeployment: deploy.yaml\ninputs: none\nclock: realtime\ncases:\n"
      "  - name: tilt\n    set: [camera.script=./script.yaml]\n"
      "    expect: [{action: tilt, slots: {degrees: 50}}]\n");
  const Scenario s = read_scenario(file);
  EXPECT_TRUE(s.own_inputs);
  EXPECT_EQ(s.clock, "realtime");
  ASSERT_EQ(s.cases.size(), 1u);
  EXPECT_TRUE(s.cases[0].events.empty());
  EXPECT_EQ(s.cases[0].set, std::vector<std::string>{"camera.script=" + (dir.path() / "script.yaml").string()})
      << "relative to the scenario";
  ASSERT_EQ(s.cases[0].expect.size(), 1u);
  EXPECT_EQ(s.cases[0].expect[0].numbers, (std::map<std::string, double>{{"degrees", 50}}));

  Observed o;
  o.commands.push_back(command("tilt", {"gesture"}));
  o.commands[0].slots = {{"degrees", "50"}};
  EXPECT_TRUE(judge(s.cases[0], o).pass);
  o.commands[0].slots = {{"degrees", "55"}};
  const Verdict wrong = judge(s.cases[0], o);
  ASSERT_FALSE(wrong.pass);
  EXPECT_NE(wrong.problems[0].find("expected degrees=50.0, got tilt degrees=55"), std::string::npos) << wrong.problems[0];
  o.commands[0].slots.clear();
  EXPECT_FALSE(judge(s.cases[0], o).pass) << "a slot that is not there";

  const auto refused = [&](const std::string& text, const std::string& what) {
    try {
      read_scenario(dir.write("bad.yaml", "beckon-scenario: 1\ndeployment: deploy.yaml\n" + text));
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused("inputs: none\ncases:\n  - name: x\n    events: [{at: 1, say: go}]\n    expect: []\n",
          "bad.yaml:6:13: with 'inputs: none'");
  refused("clock: sometimes\ncases:\n  - name: x\n    events: [{at: 1, say: go}]\n    expect: []\n",
          "bad.yaml:3:8: clock is replay or realtime");
  refused("cases:\n  - name: x\n    events: [{at: 1, say: go}]\n    expect: [{action: tilt, slots: {degrees: up}}]\n",
          "a slot must be a number");
}

// fusion.handsequence repeats a moving command as a keep-alive: the repeats are one command.
TEST(ScenarioVerdict, KeepAlivesAreNotNewCommands) {
  TempDir dir;
  Scenario s;
  std::ofstream log(dir.path() / "bus.jsonl");
  const auto intent = [&](std::int64_t t_ns, const std::string& action, const std::string& text) {
    log << recording::sample_line(
               t_ns, "beckon/command", "beckon::msg::Intent",
               json::parse(R"({"header":{"stamp":{"sec":0,"nanosec":0},"frame_id":""},"action":")" + action +
                           R"(","slots":[],"confidence":1,"modalities":["gesture"],"source":"sequences","text":")" +
                           text + R"("})"))
        << "\n";
  };
  intent(1'000'000'000, "forward", "ON -> FORWARD");
  intent(1'100'000'000, "forward", "keep-alive");
  intent(1'200'000'000, "forward", "keep-alive");
  intent(1'300'000'000, "stop", "FORWARD -> ON");
  intent(1'400'000'000, "forward", "ON -> FORWARD");
  log << R"({"t":2000000000,"topic":"charlie/odom","type":"beckon::msg::Odometry","data":{"header":{"stamp":{"sec":2,"nanosec":0},"frame_id":"odom"},"x":0.25,"y":0.5,"yaw":1.5707963,"linear":0,"angular":0}})"
      << "\n";
  log.close();
  s.odometry_topic = "charlie/odom";
  const Observed o = read_bus_log(s, dir.path() / "bus.jsonl");
  ASSERT_EQ(o.commands.size(), 3u);
  EXPECT_EQ(o.commands[0].action, "forward");
  EXPECT_EQ(o.commands[1].action, "stop");
  EXPECT_EQ(o.commands[2].action, "forward") << "a new forward after the stop is a command";
  ASSERT_TRUE(o.x && o.yaw_deg) << "beckon's flat odometry is read too";
  EXPECT_DOUBLE_EQ(*o.x, 0.25);
  EXPECT_NEAR(*o.yaw_deg, 90, 1e-4);
}

}  // namespace
