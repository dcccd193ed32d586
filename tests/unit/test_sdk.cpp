// The SDK's guarantees to plugin authors, on the real host and bus: Timer handles, ports used
// only with their declared types, non-finite samples dropped on every reading port unless it
// allows them, and dynamic writers with the host's QoS and the config's overrides.
#include <cmath>

#include "plugin_test.hpp"

namespace beckon::test {
namespace {

std::string unique(const std::string& base) { return base + "_" + std::to_string(getpid()); }
bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class Sdk : public PluginTest {
 protected:
  void SetUp() override { load_test_plugins({"sdk", "good"}); }
  static long long stat(const std::string& instance, const std::string& key) { return plugin_stat("sdk", instance, key); }
};

TEST_F(Sdk, ATimerStopsWithItsHandle) {
  const std::string name = unique("dropped");
  auto rt = runtime(instance(name, "test.timers", "{case: dropped}"));
  ASSERT_TRUE(rt->start());
  ASSERT_TRUE(spin_until(*rt, [&] { return stat(name, "kept_ticks") >= 20; }));
  EXPECT_EQ(stat(name, "dropped_ticks"), 0) << "a timer whose handle was gone fired";
}

TEST_F(Sdk, AOneShotIsPendingUntilItFires) {
  const std::string name = unique("one_shot");
  auto rt = runtime(instance(name, "test.timers", "{case: one_shot}"));
  ASSERT_TRUE(rt->start());
  ASSERT_TRUE(spin_until(*rt, [&] { return stat(name, "fired") == 1 && stat(name, "pending_after") == 0; }));
  EXPECT_EQ(stat(name, "pending_before"), 1);
  EXPECT_EQ(stat(name, "pending_inside"), 0);  // a firing one-shot is already done
  rt->spin(0.1);
  EXPECT_EQ(stat(name, "fired"), 1);
}

TEST_F(Sdk, ATimerCancelledOrReplacedInItsOwnCallback) {
  const std::string stops = unique("self_cancel"), chained = unique("chain");
  auto rt = runtime(instance(stops, "test.timers", "{case: self_cancel}") + instance(chained, "test.timers", "{case: chain}"));
  ASSERT_TRUE(rt->start());
  ASSERT_TRUE(spin_until(*rt, [&] { return stat(stops, "ticks") == 3 && stat(chained, "links") == 5; }));
  rt->spin(0.2);  // 100 more periods of either
  EXPECT_EQ(stat(stops, "ticks"), 3);
  EXPECT_EQ(stat(chained, "links"), 5);
  EXPECT_EQ(status_of(*rt, stops).error, "");
}

TEST_F(Sdk, APortUsedWithAnotherTypeThanDeclaredFailsConfigure) {
  auto good = runtime(instance(unique("right"), "test.port_types", "{mistake: none}"));
  EXPECT_TRUE(good->start()) << good->status().front().error;
  good->stop();
  for (const auto& [mistake, types] : std::map<std::string, std::pair<std::string, std::string>>{
           {"publisher", {"std_msgs::msg::dds_::String_", "geometry_msgs::msg::dds_::Twist_"}},
           {"subscriber", {"beckon::msg::Intent", "beckon::msg::Utterance"}}}) {
    auto rt = runtime(instance(unique("wrong_" + mistake), "test.port_types", "{mistake: " + mistake + "}"));
    const std::string error = start_error(*rt);
    EXPECT_TRUE(contains(error, "is declared in info() with type " + types.first + ", not " + types.second)) << error;
  }
}

TEST_F(Sdk, NonFiniteSamplesAreDroppedOnEveryPortUnlessItAllowsThem) {
  const std::string name = unique("finite");
  const std::string strict = unique_topic("strict"), lenient = unique_topic("lenient");
  const std::string qos = "  " + strict + ": {reliability: reliable, depth: 100}\n  " + lenient +
                          ": {reliability: reliable, depth: 100}\n";
  auto rt = runtime(instance(name, "test.finite", "{}", {{"strict", strict}, {"lenient", lenient}}), "replay", qos);
  ASSERT_TRUE(rt->start());
  const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  TestWriter<beckon_msg_Odometry> to_strict(rt->participant(), strict, q.get()), to_lenient(rt->participant(), lenient, q.get());
  ASSERT_TRUE(to_strict.wait_for_readers() && to_lenient.wait_for_readers());
  Sample<beckon_msg_Odometry> finite, nan;
  finite->x = 1;
  nan->x = std::nan("");
  nan->yaw = INFINITY;
  for (const auto* w : {&to_strict, &to_lenient}) {
    ASSERT_TRUE(w->write(*finite));
    ASSERT_TRUE(w->write(*nan));
    ASSERT_TRUE(w->write(*finite));
  }
  ASSERT_TRUE(spin_until(*rt, [&] { return stat(name, "strict") == 2 && stat(name, "lenient") == 3; }));
  EXPECT_EQ(status_of(*rt, name).rejected, 1u);  // counted, on the sensor port too
  rt->spin(0.05);
  EXPECT_EQ(stat(name, "strict"), 2);
}

TEST_F(Sdk, ADynamicWriterGetsTheHostsQosAndTheConfigsOverride) {
  const std::string plain = unique("plain"), overridden = unique("overridden"), latched = unique("latched");
  const std::string topic = unique_topic("dynamic");
  // A config may only override topics that ports use: test.good writes this one too.
  auto rt = runtime(instance(plain, "test.dynamic", "{topic: " + unique_topic("other") + ", class: command}") +
                        instance(overridden, "test.dynamic", "{topic: " + topic + ", class: sensor}") +
                        instance(unique("good"), "test.good", "{label: x}", {{"out", topic}}) +
                        instance(latched, "test.dynamic", "{topic: " + unique_topic("latched") + ", class: sensor, latched: true}"),
                    "replay", "  " + topic + ": {reliability: reliable, depth: 7}\n");
  ASSERT_TRUE(rt->start());
  // The command class as the host makes it for ports: reliable, keep last 10, 1 s lifespan.
  EXPECT_EQ(stat(plain, "reliable"), 1);
  EXPECT_EQ(stat(plain, "depth"), 10);
  EXPECT_EQ(stat(plain, "lifespan_ms"), 1000);
  EXPECT_EQ(stat(plain, "transient_local"), 0);
  // A sensor topic the config makes reliable and 7 deep.
  EXPECT_EQ(stat(overridden, "reliable"), 1);
  EXPECT_EQ(stat(overridden, "depth"), 7);
  // Latched: transient-local, the class otherwise unchanged (best effort sensor data).
  EXPECT_EQ(stat(latched, "transient_local"), 1);
  EXPECT_EQ(stat(latched, "reliable"), 0);
}

}  // namespace
}  // namespace beckon::test
