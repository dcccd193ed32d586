// Under the realtime clock, the callbacks of one instance (two timers and a reader here) never
// overlap, while two instances do run at the same time; with `dispatch: inline` too, where reader
// callbacks may run on the writer's or DDS's thread instead of the executor.
#include <atomic>
#include <thread>

#include "beckon/host/runtime.hpp"
#include "test_util.hpp"

namespace beckon::test {
namespace {

void never_overlaps_but_runs_in_parallel(const std::string& dispatch) {
  host::Registry registry;
  load_plugins(registry, {"good"});
  TempDir dir;
  const std::string cmd_a = unique_topic("busy_a"), cmd_b = unique_topic("busy_b");
  const auto file = dir.write("busy.yaml",
                              "beckon: 1\ndomain: " + std::to_string(BECKON_TEST_DOMAIN) +
                                  "\nclock: realtime\ninstances:\n"
                                  "  - name: busy_a\n"
                                  "    plugin: test.busy\n"
                                  "    params: {period_us: 300, work_us: 150}\n"
                                  "    dispatch: " + dispatch + "\n"
                                  "    remap: {command: " + cmd_a + "}\n"
                                  "  - name: busy_b\n"
                                  "    plugin: test.busy\n"
                                  "    params: {period_us: 300, work_us: 150}\n"
                                  "    dispatch: " + dispatch + "\n"
                                  "    remap: {command: " + cmd_b + "}\n");
  host::Runtime::Options o;
  o.log_level = BECKON_LOG_WARN;
  host::Runtime rt(host::load_deployment(file, registry), o);
  ASSERT_TRUE(rt.start());

  // Two threads flood the readers while both timers of each instance keep firing.
  DdsEntity participant(dds_create_participant(BECKON_TEST_DOMAIN, nullptr, nullptr));
  const host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND);
  TestWriter<beckon_msg_Intent> wa(participant.get(), cmd_a, q.get());
  TestWriter<beckon_msg_Intent> wb(participant.get(), cmd_b, q.get());
  ASSERT_TRUE(wa.wait_for_readers() && wb.wait_for_readers());
  std::atomic<bool> stop{false};
  const auto flood = [&](const TestWriter<beckon_msg_Intent>& w) {
    const auto intent = make_intent("work");
    while (!stop) {
      w.write(*intent);
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  };
  std::thread ta(flood, std::cref(wa)), tb(flood, std::cref(wb));

  const auto stat = [](const char* inst, const char* key) { return plugin_stat("good", inst, key); };
  const auto enough = [&](const char* inst) {
    return stat(inst, "timer_a") >= 200 && stat(inst, "timer_b") >= 200 && stat(inst, "reads") >= 200;
  };
  const bool ran = wait_until([&] { return enough("busy_a") && enough("busy_b"); }, std::chrono::seconds(30));
  // Two instances were inside a callback at the same moment at least once (each callback holds
  // for 150 us, thousands of times, on separate executor threads).
  const bool parallel = wait_until([&] { return stat("*", "max_parallel") >= 2; }, std::chrono::seconds(10));
  stop = true;
  ta.join();
  tb.join();
  rt.stop();

  ASSERT_TRUE(ran) << "timer_a " << stat("busy_a", "timer_a") << ", timer_b " << stat("busy_a", "timer_b")
                   << ", reads " << stat("busy_a", "reads");
  for (const char* inst : {"busy_a", "busy_b"}) {
    SCOPED_TRACE(inst);
    EXPECT_EQ(stat(inst, "overlaps"), 0);
    // No update of the unsynchronised counter was lost.
    EXPECT_EQ(stat(inst, "counter"), stat(inst, "calls"));
    EXPECT_EQ(stat(inst, "calls"), stat(inst, "timer_a") + stat(inst, "timer_b") + stat(inst, "reads"));
  }
  EXPECT_TRUE(parallel) << "two instances never ran at the same time";
}

TEST(Concurrency, OneInstanceNeverOverlapsTwoInstancesRunInParallel) {
  never_overlaps_but_runs_in_parallel("executor");
}

TEST(Concurrency, InlineDispatchNeverOverlapsEither) { never_overlaps_but_runs_in_parallel("inline"); }

}  // namespace
}  // namespace beckon::test
