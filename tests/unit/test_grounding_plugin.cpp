// world.objects and fusion.grounding on the bus under the replay clock: a world, a person who
// points (synthetic skeletons), intents with word timings; grounded commands, questions through
// rt/beckon/say, the clarification state, answers by speech and by pointing, the timeout, and bad
// input (NaN joints, no skeleton, a ray at the sky, an empty world).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>

#include "beckon/deixis/world_msgs.hpp"
#include "plugin_test.hpp"

namespace beckon::test {
namespace {

// Seen from the person at the origin (facing +x): the red box 18 degrees to the left, the blue
// one 18 degrees to the right, 36 degrees apart; three chairs behind the person (never pointed
// at: culled), chair_a on the left as the person turns to them.
const char* const kRoom = R"(frame: map
objects:
  - {id: box_red, class: box, position: [3, 1, 0.2], extent: [0.2, 0.2, 0.2], attributes: {colour: red}}
  - {id: box_blue, class: box, position: [3, -1, 0.2], extent: [0.2, 0.2, 0.2], attributes: {colour: blue}}
  - {id: chair_a, class: chair, position: [-3, -2, 0.4]}
  - {id: chair_b, class: chair, position: [-3, 0, 0.4]}
  - {id: chair_c, class: chair, position: [-3, 2, 0.4]}
)";

struct dx_vec {
  double x, y, z;
};

struct Said {
  std::string action;
  Slots slots;
};

class GroundingPlugin : public PluginTest {
 protected:
  void SetUp() override {
    load_bundled("fusion_grounding");
    load_bundled("world_objects");
  }

  static host::Runtime::Options verbose() {
    host::Runtime::Options o = quiet();
    if (std::getenv("BECKON_TEST_VERBOSE")) o.log_level = BECKON_LOG_DEBUG;
    return o;
  }

  // fusion.grounding alone; the test is its input, and publishes the world (latched) as
  // world.objects or a detector would.
  std::unique_ptr<host::Runtime> make(const std::string& params = "{}", const char* world = kRoom) {
    world_yaml_ = world;
    auto rt = runtime(instance("ground", "fusion.grounding", params,
                               {{"intent", t_intent_},
                                {"skeleton", t_skeleton_},
                                {"world", t_world_},
                                {"odom", t_odom_},
                                {"command", t_command_},
                                {"say", t_say_},
                                {"dialogue", t_dialogue_},
                                {"goal", t_goal_}}),
                      "replay", lossless({t_intent_, t_skeleton_, t_command_, t_say_, t_odom_}),
                      verbose());
    commands_ = lossless_reader<beckon_msg_Intent>(*rt, t_command_, BECKON_QOS_COMMAND);
    says_ = lossless_reader<std_msgs_msg_dds__String_>(*rt, t_say_, BECKON_QOS_COMMAND);
    dialogue_ = lossless_reader<beckon_msg_Clarification>(*rt, t_dialogue_, BECKON_QOS_STATE);
    return rt;
  }

  void open(host::Runtime& rt) {
    const auto reliable = [](beckon_qos_class c) {
      host::QosPtr q = host::make_qos(c);
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
      return q;
    };
    skeletons_ = std::make_unique<TestWriter<beckon_msg_Skeleton>>(
        rt.participant(), t_skeleton_, reliable(BECKON_QOS_SENSOR).get());
    intents_ = std::make_unique<TestWriter<beckon_msg_Intent>>(rt.participant(), t_intent_,
                                                               reliable(BECKON_QOS_COMMAND).get());
    odom_ = std::make_unique<TestWriter<nav_msgs_msg_dds__Odometry_>>(
        rt.participant(), t_odom_, reliable(BECKON_QOS_SENSOR).get());
    world_ = std::make_unique<TestWriter<beckon_msg_World>>(rt.participant(), t_world_,
                                                            host::make_qos(BECKON_QOS_STATE).get());
    ASSERT_TRUE(world_->wait_for_readers(1));
    Sample<beckon_msg_World> w;
    deixis::fill(*w, deixis::parse_world(world_yaml_, "room.yaml"), 1);
    ASSERT_TRUE(world_->write(*w));
    ASSERT_TRUE(skeletons_->wait_for_readers(1));
    ASSERT_TRUE(intents_->wait_for_readers(1));
    ASSERT_TRUE(odom_->wait_for_readers(1));
    // The latched world reaches the grounding when it matches; the idle state says it is up.
    ASSERT_TRUE(spin_until(rt, [&] {
      collect();
      return !states_.empty();
    }));
    for (int i = 0; i < 20; ++i) rt.spin(0.002);
  }

