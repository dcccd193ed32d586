// The beckon C++ SDK: write a plugin as a class, register it with one line.
//
//   class Hello : public beckon::Plugin {
//    public:
//     using Plugin::Plugin;
//     static beckon::TypeInfo info() {
//       return {.name = "sensor.hello",
//               .kind = beckon::Kind::sensor,
//               .version = "1.0.0",
//               .description = "Says hello.",
//               .license = "Apache-2.0",
//               .params = {beckon::Param::real("period", 1.0, "seconds between greetings").range(0.01, 60)},
//               .topics = {beckon::writes<std_msgs_msg_dds__String_>("out", "rt/hello", beckon::Qos::sensor)}};
//     }
//     void on_configure() override {
//       out_ = publisher<std_msgs_msg_dds__String_>("out");
//       tick_ = every(beckon::to_nanoseconds(param<double>("period")), [this] { ... out_.publish(msg); });
//     }
//    private:
//     beckon::Publisher<std_msgs_msg_dds__String_> out_;
//     beckon::Timer tick_;  // the timer runs while this handle lives
//   };
//   BECKON_PLUGIN(Hello)
//
// Lifecycle hooks follow ROS 2: return normally to succeed, throw beckon::Refused to refuse a
// transition (the instance stays where it was), throw anything else for an error (the host runs
// error processing). Callbacks of one instance never run concurrently, so no locks are needed.
// Readers, writers and timers are made in on_configure and released by the SDK on cleanup; a
// timer also stops when its Timer handle goes. Samples with a NaN or infinite number are dropped
// (and counted) before a reader's callback sees them, on every port that does not declare
// allow_non_finite().
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "beckon/json.hpp"
#include "beckon/msgs.hpp"
#include "beckon/plugin_abi.h"

namespace beckon {

// The plugin source API's version (semantic): 2 made timers RAII handles, checks every port's type
// and NaN on every reading port.
inline constexpr const char* kSdkVersion = "2.0.0";

enum class Kind {
  sensor = BECKON_KIND_SENSOR,
  recognizer = BECKON_KIND_RECOGNIZER,
  fusion = BECKON_KIND_FUSION,
  backend = BECKON_KIND_BACKEND,
  output = BECKON_KIND_OUTPUT
};

enum class Qos { command = BECKON_QOS_COMMAND, sensor = BECKON_QOS_SENSOR, state = BECKON_QOS_STATE };

// A lifecycle hook that throws this refuses the transition; the instance keeps its state.
class Refused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One entry of a plugin's parameter schema.
struct Param {
  std::string name;
  beckon_param_type type = BECKON_PARAM_STRING;
  std::optional<Json> default_value;
  double min = std::nan("");
  double max = std::nan("");
  std::vector<std::string> allowed;
  std::string unit_name;
  bool is_required = false;
  std::string description;
  std::optional<Json> example;

  static Param boolean(std::string name, bool def, std::string desc) {
    return make(std::move(name), BECKON_PARAM_BOOL, Json(def), std::move(desc));
  }
  static Param integer(std::string name, std::int64_t def, std::string desc) {
    return make(std::move(name), BECKON_PARAM_INT, Json(static_cast<long long>(def)), std::move(desc));
  }
  static Param real(std::string name, double def, std::string desc) {
    return make(std::move(name), BECKON_PARAM_DOUBLE, Json(def), std::move(desc));
  }
  static Param string(std::string name, std::string def, std::string desc) {
    return make(std::move(name), BECKON_PARAM_STRING, Json(std::move(def)), std::move(desc));
  }
  static Param path(std::string name, std::string def, std::string desc) {
    return make(std::move(name), BECKON_PARAM_PATH, Json(std::move(def)), std::move(desc));
  }
  static Param list(std::string name, Json def, std::string desc) {
    return make(std::move(name), BECKON_PARAM_LIST, std::move(def), std::move(desc));
  }
  static Param map(std::string name, Json def, std::string desc) {
    return make(std::move(name), BECKON_PARAM_MAP, std::move(def), std::move(desc));
  }

