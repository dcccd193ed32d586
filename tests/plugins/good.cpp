// Well-behaved test plugins built with the SDK.
//
// test.good: a parameter of every type (with ranges, allowed values and a required one), reads
// beckon::msg::Intent commands and writes std_msgs String; counts every callback it gets.
// test.backend: test.good of the backend kind (the host deactivates backends first).
// test.busy: two timers and a reader on one instance that all hammer one non-atomic counter and
// detect overlap, for the "one instance's callbacks never run concurrently" test.
#include <beckon/plugin.hpp>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include "test_stats.hpp"

namespace {

using beckon_test::Stats;

// One sequence over every lifecycle hook of every instance in this library, so tests can check
// the order in which the host takes instances down.
std::atomic<long long> g_sequence{0};
void record_order(const std::string& instance, const char* hook) {
  Stats::get().set(instance, std::string(hook) + "_order", ++g_sequence);
}

class Good : public beckon::Plugin {
 public:
  explicit Good(const beckon_host_api& host) : Plugin(host) {
    Stats::get().reset(name());
    count("constructed");
  }
  ~Good() override {
    count("destroyed");
    record_order(name(), "destroy");
  }

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "test.good",
        .kind = beckon::Kind::fusion,
        .version = "1.2.3",
        .description = "A test plugin that does everything by the book and counts its callbacks.",
        .license = "Apache-2.0",
        .params =
            {Param::boolean("enabled", true, "answer commands at all"),
             Param::integer("count", 3, "a bounded integer").range(0, 10),
             Param::real("gain", 0.5, "a bounded real number").range(0.0, 1.0).unit("m/s"),
             Param::string("mode", "fast", "one of two words").one_of({"fast", "slow"}),
             Param::path("data_file", "data.txt",
                         "a path, resolved against the config's directory"),
             Param::list("tags", beckon::Json(beckon::Json::array_t{beckon::Json("a")}),
                         "some tags")
                 .one_of({"a", "b", "c"}),
             Param::map("options", beckon::Json::object(), "free-form settings"),
             Param::string("label", "", "a required text").required(beckon::Json("hello")),
             Param::integer("tick_ms", 0, "timer period in ms; 0 = no timer").range(0, 60000)},
        .topics = {
            beckon::reads<beckon_msg_Intent>("command", "test/command", beckon::Qos::command,
                                             "commands to echo"),
            beckon::writes<std_msgs_msg_dds__String_>("out", "test/out", beckon::Qos::command,
                                                      "the action of every command heard")}};
  }

  void on_configure() override {
    count("configure");
    // Every typed accessor, so a wrong value text from the host shows up here.
    Stats::get().set(name(), "param.enabled", param<bool>("enabled") ? 1 : 0);
    Stats::get().set(name(), "param.count", param<int>("count"));
    Stats::get().set(name(), "param.gain_x1000", static_cast<long long>(param<double>("gain") * 1000));
    Stats::get().set(name(), "param.mode_is_slow", param<std::string>("mode") == "slow" ? 1 : 0);
    Stats::get().set(name(), "param.data_file_len", static_cast<long long>(param<std::string>("data_file").size()));
    Stats::get().set(name(), "param.tags", static_cast<long long>(param<std::vector<std::string>>("tags").size()));
    Stats::get().set(name(), "param.options", static_cast<long long>(param<beckon::Json>("options").size()));
    label_ = param<std::string>("label");
    enabled_ = param<bool>("enabled");
    out_ = publisher<std_msgs_msg_dds__String_>("out");
    subscribe<beckon_msg_Intent>("command", [this](const beckon_msg_Intent& intent) {
      count("commands");
      if (!enabled_) return;
      beckon::Sample<std_msgs_msg_dds__String_> msg;
      beckon::assign(msg->data_, std::string(beckon::str(intent.action)));
      out_.publish(*msg);
    });
    if (const int tick = param<int>("tick_ms"); tick > 0)
      tick_timer_ = every(beckon::milliseconds(tick), [this] { count("ticks"); });
  }
  void on_activate() override { count("activate"); }
  void on_deactivate() override {
    count("deactivate");
    record_order(name(), "deactivate");
  }
  void on_cleanup() override {
    count("cleanup");
    record_order(name(), "cleanup");
  }
  void on_shutdown() override {
    count("shutdown");
    record_order(name(), "shutdown");
  }
  bool on_error() override {
    count("error_processing");
    return true;
  }

 protected:
  void count(const char* what) { Stats::get().add(name(), what); }

 private:
  std::string label_;
  bool enabled_ = true;
  beckon::Publisher<std_msgs_msg_dds__String_> out_;
  beckon::Timer tick_timer_;
};

// test.good in the clothes of a backend, whose instances the host deactivates first.
class Backend : public Good {
 public:
  using Good::Good;
  static beckon::TypeInfo info() {
    beckon::TypeInfo t = Good::info();
    t.name = "test.backend";
    t.kind = beckon::Kind::backend;
    t.description = "test.good, but of the backend kind.";
    return t;
  }
};

// Every busy callback of every instance, to see two instances overlap.
std::atomic<int> g_active{0};

class Busy : public beckon::Plugin {
 public:
  explicit Busy(const beckon_host_api& host) : Plugin(host) { Stats::get().reset(name()); }

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "test.busy",
        .kind = beckon::Kind::fusion,
        .version = "1.0.0",
        .description = "Two timers and a reader that all touch one unsynchronised counter.",
        .license = "Apache-2.0",
        .params =
            {Param::integer("period_us", 500, "period of both timers").range(1, 1000000).unit("us"),
             Param::integer("work_us", 200, "time each callback holds the counter")
                 .range(0, 100000)
                 .unit("us")},
        .topics = {beckon::reads<beckon_msg_Intent>("command", "test/busy", beckon::Qos::command,
                                                    "more work")}};
  }

  void on_configure() override {
    work_ = std::chrono::microseconds(param<int>("work_us"));
    const auto period = std::chrono::microseconds(param<int>("period_us"));
    timer_a_ = every(period, [this] { work("timer_a"); });
    timer_b_ = every(period, [this] { work("timer_b"); });
    subscribe<beckon_msg_Intent>("command", [this](const beckon_msg_Intent&) { work("reads"); });
  }

 private:
  void work(const char* what) {
    const bool overlap = inside_.fetch_add(1) != 0;
    const int active = g_active.fetch_add(1) + 1;
    // Read, wait, write back: an overlapping callback of this instance would lose an update.
    const long long before = counter_;
    std::this_thread::sleep_for(work_);
    counter_ = before + 1;
    g_active.fetch_sub(1);
    inside_.fetch_sub(1);
    Stats& s = Stats::get();
    if (overlap) s.add(name(), "overlaps");
    s.raise_to("*", "max_parallel", active);
    s.add(name(), what);
    s.add(name(), "calls");
    s.set(name(), "counter", counter_);
  }

  std::chrono::microseconds work_{200};
  beckon::Timer timer_a_, timer_b_;
  std::atomic<int> inside_{0};
  long long counter_ = 0;  // deliberately not atomic
};

}  // namespace

BECKON_PLUGIN(Good)
BECKON_PLUGIN(Backend)
BECKON_PLUGIN(Busy)
BECKON_TEST_STATS_EXPORT