  // One frame of a person at the origin whose right arm points at `target` (or hangs, or is
  // NaN), at time t.
  void frame(host::Runtime& rt, double t, std::optional<dx_vec> target, bool nan = false) {
    Sample<beckon_msg_Skeleton> s;
    set_stamp(s->header, static_cast<std::int64_t>(t * 1e9), "camera");
    assign(s->body_id, "b1");
    std::vector<std::pair<std::string, dx_vec>> joints = {
        {"head", {0, 0, 1.7}},         {"neck", {0, 0, 1.5}},
        {"hip_center", {0, 0, 0.95}},  {"left_shoulder", {0, 0.2, 1.4}},
        {"left_elbow", {0, 0.2, 1.1}}, {"left_wrist", {0, 0.2, 0.85}},
        {"left_hand", {0, 0.2, 0.8}},  {"right_shoulder", {0, -0.2, 1.4}}};
    const dx_vec shoulder{0, -0.2, 1.4};
    if (target) {
      dx_vec d{target->x - shoulder.x, target->y - shoulder.y, target->z - shoulder.z};
      const double n = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
      d = {d.x / n, d.y / n, d.z / n};
      const auto along = [&](double r) {
        return dx_vec{shoulder.x + r * d.x, shoulder.y + r * d.y, shoulder.z + r * d.z};
      };
      joints.push_back({"right_elbow", along(0.3)});
      joints.push_back({"right_wrist", along(0.55)});
      joints.push_back({"right_hand", along(0.62)});
    } else {
      joints.push_back({"right_elbow", {0, -0.2, 1.1}});
      joints.push_back({"right_wrist", {0, -0.2, 0.85}});
      joints.push_back({"right_hand", {0, -0.2, 0.8}});
    }
    s->joints._buffer =
        static_cast<beckon_msg_Joint*>(dds_alloc(sizeof(beckon_msg_Joint) * joints.size()));
    std::memset(s->joints._buffer, 0, sizeof(beckon_msg_Joint) * joints.size());
    s->joints._length = s->joints._maximum = static_cast<std::uint32_t>(joints.size());
    s->joints._release = true;
    for (std::size_t i = 0; i < joints.size(); ++i) {
      assign(s->joints._buffer[i].name, joints[i].first);
      const dx_vec p = joints[i].second;
      s->joints._buffer[i].position = {nan ? NAN : p.x, p.y, p.z};
      s->joints._buffer[i].confidence = 1;
    }
    ASSERT_TRUE(skeletons_->write(*s));
    rt.spin(0.002);
  }

  // Points at target (nullopt: arm down) from t0 to t1 at 30 Hz.
  void point(host::Runtime& rt, double t0, double t1, std::optional<dx_vec> target) {
    for (double t = t0; t <= t1 + 1e-9; t += 1.0 / 30) frame(rt, t, target);
  }

  // An intent as intent.grammar sends it, with the words said from t0 to t1.
  void intent(host::Runtime& rt, const std::string& action, const Slots& slots, double t0,
              double t1, const std::string& text) {
    Sample<beckon_msg_Intent> m;
    set_stamp(m->header, static_cast<std::int64_t>(t1 * 1e9) + 200'000'000, "");
    assign(m->action, action);
    assign(m->slots, slots);
    m->confidence = 0.9;
    assign(m->modalities, std::vector<std::string>{"speech"});
    assign(m->text, text);
    m->speech_start_ns = static_cast<std::int64_t>(t0 * 1e9);
    m->speech_end_ns = static_cast<std::int64_t>(t1 * 1e9);
    ASSERT_TRUE(intents_->write(*m));
    for (int i = 0; i < 10; ++i) rt.spin(0.002);
  }