  Param& range(double lo, double hi) {
    min = lo;
    max = hi;
    return *this;
  }
  Param& unit(std::string u) {
    unit_name = std::move(u);
    return *this;
  }
  Param& one_of(std::vector<std::string> values) {
    allowed = std::move(values);
    return *this;
  }
  // No default: the config must give a value. example is a valid one, for `beckon check`.
  Param& required(Json example_value) {
    is_required = true;
    default_value.reset();
    example = std::move(example_value);
    return *this;
  }

 private:
  static Param make(std::string name, beckon_param_type type, Json def, std::string desc) {
    Param p;
    p.name = std::move(name);
    p.type = type;
    p.default_value = std::move(def);
    p.description = std::move(desc);
    return p;
  }
};

// One topic a plugin reads or writes, under a port name that configs remap.
struct Port {
  std::string port;
  std::string type_name;
  beckon_direction direction;
  Qos qos;
  std::string default_topic;
  std::string description;
  bool non_finite_allowed = false;

  // A reading port whose samples may carry NaN or infinities on purpose ("unknown"): they reach
  // the callback instead of being dropped.
  Port& allow_non_finite() {
    non_finite_allowed = true;
    return *this;
  }
};

template <class T>
Port reads(std::string port, std::string default_topic, Qos qos, std::string description = {}) {
  return {std::move(port), std::string(MsgTraits<T>::name), BECKON_READS, qos,
          std::move(default_topic), std::move(description)};
}
template <class T>
Port writes(std::string port, std::string default_topic, Qos qos, std::string description = {}) {
  return {std::move(port), std::string(MsgTraits<T>::name), BECKON_WRITES, qos,
          std::move(default_topic), std::move(description)};
}

// Everything `beckon inspect` shows about a plugin type.
struct TypeInfo {
  std::string name;
  Kind kind;
  std::string version;
  std::string description;
  std::string license;
  std::vector<Param> params;
  std::vector<Port> topics;
};

// A typed DDS writer made by Plugin::publisher(). A cheap handle; the plugin owns the writer.
template <class T>
class Publisher {
 public:
  Publisher() = default;
  explicit Publisher(dds_entity_t writer) : writer_(writer) {}
  bool valid() const { return writer_ > 0; }
  // Returns false when DDS refused the sample (the writer was released, ...).
  bool publish(const T& sample) const { return valid() && dds_write(writer_, &sample) >= 0; }
  dds_entity_t entity() const { return writer_; }

