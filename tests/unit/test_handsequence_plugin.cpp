// fusion.handsequence on the bus: hand poses in, the shipped machine's commands out as Intents,
// keep-alives while the robot moves, and a stop when the poses stop coming.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "plugin_test.hpp"

namespace beckon::test {
namespace {

struct SeenIntent {
  std::string action, degrees, text;
  std::chrono::steady_clock::time_point at;
};

class HandsequencePlugin : public PluginTest {
 protected:
  void SetUp() override { load_bundled("fusion_handsequence"); }

  std::unique_ptr<host::Runtime> make(const std::string& params) {
    auto rt = runtime(instance("seq", "fusion.handsequence", params,
                               {{"handpose", pose_topic_}, {"command", command_topic_}}),
                      "realtime", lossless({pose_topic_, command_topic_}));
    intents_ = lossless_reader<beckon_msg_Intent>(*rt, command_topic_, BECKON_QOS_COMMAND);
    return rt;
  }

  void open_writer(host::Runtime& rt) {
    const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
    dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
    writer_ =
        std::make_unique<TestWriter<beckon_msg_HandPose>>(rt.participant(), pose_topic_, q.get());
    ASSERT_TRUE(writer_->ok());
    ASSERT_TRUE(writer_->wait_for_readers(1));
  }

  // One classified cloud of one hand, as gesture.handpose publishes it.
  void frame(host::Runtime& rt, const char* hand, const std::string& pose,
             const char* zone = "neck_to_hips", double height = 1.0) {
    Sample<beckon_msg_HandPose> m;
    t_ns_ += 33'000'000;
    set_stamp(m->header, t_ns_, "kinect");
    assign(m->body_id, "1");
    assign(m->hand, hand);
    assign(m->label, pose);
    m->confidence = pose.empty() ? 0 : 0.9;
    m->rejected = pose.empty();
    assign(m->zone, zone);
    m->position.z_ = height;
    m->nearest_distance = -1;
    ASSERT_TRUE(writer_->write(*m));
    rt.spin(0.003);
    collect();
  }
  void pose(host::Runtime& rt, const char* hand, const std::string& name,
            const char* zone = "neck_to_hips", double height = 1.0) {
    for (int i = 0; i < 3; ++i) frame(rt, hand, name, zone, height);
    for (int i = 0; i < 3; ++i) frame(rt, hand, "", zone, height);
  }
  void rest(host::Runtime& rt) {
    for (int i = 0; i < 6; ++i)
      frame(rt, "left", "five", "below_hips"), frame(rt, "right", "five", "below_hips");
  }
  void collect() {
    intents_->take([&](const beckon_msg_Intent& i) {
      seen_.push_back({std::string(str(i.action)), slot(i.slots, "degrees"),
                       std::string(str(i.text)), std::chrono::steady_clock::now()});
    });
  }
  std::vector<std::string> commands() const {  // without keep-alives, tilts with their angle
    std::vector<std::string> out;
    for (const SeenIntent& s : seen_)
      if (s.text != "keep-alive")
        out.push_back(s.degrees.empty() ? s.action : s.action + " " + s.degrees);
    return out;
  }

  const std::string pose_topic_ = unique_topic("handpose");
  const std::string command_topic_ = unique_topic("command");
  std::unique_ptr<TestReader<beckon_msg_Intent>> intents_;
  std::unique_ptr<TestWriter<beckon_msg_HandPose>> writer_;
  std::vector<SeenIntent> seen_;
  std::int64_t t_ns_ = 1'000'000'000;
};

TEST_F(HandsequencePlugin, Experiment4ThroughTheBusSendsItsCommandsInOrder) {
  auto rt = make("{keepalive_rate: 50, stale_after: 5}");
  ASSERT_TRUE(rt->start()) << status_of(*rt, "seq").error;
  open_writer(*rt);
  for (const char* p : {"five", "victory", "five"}) pose(*rt, "left", p);  // unlock
  rest(*rt);
  pose(*rt, "right", "five");
  pose(*rt, "left", "five");
  pose(*rt, "right", "five");
  pose(*rt, "left", "victory");
  pose(*rt, "right", "closed");
  rest(*rt);
  pose(*rt, "left", "victory", "above_neck", 1.40);
  for (int mm = 0; mm <= 100; mm += 5)
    frame(*rt, "left", "victory", "above_neck", 1.40 + mm / 1000.0);
  for (int i = 0; i < 2; ++i) frame(*rt, "left", "victory", "above_neck", 1.50);  // held at the top
  pose(*rt, "left", "closed", "above_neck", 1.50);
  pose(*rt, "left", "one");
  pose(*rt, "left", "closed");
  rest(*rt);
  for (const char* p : {"five", "victory", "five"}) pose(*rt, "left", p);  // lock
  for (int i = 0; i < 20; ++i) rt->spin(0.002), collect();
  rt->stop();
  const std::vector<std::string> expected{"stop",          "forward", "forward_left", "forward",
                                          "forward_right", "stop",    "tilt 50",      "tilt 55",
                                          "tilt 60",       "tilt 65", "tilt 70",      "stop",
                                          "turn_left",     "stop",    "stop"};
  EXPECT_EQ(commands(), expected);
}

TEST_F(HandsequencePlugin, KeepAlivesWhileMovingAndAStopWhenPosesStop) {
  auto rt = make("{keepalive_rate: 20, stale_after: 0.3}");
  ASSERT_TRUE(rt->start()) << status_of(*rt, "seq").error;
  open_writer(*rt);
  for (const char* p : {"five", "victory", "five"}) pose(*rt, "left", p);
  pose(*rt, "right", "five");  // forward
  // Keep the hands in view (resting poses) for 0.4 s: the forward command is repeated.
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(400);
  while (std::chrono::steady_clock::now() < until) frame(*rt, "right", "", "below_hips");
  const auto last_frame = std::chrono::steady_clock::now();
  ASSERT_TRUE(spin_until(*rt, [&] {
    collect();
    return !seen_.empty() && seen_.back().text == "stale input";
  })) << "no stop after the poses stopped";
  rt->stop();
  int keepalives = 0;
  for (const SeenIntent& s : seen_) keepalives += s.text == "keep-alive" && s.action == "forward";
  EXPECT_GE(keepalives, 3);
  EXPECT_EQ(seen_.back().action, "stop");
  const double latency_s = std::chrono::duration<double>(seen_.back().at - last_frame).count();
  std::printf("stop %.3f s after the last hand pose (stale_after 0.3 s, ticks every 0.05 s)\n",
              latency_s);
  EXPECT_GE(latency_s, 0.25);
  EXPECT_LT(latency_s, 2.0);  // a generous bound on a loaded machine; the figure is printed
}

TEST_F(HandsequencePlugin, ABadMachineFileIsNamed) {
  const std::string file = dir_.write(
      "bad.yaml", "states: [A]\ntransitions:\n  - {from: A, hand: middle, sequence: [x], to: A}\n");
  auto rt = make("{machine: " + file + "}");
  const std::string error = start_error(*rt);
  EXPECT_NE(error.find("bad.yaml:3"), std::string::npos) << error;
}

}  // namespace
}  // namespace beckon::test