  void robot_at(host::Runtime& rt, double x, double y, double yaw) {
    Sample<nav_msgs_msg_dds__Odometry_> o;
    set_stamp(o->header_, 1, "map");
    o->pose_.pose_.position_ = {x, y, 0};
    o->pose_.pose_.orientation_ = {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)};
    ASSERT_TRUE(odom_->write(*o));
    for (int i = 0; i < 10; ++i) rt.spin(0.002);
  }

  void collect() {
    commands_->take([&](const beckon_msg_Intent& i) {
      sent_.push_back({std::string(str(i.action)), slots_of(i.slots)});
    });
    says_->take([&](const std_msgs_msg_dds__String_& s) { spoken_.emplace_back(str(s.data_)); });
    dialogue_->take([&](const beckon_msg_Clarification& c) {
      states_.push_back(std::string(str(c.state)) +
                        (str(c.chosen).empty() ? "" : " " + std::string(str(c.chosen))));
    });
  }
  bool wait_for_command(host::Runtime& rt, std::size_t n = 1) {
    return spin_until(rt, [&] {
      collect();
      return sent_.size() >= n;
    });
  }
  bool wait_for_state(host::Runtime& rt, const std::string& state) {
    return spin_until(rt, [&] {
      collect();
      return !states_.empty() && states_.back().rfind(state, 0) == 0;
    });
  }
  static std::string slot_of(const Said& s, const std::string& key) {
    for (const auto& [k, v] : s.slots)
      if (k == key) return v;
    return "";
  }

  const dx_vec red_{3, 1, 0.2}, blue_{3, -1, 0.2}, between_{3, 0, 0.2};

  const std::string t_world_ = unique_topic("world"), t_updates_ = unique_topic("updates"),
                    t_intent_ = unique_topic("intent"), t_skeleton_ = unique_topic("skeleton"),
                    t_odom_ = unique_topic("odom"), t_command_ = unique_topic("command"),
                    t_say_ = unique_topic("say"), t_dialogue_ = unique_topic("dialogue"),
                    t_goal_ = unique_topic("goal");
  std::unique_ptr<TestReader<beckon_msg_Intent>> commands_;
  std::unique_ptr<TestReader<std_msgs_msg_dds__String_>> says_;
  std::unique_ptr<TestReader<beckon_msg_Clarification>> dialogue_;
  std::unique_ptr<TestWriter<beckon_msg_Skeleton>> skeletons_;
  std::unique_ptr<TestWriter<beckon_msg_World>> world_;
  std::string world_yaml_;
  std::unique_ptr<TestWriter<beckon_msg_Intent>> intents_;
  std::unique_ptr<TestWriter<nav_msgs_msg_dds__Odometry_>> odom_;
  std::vector<Said> sent_;
  std::vector<std::string> spoken_, states_;
};

TEST_F(GroundingPlugin, GoToThatOneDrivesToWhatIsPointedAt) {
  auto rt = make();
  ASSERT_TRUE(rt->start()) << status_of(*rt, "ground").error;
  open(*rt);
  robot_at(*rt, 0, 0, 0);
  point(*rt, 10.0, 11.2, blue_);
  intent(*rt, "go", {{"deixis", "that"}, {"object", "one"}}, 10.1, 11.1, "go to that one");
  ASSERT_TRUE(wait_for_command(*rt));
  rt->stop();
  const Said& go = sent_.front();
  EXPECT_EQ(go.action, "go");
  EXPECT_EQ(slot_of(go, "target"), "box_blue");
  EXPECT_EQ(slot_of(go, "x"), "3");
  EXPECT_EQ(slot_of(go, "y"), "-1");
  EXPECT_EQ(slot_of(go, "probability"), "1");
  // From the robot at the origin facing +x: 18.43 degrees to the right, 3.16 m less 0.5.
  EXPECT_EQ(slot_of(go, "angle"), "-18.43");
  EXPECT_EQ(slot_of(go, "distance"), "2.662");
}