 private:
  dds_entity_t writer_ = 0;
};

// Text from the bus made safe for one log line: control characters become '?', and anything past
// max_chars is cut with "...", whatever a sender put in it.
inline std::string printable(std::string_view text, std::size_t max_chars = 200) {
  std::string out;
  for (const char c : text.substr(0, max_chars)) {
    const auto u = static_cast<unsigned char>(c);
    out += (u < 0x20 || u == 0x7f) ? '?' : c;
  }
  if (text.size() > max_chars) out += "...";
  return out;
}

// What one port's reader knows about the writers feeding it (DDS LIVELINESS_CHANGED status).
struct Liveliness {
  std::int32_t alive = 0;             // writers asserting their liveliness now
  std::int32_t not_alive = 0;         // writers still known whose lease ran out
  std::int32_t alive_change = 0;      // since the previous report
  std::int32_t not_alive_change = 0;
  // A writer stopped asserting liveliness within its lease (its process was killed, frozen or cut off).
  bool lapsed() const { return not_alive_change > 0; }
  // A writer that was alive is gone: deleted (its process ended), or its participant's lease ran out.
  bool left() const { return alive_change < 0 && not_alive_change <= 0; }
};

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
// A duration given in seconds (a parameter, say) as the nanoseconds timers take.
inline nanoseconds to_nanoseconds(double seconds) { return nanoseconds(static_cast<std::int64_t>(seconds * 1e9)); }

class Plugin;
namespace detail {
class LibraryRegistry;
}

// A timer of Plugin::every() or Plugin::after(): it stops when its handle goes, is assigned
// another, or on cancel(). Move-only. A one-shot timer's handle is simply no longer pending
// once the timer has fired; a handle may be cancelled or replaced inside its own callback.
class [[nodiscard]] Timer {
 public:
  Timer() = default;
  ~Timer() { cancel(); }
  Timer(Timer&& other) noexcept : owner_(std::exchange(other.owner_, nullptr)), id_(std::exchange(other.id_, 0)) {}
  Timer& operator=(Timer&& other) noexcept {
    if (this != &other) {
      cancel();
      owner_ = std::exchange(other.owner_, nullptr);
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }
  Timer(const Timer&) = delete;
  Timer& operator=(const Timer&) = delete;

  inline void cancel();
  // It will still fire: periodic until cancelled, one-shot until it has.
  inline bool pending() const;

 private:
  friend class Plugin;
  Timer(Plugin* owner, std::uint64_t id) : owner_(owner), id_(id) {}
  Plugin* owner_ = nullptr;
  std::uint64_t id_ = 0;
};

class Plugin {
 public:
  explicit Plugin(const beckon_host_api& host) : host_(host) {}
  virtual ~Plugin() { release_entities(); }
  Plugin(const Plugin&) = delete;
  Plugin& operator=(const Plugin&) = delete;

  // Lifecycle hooks (ROS 2 managed-node semantics).
  virtual void on_configure() {}
  virtual void on_activate() {}
  virtual void on_deactivate() {}
  virtual void on_cleanup() {}
  virtual void on_shutdown() {}
  // Error processing: return true to recover to unconfigured, false to finalize.
  virtual bool on_error() { return true; }

  // Called by the SDK's C trampoline; not for plugin code.
  int run_transition(beckon_transition t) {
    switch (t) {
      case BECKON_TRANSITION_CONFIGURE: on_configure(); return BECKON_OK;
      case BECKON_TRANSITION_ACTIVATE: on_activate(); return BECKON_OK;
      case BECKON_TRANSITION_DEACTIVATE: on_deactivate(); return BECKON_OK;
      case BECKON_TRANSITION_CLEANUP:
        on_cleanup();
        release_entities();
        return BECKON_OK;
      case BECKON_TRANSITION_SHUTDOWN:
        on_shutdown();
        release_entities();
        return BECKON_OK;
      case BECKON_TRANSITION_ERROR: {
        const bool recovered = on_error();
        release_entities();
        return recovered ? BECKON_OK : BECKON_FAILURE;
      }
    }
    return BECKON_ERROR;
  }

 protected:
  const std::string& name() const { return name_; }

  // --- parameters (validated by the host against the schema before create) -------------
  Json param_json(std::string_view param_name) const {
    const char* text = host_.param(host_.ctx, std::string(param_name).c_str());
    if (!text) throw std::logic_error("parameter '" + std::string(param_name) + "' is not declared");
    return json::parse(text);
  }
  template <class T>
  T param(std::string_view param_name) const {
    const Json v = param_json(param_name);
    if constexpr (std::is_same_v<T, bool>) return json::to_bool(v);
    else if constexpr (std::is_integral_v<T>) return static_cast<T>(json::to_int(v));
    else if constexpr (std::is_floating_point_v<T>) return static_cast<T>(json::to_double(v));
    else if constexpr (std::is_same_v<T, std::string>) return json::to_string(v);
    else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      std::vector<std::string> out;
      for (const Json& item : json::to_array(v)) out.push_back(json::to_string(item));
      return out;
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      std::vector<double> out;
      for (const Json& item : json::to_array(v)) out.push_back(json::to_double(item));
      return out;
    } else {
      static_assert(std::is_same_v<T, Json>, "param<T>: use bool, integers, double, string, "
                                             "vector<string>, vector<double> or Json");
      return v;
    }
  }

