// Runtime containment: a throwing reader callback or timer takes down only its own instance,
// which reports the error on beckon/health, while the others keep running. NaN rejection on
// command topics. Replay-clock determinism.
#include <set>

#include "beckon/host/runtime.hpp"
#include "test_util.hpp"

namespace beckon::test {
namespace {

using host::Runtime;
using host::State;
using host::Transition;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Instance names carry the process id: beckon/health is one topic for the whole domain, and
// another run of this binary (another build directory) may be on the same domain right now.
std::string uniq(const std::string& base) { return base + "_" + std::to_string(getpid()); }

struct HealthSeen {
  std::string state;
  std::string error;
  std::uint32_t rejected = 0;
};

class RuntimeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    load_plugins(registry_, {"good", "throwing"});
    observer_ = DdsEntity(dds_create_participant(BECKON_TEST_DOMAIN, nullptr, nullptr));
    ASSERT_GT(observer_.get(), 0);
  }

  std::unique_ptr<Runtime> make(const std::string& instances_yaml, const std::string& clock) {
    const auto file = dir_.write("d.yaml", "beckon: 1\ndomain: " + std::to_string(BECKON_TEST_DOMAIN) +
                                               "\nclock: " + clock + "\ninstances:\n" + instances_yaml);
    Runtime::Options o;
    o.log_level = BECKON_LOG_ERROR;  // the failures below are expected; keep the output short
    auto rt = std::make_unique<Runtime>(host::load_deployment(file, registry_), o);
    // An outside observer of the latched health topic, as `beckon echo beckon/health` would be.
    const host::QosPtr q = host::make_qos(BECKON_QOS_STATE);
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
    health_ = std::make_unique<TestReader<beckon_msg_Health>>(observer_.get(), host::kHealthTopic, q.get());
    EXPECT_TRUE(health_->ok());
    return rt;
  }

  // Writers and readers from the observer's participant.
  std::unique_ptr<TestWriter<beckon_msg_Intent>> command_writer(const std::string& topic) {
    const host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND);
    auto w = std::make_unique<TestWriter<beckon_msg_Intent>>(observer_.get(), topic, q.get());
    EXPECT_TRUE(w->ok());
    EXPECT_TRUE(w->wait_for_readers(1)) << "no reader matched " << topic;
    return w;
  }
  std::unique_ptr<TestReader<std_msgs_msg_dds__String_>> string_reader(const std::string& topic) {
    const host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND);
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
    auto r = std::make_unique<TestReader<std_msgs_msg_dds__String_>>(observer_.get(), topic, q.get());
    EXPECT_TRUE(r->ok());
    return r;
  }

  // Drains the health reader into the latest sample per instance, plus every error seen.
  void drain_health() {
    health_->take([&](const beckon_msg_Health& h) {
      HealthSeen& seen = health_by_instance_[std::string(str(h.instance))];
      seen.state = std::string(str(h.state));
      seen.error = std::string(str(h.error));
      seen.rejected = h.rejected;
      if (!seen.error.empty()) health_errors_[std::string(str(h.instance))].insert(seen.error);
    });
  }
  bool health_reported_error(const std::string& instance, const std::string& part) {
    return wait_until([&] {
      drain_health();
      for (const std::string& e : health_errors_[instance])
        if (contains(e, part)) return true;
      return false;
    });
  }

  // Under the replay clock, drives the scheduler until pred holds (bounded by wall time).
  static bool spin_until(Runtime& rt, const std::function<bool()>& pred) {
    return wait_until([&] {
      rt.spin(0.001);
      return pred();
    });
  }

  static host::InstanceStatus status_of(Runtime& rt, const std::string& name) {
    for (const auto& s : rt.status())
      if (s.name == name) return s;
    ADD_FAILURE() << "no instance " << name;
    return {};
  }

  host::Registry registry_;
  TempDir dir_;
  DdsEntity observer_;
  std::unique_ptr<TestReader<beckon_msg_Health>> health_;
  std::map<std::string, HealthSeen> health_by_instance_;
  std::map<std::string, std::set<std::string>> health_errors_;
};

// Two instances: `steady` (test.good, ticking, echoing commands) and `bad` (test.throwing).
std::string containment_yaml(const std::string& steady_cmd, const std::string& steady_out, const std::string& bad_cmd,
                             const std::string& bad_params = "{}") {
  return "  - name: " + uniq("steady") + "\n"
         "    plugin: test.good\n"
         "    params: {label: x, tick_ms: 5}\n"
         "    remap: {command: " + steady_cmd + ", out: " + steady_out + "}\n"
         "  - name: " + uniq("bad") + "\n"
         "    plugin: test.throwing\n"
         "    params: " + bad_params + "\n"
         "    remap: {command: " + bad_cmd + "}\n";
}

