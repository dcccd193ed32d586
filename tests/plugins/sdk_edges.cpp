// Test plugins for the SDK's guarantees (tests/unit/test_sdk.cpp):
// test.timers: Timer handles: one dropped at once never fires; a one-shot's handle stops being
//   pending once it fired; a periodic timer cancelled inside its own callback; a one-shot that
//   replaces itself from its own callback (a chain).
// test.port_types: uses a port with another type than info() declares (when told to).
// test.finite: one reading port that drops non-finite samples (the default) and one that
//   allows them.
// test.dynamic: a dynamic_writer, reporting the QoS the host gave it.
#include <beckon/plugin.hpp>

#include <string>

#include "test_stats.hpp"

namespace {

using beckon_test::Stats;

class Timers : public beckon::Plugin {
 public:
  explicit Timers(const beckon_host_api& host) : Plugin(host) { Stats::get().reset(name()); }
  static beckon::TypeInfo info() {
    return {.name = "test.timers",
            .kind = beckon::Kind::sensor,
            .version = "1.0.0",
            .description =
                "Timer handles: dropped, fired, cancelled and replaced from their callbacks.",
            .license = "Apache-2.0",
            .params = {beckon::Param::string("case", "dropped", "which behaviour to show")
                           .one_of({"dropped", "one_shot", "self_cancel", "chain"})},
            .topics = {}};
  }
  void on_configure() override {
    const std::string which = param<std::string>("case");
    if (which == "dropped") {
      // A handle that goes at once takes its timer with it.
      { beckon::Timer gone = every(beckon::milliseconds(1), [this] { count("dropped_ticks"); }); }
      kept_ = every(beckon::milliseconds(5), [this] { count("kept_ticks"); });
    } else if (which == "one_shot") {
      kept_ = after(beckon::milliseconds(5), [this] {
        Stats::get().set(name(), "pending_inside", kept_.pending() ? 1 : 0);
        count("fired");
      });
      Stats::get().set(name(), "pending_before", kept_.pending() ? 1 : 0);
      probe_ = every(beckon::milliseconds(20), [this] { Stats::get().set(name(), "pending_after", kept_.pending() ? 1 : 0); });
    } else if (which == "self_cancel") {
      kept_ = every(beckon::milliseconds(2), [this] {
        count("ticks");
        if (Stats::get().value(name(), "ticks") == 3) kept_.cancel();
      });
    } else {
      chain();
    }
  }

 private:
  void chain() {
    kept_ = after(beckon::milliseconds(1), [this] {
      count("links");
      if (Stats::get().value(name(), "links") < 5) chain();
    });
  }
  void count(const char* what) { Stats::get().add(name(), what); }
  beckon::Timer kept_, probe_;
};

class PortTypes : public beckon::Plugin {
 public:
  using Plugin::Plugin;
  static beckon::TypeInfo info() {
    return {.name = "test.port_types",
            .kind = beckon::Kind::recognizer,
            .version = "1.0.0",
            .description = "Uses its ports with the declared types, or (when told) with others.",
            .license = "Apache-2.0",
            .params = {beckon::Param::string("mistake", "none", "which port to misuse")
                           .one_of({"none", "publisher", "subscriber"})},
            .topics = {
                beckon::reads<beckon_msg_Intent>("in", "test/port_types/in", beckon::Qos::command),
                beckon::writes<std_msgs_msg_dds__String_>("out", "test/port_types/out",
                                                          beckon::Qos::command)}};
  }
  void on_configure() override {
    const std::string mistake = param<std::string>("mistake");
    if (mistake == "publisher") publisher<geometry_msgs_msg_dds__Twist_>("out");
    else publisher<std_msgs_msg_dds__String_>("out");
    if (mistake == "subscriber") subscribe<beckon_msg_Utterance>("in", [](const beckon_msg_Utterance&) {});
    else subscribe<beckon_msg_Intent>("in", [](const beckon_msg_Intent&) {});
  }
};

class Finite : public beckon::Plugin {
 public:
  explicit Finite(const beckon_host_api& host) : Plugin(host) { Stats::get().reset(name()); }
  static beckon::TypeInfo info() {
    return {
        .name = "test.finite",
        .kind = beckon::Kind::recognizer,
        .version = "1.0.0",
        .description = "Counts the odometry samples that reach it on a strict and a lenient port.",
        .license = "Apache-2.0",
        .params = {},
        .topics = {
            beckon::reads<beckon_msg_Odometry>("strict", "test/finite/strict", beckon::Qos::sensor),
            beckon::reads<beckon_msg_Odometry>("lenient", "test/finite/lenient",
                                               beckon::Qos::sensor)
                .allow_non_finite()}};
  }
  void on_configure() override {
    subscribe<beckon_msg_Odometry>("strict", [this](const beckon_msg_Odometry&) { Stats::get().add(name(), "strict"); });
    subscribe<beckon_msg_Odometry>("lenient", [this](const beckon_msg_Odometry&) { Stats::get().add(name(), "lenient"); });
  }
};

class Dynamic : public beckon::Plugin {
 public:
  explicit Dynamic(const beckon_host_api& host) : Plugin(host) { Stats::get().reset(name()); }
  static beckon::TypeInfo info() {
    return {.name = "test.dynamic",
            .kind = beckon::Kind::sensor,
            .version = "1.0.0",
            .description = "Makes a writer for a topic known at run time and reports its QoS.",
            .license = "Apache-2.0",
            .params = {beckon::Param::string("topic", "test/dynamic", "the topic"),
                       beckon::Param::string("class", "sensor", "the QoS class")
                           .one_of({"command", "sensor", "state"}),
                       beckon::Param::boolean("latched", false, "transient-local")},
            .topics = {}};
  }
  void on_configure() override {
    const std::string c = param<std::string>("class");
    const beckon::Qos qos = c == "command" ? beckon::Qos::command : c == "state" ? beckon::Qos::state : beckon::Qos::sensor;
    const dds_entity_t w = dynamic_writer(*beckon::find_type("std_msgs::msg::dds_::String_"), param<std::string>("topic"),
                                          qos, param<bool>("latched"));
    dds_qos_t* q = dds_create_qos();
    dds_get_qos(w, q);
    dds_reliability_kind_t reliability{};
    dds_duration_t blocking = 0;
    dds_durability_kind_t durability{};
    dds_history_kind_t history{};
    int32_t depth = 0;
    dds_duration_t lifespan = 0;
    dds_qget_reliability(q, &reliability, &blocking);
    dds_qget_durability(q, &durability);
    dds_qget_history(q, &history, &depth);
    const bool has_lifespan = dds_qget_lifespan(q, &lifespan);
    dds_delete_qos(q);
    Stats& s = Stats::get();
    s.set(name(), "reliable", reliability == DDS_RELIABILITY_RELIABLE ? 1 : 0);
    s.set(name(), "transient_local", durability == DDS_DURABILITY_TRANSIENT_LOCAL ? 1 : 0);
    s.set(name(), "depth", depth);
    s.set(name(), "lifespan_ms", has_lifespan && lifespan != DDS_INFINITY ? lifespan / 1'000'000 : -1);
  }
};

}  // namespace

BECKON_PLUGIN(Timers)
BECKON_PLUGIN(PortTypes)
BECKON_PLUGIN(Finite)
BECKON_PLUGIN(Dynamic)
BECKON_TEST_STATS_EXPORT