  // --- topics ----------------------------------------------------------------------------
  template <class T>
  Publisher<T> publisher(std::string_view port) {
    const dds_entity_t topic = make_topic<T>(port);
    const dds_entity_t writer = dds_create_writer(host_.participant, topic, port_qos(port), nullptr);
    if (writer < 0) throw std::runtime_error("cannot create writer for port '" + std::string(port) + "'");
    writers_.push_back(writer);
    return Publisher<T>(writer);
  }

  // fn(const T&) runs for every valid sample while the instance is active. A sample with a NaN or
  // infinite number is dropped and counted before fn sees it, unless the port allows them.
  template <class T, class F>
  void subscribe(std::string_view port, F&& fn) {
    const dds_entity_t topic = make_topic<T>(port);
    const dds_entity_t reader = dds_create_reader(host_.participant, topic, port_qos(port), nullptr);
    if (reader < 0) throw std::runtime_error("cannot create reader for port '" + std::string(port) + "'");
    auto sub = std::make_unique<Subscription<T>>();
    sub->reader = reader;
    sub->port = std::string(port);
    sub->check_finite = !declared_port(port).non_finite_allowed;
    sub->host = &host_;
    sub->fn = std::forward<F>(fn);
    host_.add_reader(host_.ctx, reader, &Subscription<T>::on_readable, sub.get());
    subscriptions_.push_back(std::move(sub));
  }

  // fn(const Liveliness&) runs on the executor whenever the liveliness of a writer on a port this
  // instance has subscribed to changes: a writer appears, its lease lapses, or it leaves. A writer
  // without a lease (the DDS default) lapses only when its participant's lease (Cyclone: 10 s)
  // runs out; a config's `qos: {topic: {liveliness_ms: N}}` gives a deployment's writers on the
  // topic an N ms AUTOMATIC lease. Call after subscribe(), in on_configure.
  template <class F>
  void watch_liveliness(std::string_view port, F&& fn) {
    const auto it = std::find_if(subscriptions_.begin(), subscriptions_.end(),
                                 [&](const auto& sub) { return sub->port == port; });
    if (it == subscriptions_.end())
      throw std::logic_error("watch_liveliness: subscribe to port '" + std::string(port) + "' first");
    auto watch = std::make_unique<LivelinessWatch>();
    watch->owner = this;
    watch->reader = (*it)->reader;
    watch->fn = std::forward<F>(fn);
    // Changes from before the watch (writers matched while the reader was made) would otherwise
    // be added to the first report's: reading the status resets them.
    dds_liveliness_changed_status_t before{};
    dds_get_liveliness_changed_status(watch->reader, &before);
    // The reader may carry the host's listener (inline dispatch): keep it, add ours.
    dds_listener_t* listener = dds_create_listener(nullptr);
    dds_get_listener(watch->reader, listener);
    dds_lset_liveliness_changed_arg(listener, &LivelinessWatch::on_changed, watch.get(), true);
    const dds_return_t rc = dds_set_listener(watch->reader, listener);
    dds_delete_listener(listener);
    if (rc < 0) throw std::runtime_error("cannot watch liveliness on port '" + std::string(port) + "'");
    watches_.push_back(std::move(watch));
  }

  // A writer whose topic and type are known only at run time (replaying a recording of any
  // topics), with the QoS the host gives a port of qos_class on that topic (its defaults and the
  // config's overrides), optionally latched. Prefer publisher<T>(): a port that info() declares
  // can be remapped in configs and is checked by `beckon check`.
  dds_entity_t dynamic_writer(const TypeSupport& type, const std::string& topic_name, Qos qos_class,
                              bool latched = false) {
    const dds_entity_t topic = dds_create_topic(host_.participant, type.descriptor, topic_name.c_str(), nullptr, nullptr);
    if (topic < 0)
      throw std::runtime_error("cannot create topic '" + topic_name + "' of type " + std::string(type.name) + ": " +
                               dds_strretcode(topic));
    topics_.push_back(topic);
    const auto* qos = static_cast<const dds_qos_t*>(
        host_.qos_for_topic(host_.ctx, topic_name.c_str(), static_cast<int>(qos_class), latched ? 1 : 0));
    const dds_entity_t writer = dds_create_writer(host_.participant, topic, qos, nullptr);
    if (writer < 0) throw std::runtime_error("cannot create a writer for topic '" + topic_name + "'");
    writers_.push_back(writer);
    return writer;
  }