TEST_F(GroundingPlugin, WordsAndPointingDisagreeSoItAsksAndTakesASpokenAnswer) {
  auto rt = make();
  ASSERT_TRUE(rt->start()) << status_of(*rt, "ground").error;
  open(*rt);
  point(*rt, 10.0, 11.2, blue_);  // pointing right ...
  intent(*rt, "go", {{"object", "box"}, {"side", "left"}}, 10.1, 11.1, "go to the box on the left");
  ASSERT_TRUE(wait_for_state(*rt, "asking"));
  EXPECT_TRUE(sent_.empty()) << "nothing moves while it asks";
  ASSERT_FALSE(spoken_.empty());
  EXPECT_EQ(spoken_.back(), "Do you mean the blue box or the red box?");
  point(*rt, 11.3, 12.5, std::nullopt);
  intent(*rt, "answer", {{"object", "one"}, {"colour", "red"}}, 12.0, 12.5, "the red one");
  ASSERT_TRUE(wait_for_command(*rt));
  rt->stop();
  EXPECT_EQ(slot_of(sent_.front(), "target"), "box_red");
  EXPECT_EQ(sent_.front().action, "go") << "the question's command, not the answer's";
  EXPECT_EQ(states_.back(), "resolved box_red");
}

TEST_F(GroundingPlugin, TwoBoxesPointedAtEquallyAskAndPointingAgainAnswers) {
  auto rt = make();
  ASSERT_TRUE(rt->start()) << status_of(*rt, "ground").error;
  open(*rt);
  point(*rt, 10.0, 11.2, between_);
  intent(*rt, "pick", {{"deixis", "that"}, {"object", "box"}}, 10.1, 11.1, "pick up that box");
  ASSERT_TRUE(wait_for_state(*rt, "asking"));
  EXPECT_EQ(spoken_.back(), "Do you mean the red box or the blue box?");
  point(*rt, 11.3, 13.0, between_);  // the same gesture held on is not an answer
  for (int i = 0; i < 20; ++i) rt->spin(0.002), collect();
  EXPECT_TRUE(sent_.empty());
  point(*rt, 13.1, 13.5, std::nullopt);  // the arm comes down ...
  point(*rt, 13.6, 15.0, red_);          // ... and points again, at the red one
  ASSERT_TRUE(wait_for_command(*rt));
  rt->stop();
  EXPECT_EQ(sent_.front().action, "pick");
  EXPECT_EQ(slot_of(sent_.front(), "target"), "box_red");
  EXPECT_EQ(states_.back(), "resolved box_red");
}

TEST_F(GroundingPlugin, NoAnswerInTimeGivesUpAndNothingMoves) {
  auto rt = make("{answer_timeout: 0.5}");
  ASSERT_TRUE(rt->start()) << status_of(*rt, "ground").error;
  open(*rt);
  point(*rt, 10.0, 11.2, between_);
  intent(*rt, "go", {{"deixis", "that"}, {"object", "one"}}, 10.1, 11.1, "go to that one");
  ASSERT_TRUE(wait_for_state(*rt, "asking"));
  ASSERT_TRUE(wait_for_state(*rt, "gave_up"));
  rt->stop();
  EXPECT_TRUE(sent_.empty());
  EXPECT_EQ(spoken_.back(), "I did not get which one, so I do nothing. Please say it again.");
}