TEST_F(RuntimeTest, ThrowingReaderIsContainedUnderReplay) {
  const std::string sc = unique_topic("steady_cmd_r"), so = unique_topic("steady_out_r"), bc = unique_topic("bad_cmd_r");
  auto rt = make(containment_yaml(sc, so, bc), "replay");
  ASSERT_TRUE(rt->start());
  auto out = string_reader(so);
  auto steady_cmd = command_writer(sc);
  auto bad_cmd = command_writer(bc);

  // Healthy first: the bad instance handles an ordinary command.
  ASSERT_TRUE(bad_cmd->write(*make_intent("hello")));
  ASSERT_TRUE(spin_until(*rt, [] { return plugin_stat("throwing", uniq("bad"), "commands") == 1; }));
  EXPECT_EQ(status_of(*rt, uniq("bad")).state, State::active);

  ASSERT_TRUE(bad_cmd->write(*make_intent("throw")));
  ASSERT_TRUE(spin_until(*rt, [&] { return status_of(*rt, uniq("bad")).state != State::active; }));
  const auto bad = status_of(*rt, uniq("bad"));
  EXPECT_EQ(bad.state, State::unconfigured);  // error processing recovered (on_error -> true)
  EXPECT_TRUE(contains(bad.error, "reader boom: asked to throw")) << bad.error;
  EXPECT_TRUE(contains(bad.error, "command")) << bad.error;  // names the port
  EXPECT_EQ(plugin_stat("throwing", uniq("bad"), "error_processing"), 1);
  EXPECT_TRUE(health_reported_error(uniq("bad"), "reader boom: asked to throw"));
  drain_health();
  EXPECT_EQ(health_by_instance_[uniq("bad")].state, "unconfigured");
  EXPECT_EQ(health_by_instance_[uniq("steady")].state, "active");
  EXPECT_EQ(health_by_instance_[uniq("steady")].error, "");

  // The other instance keeps running: its timer ticks and it still answers commands.
  const long long ticks = plugin_stat("good", uniq("steady"), "ticks");
  ASSERT_TRUE(steady_cmd->write(*make_intent("still-here")));
  std::vector<std::string> heard;
  ASSERT_TRUE(spin_until(*rt, [&] {
    out->take([&](const std_msgs_msg_dds__String_& s) { heard.emplace_back(str(s.data_)); });
    return !heard.empty() && plugin_stat("good", uniq("steady"), "ticks") > ticks;
  }));
  EXPECT_EQ(heard, std::vector<std::string>{"still-here"});
  EXPECT_EQ(status_of(*rt, uniq("steady")).state, State::active);

  // The failed instance gets nothing more: its reader went with error processing.
  ASSERT_TRUE(bad_cmd->write(*make_intent("hello")));
  rt->spin(0.05);
  EXPECT_EQ(plugin_stat("throwing", uniq("bad"), "commands"), 2);  // "hello" and "throw", not this one

  // It can be brought back, and is then healthy again.
  EXPECT_EQ(rt->transition(uniq("bad"), Transition::configure), host::Outcome::success);
  EXPECT_EQ(rt->transition(uniq("bad"), Transition::activate), host::Outcome::success);
  auto bad_cmd2 = command_writer(bc);  // the reader is new; wait until it matched
  ASSERT_TRUE(bad_cmd2->write(*make_intent("hello")));
  ASSERT_TRUE(spin_until(*rt, [] { return plugin_stat("throwing", uniq("bad"), "commands") == 3; }));
  EXPECT_EQ(status_of(*rt, uniq("bad")).state, State::active);
  EXPECT_EQ(status_of(*rt, uniq("bad")).error, "") << "a reconfigured, active instance still reports its old error";
  EXPECT_TRUE(wait_until([&] {
    drain_health();
    return health_by_instance_[uniq("bad")].state == "active" && health_by_instance_[uniq("bad")].error.empty();
  }));
}

