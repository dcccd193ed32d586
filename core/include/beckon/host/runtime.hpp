// Running a validated deployment: one DDS participant, one executor per instance (a thread under
// the realtime clock, one deterministic scheduler for all under the replay clock), lifecycle
// driven in config order, health published latched on beckon/health.
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "beckon/host/config.hpp"
#include "beckon/host/lifecycle.hpp"
#include "beckon/msgs.hpp"

namespace beckon::host {

inline constexpr const char* kHealthTopic = "beckon/health";

// Owns one DDS entity handle.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t e) : e_(e) {}
  ~Entity() { reset(); }
  Entity(Entity&& o) noexcept : e_(std::exchange(o.e_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      e_ = std::exchange(o.e_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  dds_entity_t get() const { return e_; }
  void reset() {
    if (e_ > 0) dds_delete(e_);
    e_ = 0;
  }

 private:
  dds_entity_t e_ = 0;
};

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

// The QoS of a topic class, with an optional per-topic override from the config. A liveliness
// override applies to writers only (direction BECKON_WRITES).
QosPtr make_qos(beckon_qos_class qos_class, const QosOverride* override_settings = nullptr,
                beckon_direction direction = BECKON_READS);

// Host clock: wall time (realtime) or a virtual time that the scheduler advances (replay).
class Clock {
 public:
  explicit Clock(ClockMode mode);
  ClockMode mode() const { return mode_; }
  std::int64_t now_ns() const;        // for stamps: wall clock, or replay time
  std::int64_t monotonic_ns() const;  // for timers: steady clock, or replay time
  void advance_to(std::int64_t t);    // replay only
  double elapsed_s() const;           // since start, for log lines

 private:
  ClockMode mode_;
  std::atomic<std::int64_t> replay_ns_{0};
  std::int64_t start_mono_;
};

class Instance;  // one plugin instance and its executor (runtime.cpp)

struct InstanceStatus {
  std::string name;
  std::string plugin;
  State state;
  std::string error;
  std::uint32_t rejected;
};

class Runtime {
 public:
  struct Options {
    std::string bus_log;  // write every sample on the deployment's topics as JSON lines
    std::vector<std::string> bus_log_topics;  // only these (empty: all); clouds make gigabytes
    beckon_log_level log_level = BECKON_LOG_INFO;
    bool publish_health = true;
    // Hear no other process on the domain (always so under the replay clock); the conformance
    // kit uses it so parallel checks and tests cannot disturb each other.
    bool isolated = false;
  };

  Runtime(Deployment deployment, Options options);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Configure, then activate every instance in config order. False (with errors logged) when one
  // fails; the caller then calls stop().
  bool start();
  // Until the duration passes, a signal arrives, or linger seconds after a source finished.
  void run(std::optional<double> duration_s);
  // Deactivate backends first (they stop their robots), then the rest in reverse order; clean up,
  // shut down and destroy in reverse order. Idempotent.
  void stop();
  void request_stop() { stop_requested_ = true; }
  static void install_signal_handlers();

  // Finer control for the conformance kit and tests: drive one instance's lifecycle (after
  // start_executor, under the realtime clock) without start() and run().
  void start_executor(const std::string& instance);
  Outcome transition(const std::string& instance, Transition t);
  void spin(double seconds);
  std::vector<InstanceStatus> status() const;

  // Used by instances.
  const Deployment& deployment() const { return deployment_; }
  Clock& clock() { return clock_; }
  dds_entity_t participant() const { return participant_.get(); }
  void log(const std::string& who, beckon_log_level level, const std::string& message);
  void report_health(const Instance& instance);
  void input_finished(const std::string& who);
  const QosOverride* qos_override(const std::string& topic) const;

 private:
  Instance& find(const std::string& name);  // throws std::invalid_argument for an unknown name
  bool run_replay_step(std::int64_t end_ns);
  void drain_bus_log();
  void heartbeat();

  Deployment deployment_;
  Options options_;
  Clock clock_;
  std::shared_ptr<Entity> isolated_domain_;  // replay: a domain that hears no other process
  Entity participant_;
  Entity health_topic_;
  Entity health_writer_;
  std::vector<std::unique_ptr<Instance>> instances_;  // config order
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> stopped_{false};
  std::optional<std::int64_t> finish_at_ns_;  // monotonic time to wind down
  std::set<std::string> finished_sensors_;    // sensor instances whose input has ended
  std::mutex finish_mutex_;
  std::mutex log_mutex_;
  std::map<std::string, std::uint64_t> heartbeats_;
  std::mutex health_mutex_;
  std::int64_t next_heartbeat_ns_ = 0;

  struct LogTopic {
    std::string name;
    const TypeSupport* type;
    Entity topic;
    Entity reader;
  };
  std::vector<LogTopic> log_topics_;
  std::ofstream bus_log_;
  std::mutex bus_log_mutex_;
  std::thread bus_log_thread_;
  std::atomic<bool> bus_log_stop_{false};
};

}  // namespace beckon::host