TEST_F(GroundingPlugin, WithoutASkeletonTheWordsAloneGroundOrItSaysWhy) {
  auto rt = make();
  ASSERT_TRUE(rt->start()) << status_of(*rt, "ground").error;
  open(*rt);
  intent(*rt, "pick", {{"colour", "red"}, {"object", "box"}}, 10.0, 11.0, "pick up the red box");
  ASSERT_TRUE(wait_for_command(*rt));
  EXPECT_EQ(slot_of(sent_.front(), "target"), "box_red");
  intent(*rt, "go", {{"deixis", "that"}, {"object", "one"}}, 12.0, 13.0, "go to that one");
  ASSERT_TRUE(wait_for_state(*rt, "gave_up"));
  EXPECT_EQ(spoken_.back(), "I cannot tell what you mean: no pointing to say which one.");
  // Left of whom? Nobody seen and no robot pose: nothing rather than a guess.
  intent(*rt, "go", {{"ordinal", "1"}, {"object", "chair"}}, 14.0, 15.0, "go to the first chair");
  ASSERT_TRUE(wait_for_state(*rt, "gave_up"));
  EXPECT_EQ(spoken_.back(), "I cannot tell what you mean: no one seen to tell left from right.");
  // From the robot at the origin, turned to the chairs behind it (facing -x), the first from the
  // left is at -y.
  robot_at(*rt, 0, 0, 0);
  intent(*rt, "go", {{"ordinal", "1"}, {"object", "chair"}}, 16.0, 17.0, "go to the first chair");
  ASSERT_TRUE(wait_for_command(*rt, 2));
  rt->stop();
  EXPECT_EQ(slot_of(sent_[1], "target"), "chair_a");
}

TEST_F(GroundingPlugin, GoThereIsAFloorPointAndARayAtTheSkyIsNot) {
  auto rt = make();
  ASSERT_TRUE(rt->start()) << status_of(*rt, "ground").error;
  open(*rt);
  point(*rt, 10.0, 11.2, dx_vec{2, -1, 0});  // at the floor
  intent(*rt, "go", {{"deixis", "there"}}, 10.1, 11.1, "go there");
  ASSERT_TRUE(wait_for_command(*rt));
  EXPECT_EQ(slot_of(sent_.front(), "target"), "");
  EXPECT_NEAR(std::stod(slot_of(sent_.front(), "x")), 2.0, 0.01);
  EXPECT_NEAR(std::stod(slot_of(sent_.front(), "y")), -1.0, 0.01);
  point(*rt, 12.0, 13.2, dx_vec{2, 0, 4});  // at the sky
  intent(*rt, "go", {{"deixis", "there"}}, 12.1, 13.1, "go there");
  ASSERT_TRUE(wait_for_state(*rt, "gave_up"));
  rt->stop();
  EXPECT_EQ(sent_.size(), 1u);
  EXPECT_EQ(spoken_.back(),
            "I cannot tell what you mean: the pointing meets neither the floor nor an object.");
}

TEST_F(GroundingPlugin, NanJointsAreRejectedAndStopPassesThrough) {
  auto rt = make();
  ASSERT_TRUE(rt->start()) << status_of(*rt, "ground").error;
  open(*rt);
  for (int i = 0; i < 30; ++i) frame(*rt, 10.0 + i / 30.0, blue_, /*nan=*/true);
  // The NaN frames never reached the grounding: "that one" has no pointing to go by.
  intent(*rt, "go", {{"deixis", "that"}, {"object", "one"}}, 10.1, 10.9, "go to that one");
  ASSERT_TRUE(wait_for_state(*rt, "gave_up"));
  EXPECT_EQ(spoken_.back(), "I cannot tell what you mean: no pointing to say which one.");
  intent(*rt, "stop", {}, 11.0, 11.3, "stop");
  ASSERT_TRUE(wait_for_command(*rt));
  rt->stop();
  EXPECT_EQ(sent_.size(), 1u);
  EXPECT_EQ(sent_.front().action, "stop");
  EXPECT_EQ(status_of(*rt, "ground").rejected, 30u);
}

// While it asks, another command drops the question (a later answer must not run the old command
// after the newer one), and a stop goes on even when nothing else is passed through.
TEST_F(GroundingPlugin, ANewCommandWhileAskingDropsTheQuestionAndStopAlwaysPasses) {
  auto rt = make("{pass_through: false}");
  ASSERT_TRUE(rt->start()) << status_of(*rt, "ground").error;
  open(*rt);
  point(*rt, 10.0, 11.2, between_);
  intent(*rt, "go", {{"deixis", "that"}, {"object", "one"}}, 10.1, 11.1, "go to that one");
  ASSERT_TRUE(wait_for_state(*rt, "asking"));
  intent(*rt, "forward", {}, 11.5, 12.0, "go forward");
  ASSERT_TRUE(wait_for_state(*rt, "gave_up"));
  intent(*rt, "answer", {{"object", "one"}, {"colour", "red"}}, 12.5, 13.0, "the red one");
  intent(*rt, "stop", {}, 13.5, 13.8, "stop");
  ASSERT_TRUE(wait_for_command(*rt));
  for (int i = 0; i < 20; ++i) rt->spin(0.002), collect();
  rt->stop();
  ASSERT_EQ(sent_.size(), 1u) << "neither 'go forward' (no pass-through) nor the old 'go'";
  EXPECT_EQ(sent_.front().action, "stop");
}