TEST_F(RuntimeTest, ThrowingReaderIsContainedUnderRealtime) {
  const std::string sc = unique_topic("steady_cmd_rt"), so = unique_topic("steady_out_rt"), bc = unique_topic("bad_cmd_rt");
  auto rt = make(containment_yaml(sc, so, bc), "realtime");
  ASSERT_TRUE(rt->start());
  auto out = string_reader(so);
  auto steady_cmd = command_writer(sc);
  auto bad_cmd = command_writer(bc);

  ASSERT_TRUE(bad_cmd->write(*make_intent("throw")));
  ASSERT_TRUE(wait_until([&] { return status_of(*rt, uniq("bad")).state != State::active; }));
  const auto bad = status_of(*rt, uniq("bad"));
  EXPECT_EQ(bad.state, State::unconfigured);
  EXPECT_TRUE(contains(bad.error, "reader boom: asked to throw")) << bad.error;
  EXPECT_TRUE(health_reported_error(uniq("bad"), "reader boom: asked to throw"));

  // The other instance's executor is unaffected.
  const long long ticks = plugin_stat("good", uniq("steady"), "ticks");
  EXPECT_TRUE(wait_until([&] { return plugin_stat("good", uniq("steady"), "ticks") > ticks + 2; }));
  ASSERT_TRUE(steady_cmd->write(*make_intent("still-here")));
  std::vector<std::string> heard;
  EXPECT_TRUE(wait_until([&] {
    out->take([&](const std_msgs_msg_dds__String_& s) { heard.emplace_back(str(s.data_)); });
    return !heard.empty();
  }));
  EXPECT_EQ(heard, std::vector<std::string>{"still-here"});
  EXPECT_EQ(status_of(*rt, uniq("steady")).state, State::active);
  rt->stop();
  EXPECT_EQ(status_of(*rt, uniq("steady")).state, State::finalized);
  EXPECT_EQ(plugin_stat("good", uniq("steady"), "deactivate"), 1);
}

TEST_F(RuntimeTest, ThrowingTimerIsContainedUnderReplay) {
  const std::string sc = unique_topic("steady_cmd_t"), so = unique_topic("steady_out_t"), bc = unique_topic("bad_cmd_t");
  auto rt = make(containment_yaml(sc, so, bc, "{tick_ms: 10, throw_on_tick: 3}"), "replay");
  ASSERT_TRUE(rt->start());
  rt->spin(1.0);  // virtual time: the timer would tick 100 times
  const auto bad = status_of(*rt, uniq("bad"));
  EXPECT_EQ(bad.state, State::unconfigured);
  EXPECT_TRUE(contains(bad.error, "timer boom on tick 3")) << bad.error;
  // Deterministic under replay: exactly three ticks, then no more (the timer went with the error).
  EXPECT_EQ(plugin_stat("throwing", uniq("bad"), "ticks"), 3);
  EXPECT_EQ(plugin_stat("throwing", uniq("bad"), "error_processing"), 1);
  EXPECT_TRUE(health_reported_error(uniq("bad"), "timer boom on tick 3"));
  // steady ticked every 5 ms of the whole second.
  EXPECT_EQ(plugin_stat("good", uniq("steady"), "ticks"), 200);
  EXPECT_EQ(status_of(*rt, uniq("steady")).state, State::active);
}

TEST_F(RuntimeTest, ThrowingTimerIsContainedUnderRealtime) {
  const std::string sc = unique_topic("steady_cmd_tr"), so = unique_topic("steady_out_tr"), bc = unique_topic("bad_cmd_tr");
  auto rt = make(containment_yaml(sc, so, bc, "{tick_ms: 2}"), "realtime");
  ASSERT_TRUE(rt->start());
  auto bad_cmd = command_writer(bc);
  ASSERT_TRUE(bad_cmd->write(*make_intent("arm_timer")));  // the next tick throws
  ASSERT_TRUE(wait_until([&] { return status_of(*rt, uniq("bad")).state != State::active; }));
  const auto bad = status_of(*rt, uniq("bad"));
  EXPECT_EQ(bad.state, State::unconfigured);
  EXPECT_TRUE(contains(bad.error, "timer boom")) << bad.error;
  EXPECT_TRUE(health_reported_error(uniq("bad"), "timer boom"));
  const long long bad_ticks = plugin_stat("throwing", uniq("bad"), "ticks");
  const long long ticks = plugin_stat("good", uniq("steady"), "ticks");
  EXPECT_TRUE(wait_until([&] { return plugin_stat("good", uniq("steady"), "ticks") > ticks + 5; }));
  EXPECT_EQ(plugin_stat("throwing", uniq("bad"), "ticks"), bad_ticks);  // no tick after the failure
  EXPECT_EQ(status_of(*rt, uniq("steady")).state, State::active);
}