  // --- time --------------------------------------------------------------------------------
  std::int64_t now_ns() const { return host_.now_ns(host_.ctx); }
  double now_s() const { return static_cast<double>(now_ns()) * 1e-9; }

  // fn every period (first after one period), or once after delay, on this instance's executor,
  // under the host clock; while the returned handle lives (and at most until cleanup).
  Timer every(nanoseconds period, std::function<void()> fn) { return Timer(this, add_timer(period, false, std::move(fn))); }
  Timer after(nanoseconds delay, std::function<void()> fn) { return Timer(this, add_timer(delay, true, std::move(fn))); }

  // Run fn on this instance's executor; safe from any thread (e.g. a blocking stdin reader).
  void post(std::function<void()> fn) {
    {
      std::lock_guard lock(posted_mutex_);
      posted_.push_back(std::move(fn));
    }
    host_.post(host_.ctx, &Plugin::drain_posted, this);
  }

  // This instance has no more input (end of a file); the deployment may wind down.
  void input_finished() { host_.input_finished(host_.ctx); }
  void reject(std::string_view port, std::string_view why) {
    host_.reject_sample(host_.ctx, std::string(port).c_str(), std::string(why).c_str());
  }

  // --- logging -----------------------------------------------------------------------------
  template <class... A>
  void log_debug(const A&... a) const { log(BECKON_LOG_DEBUG, a...); }
  template <class... A>
  void log_info(const A&... a) const { log(BECKON_LOG_INFO, a...); }
  template <class... A>
  void log_warn(const A&... a) const { log(BECKON_LOG_WARN, a...); }
  template <class... A>
  void log_error(const A&... a) const { log(BECKON_LOG_ERROR, a...); }

 private:
  struct SubscriptionBase {
    virtual ~SubscriptionBase() = default;
    dds_entity_t reader = 0;
    std::string port;
  };

  // A liveliness listener: runs on a DDS thread, so it only posts the change to the executor,
  // where the watch is looked up again (it may have been released meanwhile).
  struct LivelinessWatch {
    Plugin* owner = nullptr;
    dds_entity_t reader = 0;
    std::function<void(const Liveliness&)> fn;

    static void on_changed(dds_entity_t reader, const dds_liveliness_changed_status_t status, void* arg) {
      Plugin* owner = static_cast<LivelinessWatch*>(arg)->owner;
      const Liveliness change{static_cast<std::int32_t>(status.alive_count),
                              static_cast<std::int32_t>(status.not_alive_count), status.alive_count_change,
                              status.not_alive_count_change};
      owner->post([owner, reader, change] {
        for (const auto& w : owner->watches_)
          if (w->reader == reader) w->fn(change);
      });
    }
  };

  template <class T>
  struct Subscription : SubscriptionBase {
    bool check_finite = false;
    const beckon_host_api* host = nullptr;
    std::function<void(const T&)> fn;