// A camera on the robot with no robot pose yet: nobody's pointing counts (it would be placed at
// the map's origin).
TEST_F(GroundingPlugin, ACameraOnTheRobotWithoutAPoseIgnoresPointing) {
  auto rt = make("{sensor_on_robot: true}");
  ASSERT_TRUE(rt->start()) << status_of(*rt, "ground").error;
  open(*rt);
  point(*rt, 10.0, 11.2, blue_);
  intent(*rt, "go", {{"deixis", "that"}, {"object", "one"}}, 10.1, 11.1, "go to that one");
  ASSERT_TRUE(wait_for_state(*rt, "gave_up"));
  EXPECT_TRUE(sent_.empty());
  robot_at(*rt, 0, 0, 0);
  point(*rt, 12.0, 13.2, blue_);
  intent(*rt, "go", {{"deixis", "that"}, {"object", "one"}}, 12.1, 13.1, "go to that one");
  ASSERT_TRUE(wait_for_command(*rt));
  rt->stop();
  EXPECT_EQ(slot_of(sent_.front(), "target"), "box_blue");
}

TEST_F(GroundingPlugin, AnEmptyWorldGroundsNothing) {
  auto rt = make("{}", "objects: []\n");
  ASSERT_TRUE(rt->start()) << status_of(*rt, "ground").error;
  open(*rt);
  point(*rt, 10.0, 11.2, blue_);
  intent(*rt, "go", {{"deixis", "that"}, {"object", "one"}}, 10.1, 11.1, "go to that one");
  ASSERT_TRUE(wait_for_state(*rt, "gave_up"));
  rt->stop();
  EXPECT_TRUE(sent_.empty());
  EXPECT_EQ(spoken_.back(), "I cannot tell what you mean: nothing is near where you point.");
}

// world.objects: the file's world latched, a detector's updates, a changed file, bad input.
class WorldObjectsPlugin : public PluginTest {
 protected:
  void SetUp() override { load_bundled("world_objects"); }

  std::unique_ptr<host::Runtime> make(const std::string& world_file_text, double watch = 0) {
    file_ = dir_.write("room.yaml", world_file_text);
    // world.objects reports its input finished at once (a world is no stream): a linger keeps
    // the deployment up while the test sends updates.
    auto rt = std::make_unique<host::Runtime>(
        deployment(
            instance("world", "world.objects",
                     "{file: " + file_.string() + ", watch_period: " + std::to_string(watch) + "}",
                     {{"world", t_world_}, {"updates", t_updates_}}),
            "realtime", lossless({t_updates_}), 600),
        quiet());
    worlds_ = lossless_reader<beckon_msg_World>(*rt, t_world_, BECKON_QOS_STATE);
    return rt;
  }
  // The newest world published, once its revision reaches `revision` (within timeout_s).
  bool wait_for_revision(host::Runtime& rt, std::uint64_t revision, double timeout_s = 20) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < until) {
      rt.spin(0.005);
      worlds_->take([&](const beckon_msg_World& w) {
        latest_ = deixis::objects_of(w);
        revision_ = w.revision;
        frame_ = std::string(str(w.header.frame_id_));
      });
      if (revision_ && *revision_ >= revision) return true;
    }
    return false;
  }
  const deixis::Object* find(const std::string& id) const {
    for (const auto& o : latest_)
      if (o.id == id) return &o;
    return nullptr;
  }

  const std::string t_world_ = unique_topic("world"), t_updates_ = unique_topic("updates");
  fs::path file_;
  std::unique_ptr<TestReader<beckon_msg_World>> worlds_;
  std::vector<deixis::Object> latest_;
  std::optional<std::uint64_t> revision_;
  std::string frame_;
};