TEST_F(RuntimeTest, NonFiniteCommandsAreRejectedBeforeThePluginSeesThem) {
  const std::string cmd = unique_topic("nan_cmd"), out_topic = unique_topic("nan_out");
  auto rt = make("  - name: " + uniq("nan") + "\n"
                 "    plugin: test.good\n"
                 "    params: {label: x}\n"
                 "    remap: {command: " + cmd + ", out: " + out_topic + "}\n",
                 "replay");
  ASSERT_TRUE(rt->start());
  auto out = string_reader(out_topic);
  auto writer = command_writer(cmd);
  std::vector<std::string> heard;
  const auto take_out = [&] { out->take([&](const std_msgs_msg_dds__String_& s) { heard.emplace_back(str(s.data_)); }); };

  ASSERT_TRUE(writer->write(*make_intent("nan-action", std::nan(""))));
  ASSERT_TRUE(spin_until(*rt, [&] { return status_of(*rt, uniq("nan")).rejected == 1; }));
  ASSERT_TRUE(writer->write(*make_intent("inf-action", INFINITY)));
  ASSERT_TRUE(spin_until(*rt, [&] { return status_of(*rt, uniq("nan")).rejected == 2; }));
  EXPECT_EQ(plugin_stat("good", uniq("nan"), "commands"), 0);

  ASSERT_TRUE(writer->write(*make_intent("finite-action", 0.75)));
  ASSERT_TRUE(spin_until(*rt, [&] {
    take_out();
    return plugin_stat("good", uniq("nan"), "commands") == 1 && !heard.empty();
  }));
  EXPECT_EQ(heard, std::vector<std::string>{"finite-action"});  // the rejected ones never came out
  const auto s = status_of(*rt, uniq("nan"));
  EXPECT_EQ(s.rejected, 2u);
  EXPECT_EQ(s.state, State::active);  // a rejected sample is no error
  EXPECT_EQ(s.error, "");
  // Health carries the count.
  EXPECT_TRUE(wait_until([&] {
    drain_health();
    return health_by_instance_[uniq("nan")].rejected == 2;
  }));
}

TEST_F(RuntimeTest, RealtimeReaderGetsEverySampleOfABurst) {
  // With a deep history (a QoS override in the config, which must reach the plugin's reader and
  // writer) a burst is delivered completely: no wake-up of the executor is lost.
  const std::string cmd = unique_topic("burst_cmd"), out_topic = unique_topic("burst_out");
  const auto file = dir_.write("burst.yaml", "beckon: 1\ndomain: " + std::to_string(BECKON_TEST_DOMAIN) +
                                                 "\nclock: realtime\nqos:\n"
                                                 "  " + cmd + ": {depth: 1000}\n"
                                                 "  " + out_topic + ": {depth: 1000}\n"
                                                 "instances:\n"
                                                 "  - name: " + uniq("burst") + "\n"
                                                 "    plugin: test.good\n"
                                                 "    params: {label: x}\n"
                                                 "    remap: {command: " + cmd + ", out: " + out_topic + "}\n");
  Runtime::Options o;
  o.log_level = BECKON_LOG_ERROR;
  Runtime rt(host::load_deployment(file, registry_), o);
  ASSERT_TRUE(rt.start());
  auto out = string_reader(out_topic);
  host::QosOverride deep;
  deep.depth = 1000;
  const host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND, &deep);
  TestWriter<beckon_msg_Intent> writer(observer_.get(), cmd, q.get());
  ASSERT_TRUE(writer.wait_for_readers());
  constexpr int kSamples = 300;
  for (int i = 0; i < kSamples; ++i) ASSERT_TRUE(writer.write(*make_intent("n" + std::to_string(i))));
  EXPECT_TRUE(wait_until([&] { return plugin_stat("good", uniq("burst"), "commands") == kSamples; }))
      << plugin_stat("good", uniq("burst"), "commands") << " of " << kSamples;
  std::vector<std::string> heard;
  EXPECT_TRUE(wait_until([&] {
    out->take([&](const std_msgs_msg_dds__String_& s) { heard.emplace_back(str(s.data_)); });
    return heard.size() >= static_cast<std::size_t>(kSamples);
  }));
  ASSERT_EQ(heard.size(), static_cast<std::size_t>(kSamples));
  for (int i = 0; i < kSamples; ++i) EXPECT_EQ(heard[i], "n" + std::to_string(i));  // in order
}

TEST_F(RuntimeTest, ReplayIsDeterministic) {
  std::vector<long long> ticks;
  for (int run = 0; run < 2; ++run) {
    auto rt = make("  - name: " + uniq("det") + "\n"
                   "    plugin: test.good\n"
                   "    params: {label: x, tick_ms: 7}\n",
                   "replay");
    ASSERT_TRUE(rt->start());
    rt->spin(1.0);
    ticks.push_back(plugin_stat("good", uniq("det"), "ticks"));
    rt->spin(0.5);
    ticks.push_back(plugin_stat("good", uniq("det"), "ticks"));
  }
  // Deadlines 7, 14, ..., 994 ms fall within the first second; 1001 ... 1498 within the next half.
  EXPECT_EQ(ticks, (std::vector<long long>{142, 214, 142, 214}));
}