    static int on_readable(void* user, char* err, std::size_t errlen) {
      auto* self = static_cast<Subscription*>(user);
      constexpr std::size_t kBatch = 16;
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      int handled = 0;
      while (true) {
        const dds_return_t n = dds_take(self->reader, samples, infos, kBatch, kBatch);
        if (n <= 0) break;
        std::string failure;
        for (dds_return_t i = 0; i < n; ++i) {
          if (!infos[i].valid_data || !failure.empty()) continue;
          const T& sample = *static_cast<const T*>(samples[i]);
          if (self->check_finite && !type_support<T>().all_finite(&sample)) {
            self->host->reject_sample(self->host->ctx, self->port.c_str(), "non-finite number");
            continue;
          }
          try {
            self->fn(sample);
            ++handled;
          } catch (const std::exception& e) {
            failure = e.what();
          } catch (...) {
            failure = "unknown exception";
          }
        }
        dds_return_loan(self->reader, samples, n);
        if (!failure.empty()) {
          std::snprintf(err, errlen, "callback on port '%s' threw: %s", self->port.c_str(),
                        failure.c_str());
          return -1;
        }
        if (n < static_cast<dds_return_t>(kBatch)) break;
      }
      return handled;
    }
  };

  using TimerId = std::uint64_t;
  friend class beckon::Timer;

  struct TimerEntry {
    Plugin* owner = nullptr;
    TimerId id = 0;
    bool one_shot = false;
    std::function<void()> fn;

    static int fire(void* user, char* err, std::size_t errlen) {
      auto* timer = static_cast<TimerEntry*>(user);
      Plugin& owner = *timer->owner;
      const TimerId id = timer->id;
      if (timer->one_shot) {
        // The host forgets a one-shot timer once it fires; so does the plugin, after the call.
        std::unique_ptr<TimerEntry> done = std::move(owner.timers_.at(id));
        owner.timers_.erase(id);
        return guarded([&] { done->fn(); }, "timer", err, errlen);
      }
      // A periodic timer may be cancelled from its own callback: erase it only afterwards.
      owner.firing_ = id;
      const int rc = guarded([&] { timer->fn(); }, "timer", err, errlen);
      owner.firing_ = 0;
      if (owner.cancelled_while_firing_) {
        owner.cancelled_while_firing_ = false;
        owner.timers_.erase(id);
      }
      return rc;
    }
  };

  template <class F>
  static int guarded(F&& f, const char* what, char* err, std::size_t errlen) {
    try {
      f();
      return BECKON_OK;
    } catch (const std::exception& e) {
      std::snprintf(err, errlen, "%s threw: %s", what, e.what());
    } catch (...) {
      std::snprintf(err, errlen, "%s threw an unknown exception", what);
    }
    return -1;
  }

  template <class T>
  static const TypeSupport& type_support() {
    static const TypeSupport* support = find_type(MsgTraits<T>::name);
    return *support;
  }

  template <class T>
  dds_entity_t make_topic(std::string_view port) {
    check_port(port, MsgTraits<T>::name);
    const char* topic_name = host_.topic_name(host_.ctx, std::string(port).c_str());
    const dds_entity_t topic =
        dds_create_topic(host_.participant, MsgTraits<T>::descriptor(), topic_name, nullptr, nullptr);
    if (topic < 0)
      throw std::runtime_error("cannot create topic '" + std::string(topic_name) + "': " +
                               dds_strretcode(topic));
    topics_.push_back(topic);
    return topic;
  }

  // The port as info() declares it; a port used with another type than it declares is a
  // programming error, caught at configure.
  const Port& declared_port(std::string_view port) const {
    if (declared_)
      for (const Port& p : declared_->topics)
        if (p.port == port) return p;
    throw std::logic_error("port '" + std::string(port) + "' is not declared in info()");
  }
  void check_port(std::string_view port, std::string_view type_name) const {
    const Port& p = declared_port(port);
    if (p.type_name != type_name)
      throw std::logic_error("port '" + std::string(port) + "' is declared in info() with type " + p.type_name +
                             ", not " + std::string(type_name));
  }

  const dds_qos_t* port_qos(std::string_view port) const {
    return static_cast<const dds_qos_t*>(host_.topic_qos(host_.ctx, std::string(port).c_str()));
  }

  TimerId add_timer(nanoseconds period, bool one_shot, std::function<void()> fn) {
    auto timer = std::make_unique<TimerEntry>();
    timer->owner = this;
    timer->one_shot = one_shot;
    timer->fn = std::move(fn);
    const TimerId id = host_.add_timer(host_.ctx, period.count(), one_shot ? 1 : 0, &TimerEntry::fire, timer.get());
    timer->id = id;
    timers_[id] = std::move(timer);
    return id;
  }

