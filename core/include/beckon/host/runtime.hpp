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

class Runtime;

struct InstanceStatus {
  std::string name;
  std::string plugin;
  State state;
  std::string error;
  std::uint32_t rejected;
};

// One plugin instance: the object the plugin made, its host API, readers, timers and executor.
class Instance {
 public:
  Instance(const ResolvedInstance& config, Runtime& runtime);
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  const std::string& name() const { return config_.name; }
  beckon_kind kind() const { return config_.type.desc->kind; }
  State state() const { return state_; }
  InstanceStatus status() const;

  // Lifecycle, run on this instance's executor. Creates the plugin object on first configure.
  Outcome transition(Transition t);

  // Realtime executor thread.
  void start_thread();
  void stop_thread();
  // Replay scheduler: handle ready readers, posted work and due timers; true if anything ran.
  bool poll();
  std::optional<std::int64_t> next_deadline() const;

 private:
  struct Reader {
    dds_entity_t reader;
    dds_entity_t condition;
    beckon_callback cb;
    void* user;
    bool removed = false;
  };
  struct Timer {
    std::int64_t period;
    bool one_shot;
    std::int64_t deadline;
    beckon_callback cb;
    void* user;
  };

  // Runs fn on the executor and waits for it (directly under replay or from the executor).
  void run_on_executor(const std::function<void()>& fn);
  Outcome transition_here(Transition t);
  bool create_object();
  void destroy_object();
  void fail(const std::string& message);  // error processing after a callback failed
  void set_state(State s);
  void attach_readers(bool attach);
  bool dispatch_reader(Reader& r);
  bool fire_due_timers();
  bool run_tasks();
  void loop();

  // beckon_host_api functions; ctx is the Instance.
  static const char* api_param(void* ctx, const char* name);
  static const char* api_topic_name(void* ctx, const char* port);
  static const void* api_topic_qos(void* ctx, const char* port);
  static int api_topic_class(void* ctx, const char* port);
  static std::int64_t api_now_ns(void* ctx);
  static void api_log(void* ctx, beckon_log_level level, const char* message);
  static std::uint64_t api_add_timer(void* ctx, std::int64_t period_ns, int one_shot, beckon_callback cb, void* user);
  static void api_cancel_timer(void* ctx, std::uint64_t id);
  static int api_add_reader(void* ctx, std::int32_t reader, beckon_callback cb, void* user);
  static void api_remove_reader(void* ctx, std::int32_t reader);
  static void api_post(void* ctx, beckon_callback cb, void* user);
  static void api_reject_sample(void* ctx, const char* port, const char* why);
  static void api_input_finished(void* ctx);
  static void on_data_available(dds_entity_t reader, void* arg);  // inline dispatch

  const ResolvedInstance config_;
  Runtime& runtime_;
  beckon_host_api api_{};
  std::map<std::string, std::string> param_text_;
  std::map<std::string, std::string> topic_of_port_;
  std::map<std::string, QosPtr> qos_of_port_;
  void* object_ = nullptr;
  std::atomic<State> state_{State::unconfigured};
  std::string last_error_;
  std::atomic<std::uint32_t> rejected_{0};

  std::vector<Reader> readers_;
  std::map<std::uint64_t, Timer> timers_;
  std::uint64_t next_timer_id_ = 1;

  Entity waitset_;
  Entity guard_;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  // Held while plugin code runs on the executor thread, and by inline dispatch on a DDS thread,
  // so one instance's callbacks never overlap. Inline dispatch only try-locks it.
  std::mutex callback_mutex_;
  std::atomic<bool> inline_missed_{false};  // a sample came while busy: the executor takes it
  mutable std::mutex task_mutex_;
  std::deque<std::function<void()>> control_;  // transitions requested by the runtime
  std::deque<std::pair<beckon_callback, void*>> posted_;
};

class Runtime {
 public:
  struct Options {
    std::string bus_log;  // write every sample on the deployment's topics as JSON lines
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

  // Finer control for the conformance kit and tests.
  Outcome transition(const std::string& instance, Transition t);
  void spin(double seconds);
  std::vector<InstanceStatus> status() const;
  Instance* find(const std::string& name);

  // Used by instances.
  const Deployment& deployment() const { return deployment_; }
  Clock& clock() { return clock_; }
  dds_entity_t participant() const { return participant_.get(); }
  void log(const std::string& who, beckon_log_level level, const std::string& message);
  void report_health(const Instance& instance);
  void input_finished(const std::string& who);
  const QosOverride* qos_override(const std::string& topic) const;

 private:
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
