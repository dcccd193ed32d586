// The lifecycle table against the ROS 2 managed-node state machine (rcl_lifecycle's default):
//
//   configure   unconfigured -> inactive      (failure: unconfigured)
//   activate    inactive     -> active        (failure: inactive)
//   deactivate  active       -> inactive      (failure: active)
//   cleanup     inactive     -> unconfigured  (failure: inactive)
//   shutdown    unconfigured | inactive | active -> finalized (failure: finalized too)
//   any of them on error -> error processing: success -> unconfigured, failure/error -> finalized
//   finalized allows nothing.
#include <array>
#include <optional>

#include "beckon/host/lifecycle.hpp"
#include "beckon/host/runtime.hpp"
#include "test_util.hpp"

namespace beckon::host {
namespace {

constexpr std::array kStates{State::unconfigured, State::inactive, State::active, State::finalized};
constexpr std::array kTransitions{Transition::configure, Transition::activate, Transition::deactivate,
                                  Transition::cleanup, Transition::shutdown};

struct Row {
  State from;
  Transition t;
  State success;
  State failure;
};

// The ROS 2 table, written out independently of the implementation.
const Row kTable[] = {
    {State::unconfigured, Transition::configure, State::inactive, State::unconfigured},
    {State::inactive, Transition::activate, State::active, State::inactive},
    {State::active, Transition::deactivate, State::inactive, State::active},
    {State::inactive, Transition::cleanup, State::unconfigured, State::inactive},
    {State::unconfigured, Transition::shutdown, State::finalized, State::finalized},
    {State::inactive, Transition::shutdown, State::finalized, State::finalized},
    {State::active, Transition::shutdown, State::finalized, State::finalized},
};

std::optional<Row> row(State from, Transition t) {
  for (const Row& r : kTable)
    if (r.from == from && r.t == t) return r;
  return std::nullopt;
}

TEST(Lifecycle, AllowedMatchesTheRos2TableForEveryPair) {
  int allowed_pairs = 0;
  for (State s : kStates)
    for (Transition t : kTransitions) {
      SCOPED_TRACE(std::string(to_string(s)) + " + " + std::string(to_string(t)));
      EXPECT_EQ(allowed(s, t), row(s, t).has_value());
      allowed_pairs += allowed(s, t) ? 1 : 0;
    }
  EXPECT_EQ(allowed_pairs, 7);
}

TEST(Lifecycle, AfterSuccessFailureAndErrorForEveryAllowedPair) {
  for (const Row& r : kTable) {
    SCOPED_TRACE(std::string(to_string(r.from)) + " + " + std::string(to_string(r.t)));
    EXPECT_EQ(after(r.from, r.t, Outcome::success), r.success);
    EXPECT_EQ(after(r.from, r.t, Outcome::failure), r.failure);
    // On error the state does not move by itself: the caller runs error processing next.
    EXPECT_EQ(after(r.from, r.t, Outcome::error), r.from);
  }
}

TEST(Lifecycle, ErrorProcessing) {
  EXPECT_EQ(after_error_processing(Outcome::success), State::unconfigured);
  EXPECT_EQ(after_error_processing(Outcome::failure), State::finalized);
  EXPECT_EQ(after_error_processing(Outcome::error), State::finalized);
}

TEST(Lifecycle, FinalizedIsTerminal) {
  for (Transition t : kTransitions) EXPECT_FALSE(allowed(State::finalized, t)) << to_string(t);
}

TEST(Lifecycle, NamesAndAbiValues) {
  EXPECT_EQ(to_string(State::unconfigured), "unconfigured");
  EXPECT_EQ(to_string(State::inactive), "inactive");
  EXPECT_EQ(to_string(State::active), "active");
  EXPECT_EQ(to_string(State::finalized), "finalized");
  EXPECT_EQ(to_string(Transition::configure), "configure");
  EXPECT_EQ(to_string(Transition::activate), "activate");
  EXPECT_EQ(to_string(Transition::deactivate), "deactivate");
  EXPECT_EQ(to_string(Transition::cleanup), "cleanup");
  EXPECT_EQ(to_string(Transition::shutdown), "shutdown");
  EXPECT_EQ(to_abi(Transition::configure), BECKON_TRANSITION_CONFIGURE);
  EXPECT_EQ(to_abi(Transition::activate), BECKON_TRANSITION_ACTIVATE);
  EXPECT_EQ(to_abi(Transition::deactivate), BECKON_TRANSITION_DEACTIVATE);
  EXPECT_EQ(to_abi(Transition::cleanup), BECKON_TRANSITION_CLEANUP);
  EXPECT_EQ(to_abi(Transition::shutdown), BECKON_TRANSITION_SHUTDOWN);
}

// The runtime drives real instances through the same table.
class LifecycleRuntime : public ::testing::Test {
 protected:
  void SetUp() override { test::load_plugins(registry_, {"good", "throwing"}); }
  std::unique_ptr<Runtime> make(const std::string& instances_yaml) {
    const auto file = dir_.write("d.yaml", "beckon: 1\ndomain: " + std::to_string(BECKON_TEST_DOMAIN) +
                                               "\nclock: replay\ninstances:\n" + instances_yaml);
    Runtime::Options o;
    o.log_level = BECKON_LOG_ERROR;
    return std::make_unique<Runtime>(load_deployment(file, registry_), o);
  }
  Registry registry_;
  test::TempDir dir_;
};

TEST_F(LifecycleRuntime, WalksTheTableAndCallsEachHookOnce) {
  auto rt = make("  - name: lc\n    plugin: test.good\n    params: {label: x}\n");
  const auto state = [&] { return rt->status().at(0).state; };
  const auto stat = [&](const char* k) { return test::plugin_stat("good", "lc", k); };
  EXPECT_EQ(state(), State::unconfigured);
  EXPECT_EQ(stat("constructed"), -1);  // nothing is created before configure

  // Not allowed: refused without calling the plugin.
  EXPECT_EQ(rt->transition("lc", Transition::activate), Outcome::failure);
  EXPECT_EQ(rt->transition("lc", Transition::cleanup), Outcome::failure);
  EXPECT_EQ(state(), State::unconfigured);

  EXPECT_EQ(rt->transition("lc", Transition::configure), Outcome::success);
  EXPECT_EQ(state(), State::inactive);
  EXPECT_EQ(stat("constructed"), 1);
  EXPECT_EQ(stat("configure"), 1);
  EXPECT_EQ(rt->transition("lc", Transition::configure), Outcome::failure);  // not twice
  EXPECT_EQ(stat("configure"), 1);

  EXPECT_EQ(rt->transition("lc", Transition::activate), Outcome::success);
  EXPECT_EQ(state(), State::active);
  EXPECT_EQ(rt->transition("lc", Transition::deactivate), Outcome::success);
  EXPECT_EQ(state(), State::inactive);
  EXPECT_EQ(rt->transition("lc", Transition::cleanup), Outcome::success);
  EXPECT_EQ(state(), State::unconfigured);
  // Configure again reuses the object.
  EXPECT_EQ(rt->transition("lc", Transition::configure), Outcome::success);
  EXPECT_EQ(stat("constructed"), 1);
  EXPECT_EQ(stat("configure"), 2);
  EXPECT_EQ(rt->transition("lc", Transition::activate), Outcome::success);
  EXPECT_EQ(rt->transition("lc", Transition::shutdown), Outcome::success);
  EXPECT_EQ(state(), State::finalized);
  EXPECT_EQ(stat("activate"), 2);
  EXPECT_EQ(stat("deactivate"), 1);
  EXPECT_EQ(stat("cleanup"), 1);
  EXPECT_EQ(stat("shutdown"), 1);
  for (Transition t : kTransitions) EXPECT_EQ(rt->transition("lc", t), Outcome::failure);
  EXPECT_EQ(stat("error_processing"), 0);
  EXPECT_THROW(rt->transition("nobody", Transition::configure), std::invalid_argument);
  rt.reset();
  EXPECT_EQ(test::plugin_stat("good", "lc", "destroyed"), 1);
}

TEST_F(LifecycleRuntime, RefusedTransitionKeepsTheState) {
  auto rt = make("  - name: no\n    plugin: test.refuses\n");
  EXPECT_EQ(rt->transition("no", Transition::configure), Outcome::success);
  EXPECT_EQ(rt->transition("no", Transition::activate), Outcome::failure);
  EXPECT_EQ(rt->status().at(0).state, State::inactive);
  EXPECT_EQ(test::plugin_stat("throwing", "no", "activate"), 1);
  EXPECT_EQ(test::plugin_stat("throwing", "no", "error_processing"), 0);  // a refusal is no error
  EXPECT_EQ(rt->status().at(0).error, "");
  // start() reports the refusal.
  auto again = make("  - name: no2\n    plugin: test.refuses\n");
  EXPECT_FALSE(again->start());
  EXPECT_EQ(again->status().at(0).state, State::inactive);
}

TEST_F(LifecycleRuntime, ErrorProcessingThatFailsFinalizes) {
  auto rt = make("  - name: t\n    plugin: test.throwing\n    params: {recover: false, throw_on_tick: 1}\n");
  ASSERT_TRUE(rt->start());
  rt->spin(0.1);
  const auto s = rt->status().at(0);
  EXPECT_EQ(s.state, State::finalized);
  EXPECT_NE(s.error.find("timer boom on tick 1"), std::string::npos) << s.error;
  EXPECT_EQ(test::plugin_stat("throwing", "t", "error_processing"), 1);
  for (Transition t : kTransitions) EXPECT_EQ(rt->transition("t", t), Outcome::failure);
}

TEST_F(LifecycleRuntime, StopTakesBackendsDownFirstAndDestroysInReverse) {
  auto rt = make("  - name: a\n    plugin: test.good\n    params: {label: x}\n"
                 "  - name: b\n    plugin: test.backend\n    params: {label: x}\n"
                 "  - name: c\n    plugin: test.good\n    params: {label: x}\n"
                 "  - name: d\n    plugin: test.backend\n    params: {label: x}\n");
  ASSERT_TRUE(rt->start());
  rt->stop();
  rt->stop();  // idempotent
  const auto order = [](const char* inst, const char* hook) {
    return test::plugin_stat("good", inst, std::string(hook) + "_order");
  };
  // Backends stop first (so robots halt while their command sources still exist), in reverse
  // config order; then the rest, in reverse config order.
  EXPECT_LT(order("d", "deactivate"), order("b", "deactivate"));
  EXPECT_LT(order("b", "deactivate"), order("c", "deactivate"));
  EXPECT_LT(order("c", "deactivate"), order("a", "deactivate"));
  for (const char* inst : {"a", "b", "c", "d"}) {
    EXPECT_EQ(test::plugin_stat("good", inst, "deactivate"), 1) << inst;
    EXPECT_EQ(test::plugin_stat("good", inst, "cleanup"), 1) << inst;
    EXPECT_EQ(test::plugin_stat("good", inst, "shutdown"), 1) << inst;
    EXPECT_EQ(test::plugin_stat("good", inst, "destroyed"), 0) << inst;  // objects live until the runtime goes
    EXPECT_LT(order(inst, "deactivate"), order(inst, "cleanup"));
    EXPECT_LT(order(inst, "cleanup"), order(inst, "shutdown"));
  }
  rt.reset();
  // Objects are destroyed in reverse config order.
  EXPECT_LT(order("d", "destroy"), order("c", "destroy"));
  EXPECT_LT(order("c", "destroy"), order("b", "destroy"));
  EXPECT_LT(order("b", "destroy"), order("a", "destroy"));
}

TEST_F(LifecycleRuntime, WithoutBackendsEverythingGoesInReverseOrder) {
  auto rt = make("  - name: first\n    plugin: test.good\n    params: {label: x}\n"
                 "  - name: second\n    plugin: test.good\n    params: {label: x}\n"
                 "  - name: third\n    plugin: test.good\n    params: {label: x}\n");
  ASSERT_TRUE(rt->start());
  rt.reset();  // the destructor stops
  const auto order = [](const char* inst, const char* hook) {
    return test::plugin_stat("good", inst, std::string(hook) + "_order");
  };
  for (const char* hook : {"deactivate", "cleanup", "shutdown", "destroy"}) {
    SCOPED_TRACE(hook);
    EXPECT_GT(order("first", hook), 0);
    EXPECT_LT(order("third", hook), order("second", hook));
    EXPECT_LT(order("second", hook), order("first", hook));
  }
}

TEST_F(LifecycleRuntime, ParametersReachThePluginTyped) {
  dir_.write("rel.txt", "");
  auto rt = make("  - name: p\n"
                 "    plugin: test.good\n"
                 "    params: {label: x, enabled: false, count: 7, gain: 0.25, mode: slow, tags: [a, b, c],\n"
                 "             options: {k: 1, j: [2]}, data_file: rel.txt}\n");
  ASSERT_EQ(rt->transition("p", Transition::configure), Outcome::success);
  const auto stat = [](const char* k) { return test::plugin_stat("good", "p", k); };
  EXPECT_EQ(stat("param.enabled"), 0);
  EXPECT_EQ(stat("param.count"), 7);
  EXPECT_EQ(stat("param.gain_x1000"), 250);
  EXPECT_EQ(stat("param.mode_is_slow"), 1);
  EXPECT_EQ(stat("param.tags"), 3);
  EXPECT_EQ(stat("param.options"), 2);
  EXPECT_EQ(stat("param.data_file_len"), static_cast<long long>((dir_.path() / "rel.txt").string().size()));
}

}  // namespace
}  // namespace beckon::host