  static int drain_posted(void* user, char* err, std::size_t errlen) {
    auto* self = static_cast<Plugin*>(user);
    std::deque<std::function<void()>> tasks;
    {
      std::lock_guard lock(self->posted_mutex_);
      tasks.swap(self->posted_);
    }
    for (auto& task : tasks)
      if (guarded(task, "posted task", err, errlen) != BECKON_OK) return -1;
    return BECKON_OK;
  }

  void release_entities() {
    for (auto& [id, timer] : timers_) host_.cancel_timer(host_.ctx, id);
    timers_.clear();
    // Removing the listener waits out a call in progress, so none runs on a freed watch.
    for (const auto& w : watches_) dds_set_listener(w->reader, nullptr);
    watches_.clear();
    for (auto& sub : subscriptions_) {
      host_.remove_reader(host_.ctx, sub->reader);
      dds_delete(sub->reader);
    }
    subscriptions_.clear();
    for (const dds_entity_t w : writers_) dds_delete(w);
    writers_.clear();
    for (const dds_entity_t t : topics_) dds_delete(t);
    topics_.clear();
  }

  template <class... A>
  void log(beckon_log_level level, const A&... a) const {
    std::ostringstream s;
    (s << ... << a);
    host_.log(host_.ctx, level, s.str().c_str());
  }

  friend class detail::LibraryRegistry;  // sets declared_

  const beckon_host_api& host_;
  const TypeInfo* declared_ = nullptr;  // the type's info(), from its library's registry
  const std::string name_{host_.instance_name};
  std::vector<dds_entity_t> topics_;
  std::vector<dds_entity_t> writers_;
  std::vector<std::unique_ptr<SubscriptionBase>> subscriptions_;
  std::vector<std::unique_ptr<LivelinessWatch>> watches_;
  void cancel_timer(TimerId id) {
    if (!timers_.count(id)) return;
    host_.cancel_timer(host_.ctx, id);
    if (id == firing_)
      cancelled_while_firing_ = true;  // its function is running; TimerEntry::fire erases it after
    else
      timers_.erase(id);
  }

  std::map<TimerId, std::unique_ptr<TimerEntry>> timers_;
  TimerId firing_ = 0;  // the periodic timer whose callback is running, if any
  bool cancelled_while_firing_ = false;
  std::mutex posted_mutex_;
  std::deque<std::function<void()>> posted_;
};

inline void Timer::cancel() {
  if (owner_) owner_->cancel_timer(id_);
  owner_ = nullptr;
  id_ = 0;
}
inline bool Timer::pending() const { return owner_ && owner_->timers_.count(id_) > 0; }

namespace detail {

// The plugin types of one library, turned into the C descriptors the host reads.
class LibraryRegistry {
 public:
  template <class P>
  void add() {
    Entry& e = entries_.emplace_back();
    e.info = P::info();
    for (const Param& p : e.info.params) {
      e.texts.push_back(p.default_value ? json::dump(*p.default_value) : std::string());
      e.texts.push_back(p.example ? json::dump(*p.example) : std::string());
    }
    for (const Param& p : e.info.params) {
      auto& allowed = e.allowed.emplace_back();
      for (const std::string& a : p.allowed) allowed.push_back(a.c_str());
      allowed.push_back(nullptr);
    }
    for (std::size_t i = 0; i < e.info.params.size(); ++i) {
      const Param& p = e.info.params[i];
      e.params.push_back(beckon_param_desc{
          p.name.c_str(), p.type, p.default_value ? e.texts[2 * i].c_str() : nullptr, p.min, p.max,
          p.allowed.empty() ? nullptr : e.allowed[i].data(), p.unit_name.c_str(), p.is_required ? 1 : 0,
          p.description.c_str(), p.example ? e.texts[2 * i + 1].c_str() : nullptr});
    }
    for (const Port& t : e.info.topics)
      e.topics.push_back(beckon_topic_desc{t.port.c_str(), t.type_name.c_str(), t.direction,
                                           static_cast<beckon_qos_class>(t.qos),
                                           t.default_topic.c_str(), t.description.c_str()});
    types_.push_back(beckon_type_desc{
        e.info.name.c_str(), static_cast<beckon_kind>(e.info.kind), e.info.version.c_str(),
        e.info.description.c_str(), e.info.license.c_str(), e.params.data(),
        static_cast<std::uint32_t>(e.params.size()), e.topics.data(),
        static_cast<std::uint32_t>(e.topics.size()), &create<P>, &destroy, &transition});
    descriptor_.n_types = static_cast<std::uint32_t>(types_.size());
    descriptor_.types = types_.data();
  }