TEST_F(WorldObjectsPlugin, PublishesTheFileLatchedAndAppliesUpdates) {
  auto rt = make(kRoom);
  ASSERT_TRUE(rt->start()) << status_of(*rt, "world").error;
  ASSERT_TRUE(wait_for_revision(*rt, 0));
  EXPECT_EQ(frame_, "map");
  ASSERT_EQ(latest_.size(), 5u);
  EXPECT_EQ(find("box_red")->attributes.at("colour"), "red");
  // A detector moves a chair, adds a lamp, removes a box, and sends one object with no class.
  const host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND);
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  TestWriter<beckon_msg_World> updates(rt->participant(), t_updates_, q.get());
  ASSERT_TRUE(updates.wait_for_readers(1));
  deixis::World change;
  change.objects = {{"chair_b", "chair", {}, {-4, 0, 0.4}, {}},
                    {"lamp", "lamp", {{"colour", "white"}}, {1, 1, 1}, {0.1, 0.1, 0.3}},
                    {"ghost", "", {}, {0, 0, 0}, {}}};
  Sample<beckon_msg_World> u;
  deixis::fill(*u, change, 1);
  assign(u->removed, std::vector<std::string>{"box_blue"});
  ASSERT_TRUE(updates.write(*u));
  ASSERT_TRUE(wait_for_revision(*rt, 1));
  rt->stop();
  EXPECT_EQ(latest_.size(), 5u) << "+lamp -box_blue";
  EXPECT_DOUBLE_EQ(find("chair_b")->position.x, -4.0);
  ASSERT_NE(find("lamp"), nullptr);
  EXPECT_EQ(find("box_blue"), nullptr);
  EXPECT_EQ(find("ghost"), nullptr);
  EXPECT_EQ(status_of(*rt, "world").rejected, 1u) << "the object without a class";
}

TEST_F(WorldObjectsPlugin, AChangedFileIsReadAgainAndABadOneLeavesTheWorldAsItWas) {
  auto rt = make(kRoom, 0.05);
  ASSERT_TRUE(rt->start()) << status_of(*rt, "world").error;
  ASSERT_TRUE(wait_for_revision(*rt, 0));
  const auto rewrite = [&](const std::string& text) {
    const fs::path next = file_.string() + ".new";
    std::ofstream(next) << text;
    fs::last_write_time(next, fs::last_write_time(file_) + std::chrono::seconds(2));
    fs::rename(next, file_);
  };
  rewrite("frame: map\nobjects:\n  - {id: only, class: box, position: [1, 0, 0]}\n");
  ASSERT_TRUE(wait_for_revision(*rt, 1));
  ASSERT_EQ(latest_.size(), 1u);
  EXPECT_EQ(latest_.front().id, "only");
  rewrite("objects:\n  - {id: a, class: box, position: [1, 2]}\n");
  EXPECT_FALSE(wait_for_revision(*rt, 2, 0.5)) << "a bad file publishes nothing";
  EXPECT_EQ(latest_.size(), 1u);
  EXPECT_EQ(status_of(*rt, "world").state, host::State::active) << "the plugin stays up";
  rewrite("frame: map\nobjects:\n  - {id: fixed, class: box, position: [2, 0, 0]}\n");
  ASSERT_TRUE(wait_for_revision(*rt, 2)) << "the mended file is read";
  rt->stop();
  EXPECT_EQ(latest_.front().id, "fixed");
}

TEST_F(WorldObjectsPlugin, ABadWorldFileIsRefusedAtConfigureWithItsLine) {
  auto bad = make("objects:\n  - {id: a, class: box, position: [1, 2]}\n");
  const std::string error = start_error(*bad);
  EXPECT_NE(error.find("room.yaml:2:35: error: object 'a': position must be three finite numbers"),
            std::string::npos)
      << error;
}

}  // namespace
}  // namespace beckon::test
