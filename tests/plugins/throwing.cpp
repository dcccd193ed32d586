// Misbehaving test plugins built with the SDK: every way a C++ plugin can throw.
//
// test.throwing: its reader callback throws on a command whose action is "throw"; its timer
//   throws once told to (a command "arm_timer", or the throw_on_tick parameter).
// test.ctor_throws: its constructor throws.
// test.configure_throws: its on_configure throws.
// test.refuses: its on_activate refuses (beckon::Refused), which is a failure, not an error.
#include <beckon/plugin.hpp>

#include <stdexcept>
#include <string>

#include "test_stats.hpp"

namespace {

using beckon_test::Stats;

class Throwing : public beckon::Plugin {
 public:
  explicit Throwing(const beckon_host_api& host) : Plugin(host) {
    Stats::get().reset(name());
    count("constructed");
  }
  ~Throwing() override { count("destroyed"); }

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "test.throwing",
        .kind = beckon::Kind::fusion,
        .version = "1.0.0",
        .description = "Throws from its reader callback or timer when told to.",
        .license = "Apache-2.0",
        .params = {Param::integer("tick_ms", 10, "timer period").range(1, 10000).unit("ms"),
                   Param::integer("throw_on_tick", 0, "the timer throws on this tick; 0 = never")
                       .range(0, 1000000),
                   Param::boolean("recover", true, "what on_error answers")},
        .topics = {beckon::reads<beckon_msg_Intent>(
            "command", "test/throwing", beckon::Qos::command,
            "\"throw\" throws, \"arm_timer\" makes the next tick throw")}};
  }

  void on_configure() override {
    count("configure");
    armed_ = false;
    ticks_ = 0;
    throw_on_tick_ = param<int>("throw_on_tick");
    recover_ = param<bool>("recover");
    subscribe<beckon_msg_Intent>("command", [this](const beckon_msg_Intent& intent) {
      const std::string action(beckon::str(intent.action));
      count("commands");
      if (action == "throw") throw std::runtime_error("reader boom: asked to throw");
      if (action == "arm_timer") armed_ = true;
    });
    tick_timer_ = every(beckon::milliseconds(param<int>("tick_ms")), [this] {
      ++ticks_;
      count("ticks");
      if (armed_ || (throw_on_tick_ > 0 && ticks_ == throw_on_tick_))
        throw std::runtime_error("timer boom on tick " + std::to_string(ticks_));
    });
  }
  void on_activate() override { count("activate"); }
  void on_deactivate() override { count("deactivate"); }
  void on_cleanup() override { count("cleanup"); }
  void on_shutdown() override { count("shutdown"); }
  bool on_error() override {
    count("error_processing");
    return recover_;
  }

 private:
  void count(const char* what) { Stats::get().add(name(), what); }

  beckon::Timer tick_timer_;
  bool armed_ = false;
  bool recover_ = true;
  int ticks_ = 0;
  int throw_on_tick_ = 0;
};

// test.throwing as a sensor: a source whose failure ends its input.
class ThrowingSensor : public Throwing {
 public:
  using Throwing::Throwing;
  static beckon::TypeInfo info() {
    beckon::TypeInfo t = Throwing::info();
    t.name = "test.throwing_sensor";
    t.kind = beckon::Kind::sensor;
    t.description = "test.throwing, but of the sensor kind.";
    return t;
  }
};

class CtorThrows : public beckon::Plugin {
 public:
  explicit CtorThrows(const beckon_host_api& host) : Plugin(host) {
    Stats::get().reset(name());
    throw std::runtime_error("ctor boom: no such device");
  }
  static beckon::TypeInfo info() {
    return {.name = "test.ctor_throws",
            .kind = beckon::Kind::sensor,
            .version = "1.0.0",
            .description = "Its constructor throws.",
            .license = "Apache-2.0",
            .params = {},
            .topics = {}};
  }
};

class ConfigureThrows : public beckon::Plugin {
 public:
  explicit ConfigureThrows(const beckon_host_api& host) : Plugin(host) { Stats::get().reset(name()); }
  ~ConfigureThrows() override { Stats::get().add(name(), "destroyed"); }
  static beckon::TypeInfo info() {
    return {.name = "test.configure_throws",
            .kind = beckon::Kind::sensor,
            .version = "1.0.0",
            .description = "Its on_configure throws.",
            .license = "Apache-2.0",
            .params = {},
            .topics = {}};
  }
  void on_configure() override { throw std::runtime_error("configure boom: bad calibration"); }
  bool on_error() override {
    Stats::get().add(name(), "error_processing");
    return true;
  }
};

class Refuses : public beckon::Plugin {
 public:
  explicit Refuses(const beckon_host_api& host) : Plugin(host) { Stats::get().reset(name()); }
  static beckon::TypeInfo info() {
    return {.name = "test.refuses",
            .kind = beckon::Kind::sensor,
            .version = "1.0.0",
            .description = "Its on_activate refuses.",
            .license = "Apache-2.0",
            .params = {},
            .topics = {}};
  }
  void on_activate() override {
    Stats::get().add(name(), "activate");
    throw beckon::Refused("not ready yet");
  }
  bool on_error() override {
    Stats::get().add(name(), "error_processing");
    return true;
  }
};

}  // namespace

BECKON_PLUGIN(Throwing)
BECKON_PLUGIN(ThrowingSensor)
BECKON_PLUGIN(CtorThrows)
BECKON_PLUGIN(ConfigureThrows)
BECKON_PLUGIN(Refuses)
BECKON_TEST_STATS_EXPORT