  const beckon_library_desc* descriptor() const { return &descriptor_; }

 private:
  struct Entry {
    TypeInfo info;
    std::vector<std::string> texts;
    std::vector<std::vector<const char*>> allowed;
    std::vector<beckon_param_desc> params;
    std::vector<beckon_topic_desc> topics;
  };

  template <class P>
  static const TypeInfo& info_of() {
    static const TypeInfo info = P::info();
    return info;
  }

  template <class P>
  static void* create(const beckon_host_api* host, char* err, std::size_t errlen) {
    try {
      auto plugin = std::make_unique<P>(*host);
      static_cast<Plugin&>(*plugin).declared_ = &info_of<P>();
      return plugin.release();  // ownership passes to the host until destroy()
    } catch (const std::exception& e) {
      std::snprintf(err, errlen, "constructor threw: %s", e.what());
    } catch (...) {
      std::snprintf(err, errlen, "constructor threw an unknown exception");
    }
    return nullptr;
  }
  static void destroy(void* instance) { std::unique_ptr<Plugin> owned(static_cast<Plugin*>(instance)); }
  static int transition(void* instance, beckon_transition t, char* err, std::size_t errlen) {
    try {
      return static_cast<Plugin*>(instance)->run_transition(t);
    } catch (const Refused& e) {
      std::snprintf(err, errlen, "%s", e.what());
      return BECKON_FAILURE;
    } catch (const std::exception& e) {
      std::snprintf(err, errlen, "%s", e.what());
    } catch (...) {
      std::snprintf(err, errlen, "unknown exception");
    }
    return BECKON_ERROR;
  }

  std::deque<Entry> entries_;  // deque: stable addresses for the C pointers above
  std::vector<beckon_type_desc> types_;
  beckon_library_desc descriptor_{BECKON_ABI_MAGIC, sizeof(beckon_library_desc), BECKON_ABI_MAJOR,
                                  BECKON_ABI_MINOR, 0, nullptr, kSdkVersion, {}};
};

// One registry per plugin library (plugins are built with hidden visibility).
inline LibraryRegistry& library() {
  static LibraryRegistry registry;
  return registry;
}

template <class P>
struct Registrar {
  Registrar() { library().add<P>(); }
};

}  // namespace detail
}  // namespace beckon

#define BECKON_CONCAT_INNER(a, b) a##b
#define BECKON_CONCAT(a, b) BECKON_CONCAT_INNER(a, b)

// The library's entry point. An inline function, so every source file of a plugin may define it
// (the linker keeps one copy per library), and `used`, so it is emitted although nothing in the
// library calls it.
extern "C" BECKON_EXPORT inline __attribute__((used)) const beckon_library_desc* beckon_plugin_library(void) {
  return ::beckon::detail::library().descriptor();
}

// Register a plugin class (derived from beckon::Plugin, with a static info()). Several classes in
// one library may each be registered, in one source file or in several.
#define BECKON_PLUGIN(CLASS) \
  static const ::beckon::detail::Registrar<CLASS> BECKON_CONCAT(beckon_registrar_, __LINE__);