TEST_F(RuntimeTest, TimerDoesNotBurstAfterAPause) {
  // `paused` is deactivated while `clock` keeps virtual time moving; when `paused` comes back its
  // timer is 100 periods late. It may fire once to catch up, then keeps its period: no burst.
  auto rt = make("  - name: " + uniq("paused") + "\n    plugin: test.good\n    params: {label: x, tick_ms: 10}\n"
                 "  - name: " + uniq("clock") + "\n    plugin: test.good\n    params: {label: x, tick_ms: 10}\n",
                 "replay");
  ASSERT_TRUE(rt->start());
  rt->spin(0.1);
  EXPECT_EQ(plugin_stat("good", uniq("paused"), "ticks"), 10);
  ASSERT_EQ(rt->transition(uniq("paused"), Transition::deactivate), host::Outcome::success);
  rt->spin(1.0);
  EXPECT_EQ(plugin_stat("good", uniq("paused"), "ticks"), 10);  // nothing while inactive
  EXPECT_EQ(plugin_stat("good", uniq("clock"), "ticks"), 110);
  ASSERT_EQ(rt->transition(uniq("paused"), Transition::activate), host::Outcome::success);
  rt->spin(0.0);
  const long long caught_up = plugin_stat("good", uniq("paused"), "ticks") - 10;
  EXPECT_LE(caught_up, 1) << "a late timer fired " << caught_up << " times at once";
  rt->spin(0.1);
  EXPECT_EQ(plugin_stat("good", uniq("paused"), "ticks") - 10 - caught_up, 10);  // then every 10 ms again
}

TEST_F(RuntimeTest, HeartbeatsUnderReplay) {
  auto rt = make("  - name: " + uniq("beat") + "\n    plugin: test.good\n    params: {label: x, tick_ms: 100}\n", "replay");
  ASSERT_TRUE(rt->start());
  rt->spin(3.0);
  std::uint64_t heartbeat = 0;
  EXPECT_TRUE(wait_until([&] {
    health_->take([&](const beckon_msg_Health& h) {
      if (str(h.instance) == uniq("beat")) heartbeat = h.heartbeat;
    });
    return heartbeat == 3;
  })) << "heartbeat " << heartbeat;
}

TEST_F(RuntimeTest, ReplayTimeMovesOnWithoutAnyTimer) {
  auto rt = make("  - name: " + uniq("idle") + "\n    plugin: test.good\n    params: {label: x}\n", "replay");
  ASSERT_TRUE(rt->start());
  const std::int64_t before = rt->clock().monotonic_ns();
  rt->spin(5.0);
  EXPECT_EQ(rt->clock().monotonic_ns() - before, 5'000'000'000);
}

TEST_F(RuntimeTest, AFailedSensorNoLongerKeepsTheDeploymentRunning) {
  // The sensor's timer throws on its 3rd tick (30 ms); error processing ends its input, so a run
  // without --duration ends after the linger time instead of never.
  auto rt = make("  - name: " + uniq("source") + "\n    plugin: test.throwing_sensor\n"
                 "    params: {tick_ms: 10, throw_on_tick: 3}\n", "replay");
  ASSERT_TRUE(rt->start());
  const std::int64_t before = rt->clock().monotonic_ns();
  rt->run(std::nullopt);
  EXPECT_NEAR(static_cast<double>(rt->clock().monotonic_ns() - before) * 1e-9, 0.03 + 1.0, 0.02);  // linger 1 s
}

TEST_F(RuntimeTest, HealthIsLatchedForLateObservers) {
  auto rt = make("  - name: " + uniq("latched") + "\n    plugin: test.good\n    params: {label: x}\n", "replay");
  ASSERT_TRUE(rt->start());
  // A reader created after the fact still gets the current state of each instance.
  const host::QosPtr q = host::make_qos(BECKON_QOS_STATE);
  TestReader<beckon_msg_Health> late(observer_.get(), host::kHealthTopic, q.get());
  std::string state;
  EXPECT_TRUE(wait_until([&] {
    late.take([&](const beckon_msg_Health& h) {
      if (str(h.instance) == uniq("latched")) state = std::string(str(h.state));
    });
    return state == "active";
  }));
}

}  // namespace
}  // namespace beckon::test
