#include "beckon/host/runtime.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <future>
#include <iomanip>
#include <iostream>
#include <set>
#include <sstream>

#include "beckon/msgs.hpp"
#include "beckon/recording/recording.hpp"

namespace beckon::host {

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
  static const void* api_qos_for_topic(void* ctx, const char* topic, int qos_class, int latched);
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
  std::map<std::string, QosPtr> qos_of_topic_;  // dynamic writers' (api_qos_for_topic), by topic, class, latched
  std::mutex qos_of_topic_mutex_;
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

namespace {

std::atomic<bool> g_signal{false};
extern "C" void on_signal(int) { g_signal = true; }

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

const char* level_name(beckon_log_level level) {
  switch (level) {
    case BECKON_LOG_DEBUG: return "DEBUG";
    case BECKON_LOG_INFO: return "INFO ";
    case BECKON_LOG_WARN: return "WARN ";
    case BECKON_LOG_ERROR: return "ERROR";
  }
  return "?";
}

// Under the replay clock the deployment must hear nobody else, or another process on the same
// domain would change its traffic: loopback only, and a discovery tag (Cyclone's Discovery/Tag,
// which remote participants must match) unique to this process.
std::string isolated_domain_xml() {
  return "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>none</ParticipantIndex><Tag>beckon-replay-" +
         std::to_string(getpid()) + "</Tag></Discovery>";
}

// One isolated domain per id and process, shared by the runtimes that use it (deleting a domain
// deletes every participant in it).
std::shared_ptr<Entity> acquire_isolated_domain(int id) {
  static std::mutex mutex;
  static std::map<int, std::weak_ptr<Entity>> domains;
  std::lock_guard lock(mutex);
  if (auto existing = domains[id].lock()) return existing;
  const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(id), isolated_domain_xml().c_str());
  if (d < 0) return nullptr;  // the domain already exists in this process with its own settings
  auto domain = std::make_shared<Entity>(d);
  domains[id] = domain;
  return domain;
}

constexpr double kCommandLifespanS = 1.0;  // stale commands are dropped, never executed late
constexpr std::int64_t kHeartbeatNs = 1'000'000'000;

}  // namespace

QosPtr make_qos(beckon_qos_class qos_class, const QosOverride* o, beckon_direction direction) {
  QosPtr q(dds_create_qos());
  bool reliable = qos_class != BECKON_QOS_SENSOR;
  bool transient_local = qos_class == BECKON_QOS_STATE;
  int depth = qos_class == BECKON_QOS_COMMAND ? 10 : qos_class == BECKON_QOS_SENSOR ? 5 : 1;
  double lifespan_s = qos_class == BECKON_QOS_COMMAND ? kCommandLifespanS : 0.0;
  if (o) {
    if (o->reliable) reliable = *o->reliable;
    if (o->transient_local) transient_local = *o->transient_local;
    if (o->depth) depth = *o->depth;
    if (o->lifespan_ms) lifespan_s = *o->lifespan_ms / 1000.0;
  }
  if (reliable)
    dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  else
    dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q.get(), transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, depth);
  if (lifespan_s > 0) dds_qset_lifespan(q.get(), static_cast<dds_duration_t>(lifespan_s * 1e9));
  // Offered by writers only: a reader requesting a finite lease would refuse every writer without
  // one (a `beckon pub`, a ROS node). Readers see a writer's lapsed lease as LIVELINESS_CHANGED
  // whatever they request.
  if (o && o->liveliness_ms && *o->liveliness_ms > 0 && direction == BECKON_WRITES)
    dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, static_cast<dds_duration_t>(*o->liveliness_ms * 1e6));
  return q;
}

// ---------------------------------------------------------------------------------------------
Clock::Clock(ClockMode mode) : mode_(mode), start_mono_(steady_ns()) {}

std::int64_t Clock::now_ns() const {
  if (mode_ == ClockMode::replay) return replay_ns_.load();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::int64_t Clock::monotonic_ns() const {
  return mode_ == ClockMode::replay ? replay_ns_.load() : steady_ns();
}

void Clock::advance_to(std::int64_t t) {
  if (t > replay_ns_.load()) replay_ns_ = t;
}

double Clock::elapsed_s() const {
  return mode_ == ClockMode::replay ? replay_ns_.load() * 1e-9 : (steady_ns() - start_mono_) * 1e-9;
}

// ---------------------------------------------------------------------------------------------
// The instances whose callback lock this thread holds: a write inside a callback may deliver to
// another instance's reader synchronously, on this thread, and inline dispatch must not try to
// take a lock this thread already has.
class CallbackScope {
 public:
  explicit CallbackScope(const Instance* instance) { held().push_back(instance); }
  ~CallbackScope() { held().pop_back(); }
  CallbackScope(const CallbackScope&) = delete;
  CallbackScope& operator=(const CallbackScope&) = delete;
  static bool inside(const Instance* instance) {
    const auto& h = held();
    return std::find(h.begin(), h.end(), instance) != h.end();
  }

 private:
  static std::vector<const Instance*>& held() {
    thread_local std::vector<const Instance*> instances;
    return instances;
  }
};

Instance::Instance(const ResolvedInstance& config, Runtime& runtime) : config_(config), runtime_(runtime) {
  for (const auto& [key, value] : config_.params) param_text_[key] = json::dump(value);
  for (const ResolvedPort& p : config_.ports) {
    topic_of_port_[p.port] = p.topic;
    qos_of_port_[p.port] = make_qos(p.qos_class, runtime_.qos_override(p.topic), p.direction);
  }
  api_.size = sizeof(beckon_host_api);
  api_.ctx = this;
  api_.participant = runtime_.participant();
  api_.instance_name = config_.name.c_str();
  api_.param = &api_param;
  api_.topic_name = &api_topic_name;
  api_.topic_qos = &api_topic_qos;
  api_.topic_class = &api_topic_class;
  api_.now_ns = &api_now_ns;
  api_.log = &api_log;
  api_.add_timer = &api_add_timer;
  api_.cancel_timer = &api_cancel_timer;
  api_.add_reader = &api_add_reader;
  api_.remove_reader = &api_remove_reader;
  api_.post = &api_post;
  api_.reject_sample = &api_reject_sample;
  api_.input_finished = &api_input_finished;
  api_.qos_for_topic = &api_qos_for_topic;
  waitset_ = Entity(dds_create_waitset(runtime_.participant()));
  guard_ = Entity(dds_create_guardcondition(runtime_.participant()));
  dds_waitset_attach(waitset_.get(), guard_.get(), 0);
}

Instance::~Instance() {
  stop_thread();
  destroy_object();
}

InstanceStatus Instance::status() const {
  std::lock_guard lock(task_mutex_);
  return InstanceStatus{config_.name, config_.plugin, state_.load(), last_error_, rejected_.load()};
}

bool Instance::create_object() {
  char err[512] = "";
  try {
    object_ = config_.type.desc->create(&api_, err, sizeof err);
  } catch (...) {  // a plugin not built with the SDK may still throw through the C boundary
    std::snprintf(err, sizeof err, "create threw an exception");
    object_ = nullptr;
  }
  if (!object_) {
    {
      std::lock_guard lock(task_mutex_);
      last_error_ = std::string("could not create: ") + (*err ? err : "no reason given");
    }
    runtime_.log(config_.name, BECKON_LOG_ERROR, "could not create: " + std::string(*err ? err : "no reason given"));
    return false;
  }
  return true;
}

void Instance::destroy_object() {
  if (!object_) return;
  std::lock_guard lock(callback_mutex_);
  for (Reader& r : readers_) {
    if (r.removed) continue;
    if (config_.inline_dispatch) dds_set_listener(r.reader, nullptr);
    dds_delete(r.condition);
  }
  readers_.clear();
  timers_.clear();
  try {
    config_.type.desc->destroy(object_);
  } catch (...) {
    runtime_.log(config_.name, BECKON_LOG_ERROR, "destroy threw an exception");
  }
  object_ = nullptr;
}

void Instance::set_state(State s) {
  const State old = state_.exchange(s);
  if (old == State::active && s != State::active) attach_readers(false);
  if (s == State::active && old != State::active) attach_readers(true);
  runtime_.report_health(*this);
}

// The executor waits on each reader's DATA_AVAILABLE status (api_add_reader sets the mask), not
// on its readcondition: on Cyclone 0.10.2, with the CPUs busy, a waitset woken through a
// readcondition took ~10 us longer per delivered sample (17 vs 6.6 us one-way between two threads;
// the same ~17 us either way on an idle machine). See docs/results.md.
void Instance::attach_readers(bool attach) {
  for (const Reader& r : readers_) {
    if (r.removed) continue;
    if (attach)
      dds_waitset_attach(waitset_.get(), r.reader, static_cast<dds_attach_t>(r.reader));
    else
      dds_waitset_detach(waitset_.get(), r.reader);
  }
}

Outcome Instance::transition(Transition t) {
  Outcome result = Outcome::failure;
  run_on_executor([&] { result = transition_here(t); });
  return result;
}

Outcome Instance::transition_here(Transition t) {
  const State from = state_;
  if (!allowed(from, t)) {
    runtime_.log(config_.name, BECKON_LOG_WARN,
                 "transition " + std::string(to_string(t)) + " not allowed from " + std::string(to_string(from)));
    return Outcome::failure;
  }
  if (t == Transition::configure && !object_ && !create_object()) {
    set_state(State::unconfigured);
    return Outcome::error;
  }
  if (!object_) {  // e.g. shutdown of an instance that never got created
    set_state(after(from, t, Outcome::success));
    return Outcome::success;
  }
  char err[1024] = "";
  int rc = BECKON_ERROR;
  try {
    rc = config_.type.desc->transition(object_, to_abi(t), err, sizeof err);
  } catch (...) {
    std::snprintf(err, sizeof err, "exception escaped the plugin's transition function");
  }
  const Outcome outcome = rc == BECKON_OK ? Outcome::success : rc == BECKON_FAILURE ? Outcome::failure : Outcome::error;
  if (outcome == Outcome::failure && *err)
    runtime_.log(config_.name, BECKON_LOG_WARN, std::string(to_string(t)) + " refused: " + err);
  if (outcome == Outcome::error) {
    fail(std::string(to_string(t)) + " failed: " + (*err ? err : "no reason given"));
    return Outcome::error;
  }
  if (t == Transition::configure && outcome == Outcome::success) {
    std::lock_guard lock(task_mutex_);
    last_error_.clear();  // configured afresh: healthy again (Health.error is empty when healthy)
  }
  set_state(after(from, t, outcome));
  return outcome;
}

void Instance::fail(const std::string& message) {
  {
    std::lock_guard lock(task_mutex_);
    last_error_ = message;
  }
  runtime_.log(config_.name, BECKON_LOG_ERROR, message + " -> error processing");
  attach_readers(false);
  state_ = State::unconfigured;  // temporarily; final state set below
  char err[512] = "";
  int rc = BECKON_ERROR;
  if (object_) {
    try {
      rc = config_.type.desc->transition(object_, BECKON_TRANSITION_ERROR, err, sizeof err);
    } catch (...) {
      rc = BECKON_ERROR;
    }
  }
  const State s = after_error_processing(rc == BECKON_OK ? Outcome::success : Outcome::failure);
  if (s == State::finalized) runtime_.log(config_.name, BECKON_LOG_ERROR, "error processing failed; instance finalized");
  readers_.erase(std::remove_if(readers_.begin(), readers_.end(), [](const Reader& r) { return r.removed; }),
                 readers_.end());
  state_ = s;
  runtime_.report_health(*this);
  // A sensor that failed produces nothing more: its input has ended, so it does not keep the
  // deployment running for ever.
  if (kind() == BECKON_KIND_SENSOR) runtime_.input_finished(config_.name);
}

void Instance::run_on_executor(const std::function<void()>& fn) {
  if (!thread_.joinable() || std::this_thread::get_id() == thread_.get_id()) {
    fn();
    return;
  }
  std::promise<void> done;
  {
    std::lock_guard lock(task_mutex_);
    control_.push_back([&] {
      fn();
      done.set_value();
    });
  }
  dds_set_guardcondition(guard_.get(), true);
  done.get_future().wait();
}

bool Instance::dispatch_reader(Reader& r) {
  if (r.removed) return false;
  char err[1024] = "";
  int n = -1;
  try {
    n = r.cb(r.user, err, sizeof err);
  } catch (...) {
    std::snprintf(err, sizeof err, "exception escaped a reader callback");
  }
  if (n < 0) {
    fail(*err ? err : "reader callback failed");
    return true;
  }
  return n > 0;
}

bool Instance::fire_due_timers() {
  const std::int64_t now = runtime_.clock().monotonic_ns();
  std::vector<std::uint64_t> due;
  for (const auto& [id, t] : timers_)
    if (t.deadline <= now) due.push_back(id);
  // Earliest first; equal deadlines by creation order, so replay is deterministic.
  std::sort(due.begin(), due.end(), [&](std::uint64_t a, std::uint64_t b) {
    return std::pair(timers_.at(a).deadline, a) < std::pair(timers_.at(b).deadline, b);
  });
  bool ran = false;
  for (const std::uint64_t id : due) {
    if (state_ != State::active) break;
    auto it = timers_.find(id);
    if (it == timers_.end()) continue;  // cancelled by an earlier callback
    Timer t = it->second;
    if (t.one_shot)
      timers_.erase(it);
    else
      // Late by a whole period or more (a stall, or the instance was inactive): this call
      // catches up once and the period restarts from now, never a burst of calls.
      it->second.deadline = t.deadline + t.period > now ? t.deadline + t.period : now + t.period;
    char err[1024] = "";
    int rc = -1;
    try {
      rc = t.cb(t.user, err, sizeof err);
    } catch (...) {
      std::snprintf(err, sizeof err, "exception escaped a timer callback");
    }
    ran = true;
    if (rc < 0) {
      fail(*err ? err : "timer callback failed");
      break;
    }
  }
  return ran;
}

bool Instance::run_tasks() {
  std::deque<std::function<void()>> control;
  std::deque<std::pair<beckon_callback, void*>> posted;
  {
    std::lock_guard lock(task_mutex_);
    control.swap(control_);
    if (state_ == State::active || state_ == State::inactive) posted.swap(posted_);
  }
  for (auto& task : control) task();
  for (const auto& [cb, user] : posted) {
    char err[1024] = "";
    int rc = -1;
    try {
      rc = cb(user, err, sizeof err);
    } catch (...) {
      std::snprintf(err, sizeof err, "exception escaped a posted callback");
    }
    if (rc < 0) {
      fail(*err ? err : "posted callback failed");
      break;
    }
  }
  return !control.empty() || !posted.empty();
}

bool Instance::poll() {
  bool progressed = run_tasks();
  if (state_ == State::active) {
    for (std::size_t i = 0; i < readers_.size() && state_ == State::active; ++i)
      progressed |= dispatch_reader(readers_[i]);
  }
  if (state_ == State::active) progressed |= fire_due_timers();
  return progressed;
}

std::optional<std::int64_t> Instance::next_deadline() const {
  std::optional<std::int64_t> next;
  if (state_ != State::active) return next;
  for (const auto& [id, t] : timers_)
    if (!next || t.deadline < *next) next = t.deadline;
  return next;
}

void Instance::start_thread() {
  if (thread_.joinable()) return;
  stopping_ = false;
  thread_ = std::thread([this] { loop(); });
}

void Instance::stop_thread() {
  if (!thread_.joinable()) return;
  stopping_ = true;
  dds_set_guardcondition(guard_.get(), true);
  thread_.join();
}

void Instance::loop() {
  constexpr std::size_t kMaxTriggered = 64;
  dds_attach_t triggered[kMaxTriggered];
  // A take resets DATA_AVAILABLE, so samples a callback left behind wake nobody: the reader's
  // readcondition (still true while samples remain) marks them, and the next turn handles them.
  bool backlog = false;
  while (!stopping_) {
    dds_duration_t timeout = DDS_MSECS(500);
    if (const auto next = next_deadline()) {
      const std::int64_t wait = *next - runtime_.clock().monotonic_ns();
      timeout = std::clamp<std::int64_t>(wait, 0, timeout);
    }
    if (backlog) timeout = 0;
    const dds_return_t n = dds_waitset_wait(waitset_.get(), triggered, kMaxTriggered, timeout);
    bool guard = false;
    dds_take_guardcondition(guard_.get(), &guard);
    std::lock_guard lock(callback_mutex_);
    const CallbackScope scope(this);
    run_tasks();
    const bool had_backlog = std::exchange(backlog, false) || inline_missed_.exchange(false);
    for (std::size_t j = 0; j < readers_.size() && state_ == State::active; ++j) {
      if (readers_[j].removed) continue;
      const dds_entity_t reader = readers_[j].reader, condition = readers_[j].condition;
      bool ready = had_backlog && dds_triggered(condition) > 0;
      for (dds_return_t i = 0; i < n && !ready; ++i) ready = static_cast<dds_entity_t>(triggered[i]) == reader;
      if (!ready) continue;
      dispatch_reader(readers_[j]);  // may add or remove readers, or fail()
      if (state_ == State::active && j < readers_.size() && readers_[j].reader == reader &&
          !readers_[j].removed && dds_triggered(condition) > 0)
        backlog = true;
    }
    if (state_ == State::active) fire_due_timers();
    readers_.erase(std::remove_if(readers_.begin(), readers_.end(), [](const Reader& r) { return r.removed; }),
                   readers_.end());
  }
}

// --- host api ----------------------------------------------------------------------------------
const char* Instance::api_param(void* ctx, const char* name) {
  auto* self = static_cast<Instance*>(ctx);
  auto it = self->param_text_.find(name ? name : "");
  return it == self->param_text_.end() ? nullptr : it->second.c_str();
}

const char* Instance::api_topic_name(void* ctx, const char* port) {
  auto* self = static_cast<Instance*>(ctx);
  auto it = self->topic_of_port_.find(port ? port : "");
  return it == self->topic_of_port_.end() ? nullptr : it->second.c_str();
}

const void* Instance::api_qos_for_topic(void* ctx, const char* topic, int qos_class, int latched) {
  auto* self = static_cast<Instance*>(ctx);
  if (!topic || qos_class < BECKON_QOS_COMMAND || qos_class > BECKON_QOS_STATE) return nullptr;
  const std::string key = std::string(topic) + "\n" + std::to_string(qos_class) + (latched ? "\nlatched" : "");
  std::lock_guard lock(self->qos_of_topic_mutex_);
  QosPtr& qos = self->qos_of_topic_[key];
  if (!qos) {
    qos = make_qos(static_cast<beckon_qos_class>(qos_class), self->runtime_.qos_override(topic), BECKON_WRITES);
    if (latched) dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  }
  return qos.get();
}

const void* Instance::api_topic_qos(void* ctx, const char* port) {
  auto* self = static_cast<Instance*>(ctx);
  auto it = self->qos_of_port_.find(port ? port : "");
  return it == self->qos_of_port_.end() ? nullptr : it->second.get();
}

int Instance::api_topic_class(void* ctx, const char* port) {
  auto* self = static_cast<Instance*>(ctx);
  for (const ResolvedPort& p : self->config_.ports)
    if (port && p.port == port) return static_cast<int>(p.qos_class);
  return -1;
}

std::int64_t Instance::api_now_ns(void* ctx) { return static_cast<Instance*>(ctx)->runtime_.clock().now_ns(); }

void Instance::api_log(void* ctx, beckon_log_level level, const char* message) {
  auto* self = static_cast<Instance*>(ctx);
  self->runtime_.log(self->config_.name, level, message ? message : "");
}

std::uint64_t Instance::api_add_timer(void* ctx, std::int64_t period_ns, int one_shot, beckon_callback cb, void* user) {
  auto* self = static_cast<Instance*>(ctx);
  const std::int64_t period = std::max<std::int64_t>(period_ns, 1000);  // >= 1 us: no spinning
  const std::uint64_t id = self->next_timer_id_++;
  self->timers_[id] = Timer{period, one_shot != 0, self->runtime_.clock().monotonic_ns() + period, cb, user};
  if (self->thread_.joinable()) dds_set_guardcondition(self->guard_.get(), true);  // re-evaluate the wait
  return id;
}

void Instance::api_cancel_timer(void* ctx, std::uint64_t id) { static_cast<Instance*>(ctx)->timers_.erase(id); }

int Instance::api_add_reader(void* ctx, std::int32_t reader, beckon_callback cb, void* user) {
  auto* self = static_cast<Instance*>(ctx);
  const dds_entity_t cond = dds_create_readcondition(reader, DDS_ANY_STATE);
  if (cond < 0) return -1;
  dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS);  // what the executor waits on (attach_readers)
  self->readers_.push_back(Reader{reader, cond, cb, user, false});
  if (self->config_.inline_dispatch && self->runtime_.clock().mode() == ClockMode::realtime) {
    dds_listener_t* listener = dds_create_listener(self);
    dds_lset_data_available(listener, &Instance::on_data_available);
    dds_set_listener(reader, listener);
    dds_delete_listener(listener);
  }
  if (self->state_ == State::active)
    dds_waitset_attach(self->waitset_.get(), reader, static_cast<dds_attach_t>(reader));
  return 0;
}

void Instance::api_remove_reader(void* ctx, std::int32_t reader) {
  auto* self = static_cast<Instance*>(ctx);
  for (Reader& r : self->readers_) {
    if (r.reader != reader || r.removed) continue;
    if (self->config_.inline_dispatch) dds_set_listener(r.reader, nullptr);  // waits out a running call
    dds_waitset_detach(self->waitset_.get(), r.reader);
    dds_delete(r.condition);
    r.removed = true;  // erased after the current dispatch loop, never while iterating
  }
}

// Inline dispatch, on a DDS receive thread (or, within one process, the writer's thread): run the
// reader's callback here when the instance is idle and active; otherwise leave the sample to the
// executor. Never blocks, and never re-enters an instance this thread is already inside.
void Instance::on_data_available(dds_entity_t reader, void* arg) {
  auto* self = static_cast<Instance*>(arg);
  std::unique_lock<std::mutex> lock;
  if (!CallbackScope::inside(self)) lock = std::unique_lock(self->callback_mutex_, std::try_to_lock);
  if (lock.owns_lock() && self->state_ == State::active) {
    const CallbackScope scope(self);
    for (std::size_t j = 0; j < self->readers_.size(); ++j) {
      Reader& r = self->readers_[j];
      if (r.reader != reader || r.removed) continue;
      self->dispatch_reader(r);
      if (j < self->readers_.size() && !self->readers_[j].removed && dds_triggered(self->readers_[j].condition) > 0)
        break;  // samples left behind: fall through to the executor
      return;
    }
  }
  self->inline_missed_ = true;
  dds_set_guardcondition(self->guard_.get(), true);
}

void Instance::api_post(void* ctx, beckon_callback cb, void* user) {
  auto* self = static_cast<Instance*>(ctx);
  {
    std::lock_guard lock(self->task_mutex_);
    self->posted_.emplace_back(cb, user);
  }
  dds_set_guardcondition(self->guard_.get(), true);
}

void Instance::api_reject_sample(void* ctx, const char* port, const char* why) {
  auto* self = static_cast<Instance*>(ctx);
  const std::uint32_t n = ++self->rejected_;
  // Log the first few and then every hundredth, so a flood cannot drown the log.
  if (n <= 5 || n % 100 == 0)
    self->runtime_.log(self->config_.name, BECKON_LOG_WARN,
                       "rejected a sample on port '" + std::string(port ? port : "?") + "': " + (why ? why : "") +
                           " (" + std::to_string(n) + " rejected so far)");
  self->runtime_.report_health(*self);
}

void Instance::api_input_finished(void* ctx) {
  auto* self = static_cast<Instance*>(ctx);
  self->runtime_.input_finished(self->config_.name);
}

// ---------------------------------------------------------------------------------------------
Runtime::Runtime(Deployment deployment, Options options)
    : deployment_(std::move(deployment)), options_(std::move(options)), clock_(deployment_.clock) {
  if (deployment_.clock == ClockMode::replay || options_.isolated)
    isolated_domain_ = acquire_isolated_domain(deployment_.domain);
  participant_ = Entity(dds_create_participant(static_cast<dds_domainid_t>(deployment_.domain), nullptr, nullptr));
  if (participant_.get() < 0)
    throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(deployment_.domain) +
                             ": " + dds_strretcode(participant_.get()));
  if (options_.publish_health) {
    health_topic_ = Entity(dds_create_topic(participant_.get(), &beckon_msg_Health_desc, kHealthTopic, nullptr, nullptr));
    const QosPtr q = make_qos(BECKON_QOS_STATE);
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);  // per instance (the topic is keyed)
    health_writer_ = Entity(dds_create_writer(participant_.get(), health_topic_.get(), q.get(), nullptr));
  }
  if (!options_.bus_log.empty()) {
    bus_log_.open(options_.bus_log, std::ios::trunc);
    if (!bus_log_) throw std::runtime_error("cannot write bus log '" + options_.bus_log + "'");
    std::set<std::pair<std::string, std::string>> topics;
    for (const ResolvedInstance& inst : deployment_.instances)
      for (const ResolvedPort& p : inst.ports) topics.emplace(p.topic, p.type_name);
    if (options_.publish_health) topics.emplace(kHealthTopic, "beckon::msg::Health");
    const auto& only = options_.bus_log_topics;
    for (const auto& [name, type_name] : topics) {
      if (!only.empty() && std::find(only.begin(), only.end(), name) == only.end()) continue;
      const TypeSupport* type = find_type(type_name);
      if (!type) continue;
      LogTopic lt{name, type, Entity(dds_create_topic(participant_.get(), type->descriptor, name.c_str(), nullptr, nullptr)), {}};
      // Best effort and volatile match every writer; the deep history keeps bursts.
      QosPtr q(dds_create_qos());
      dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 10000);
      lt.reader = Entity(dds_create_reader(participant_.get(), lt.topic.get(), q.get(), nullptr));
      log_topics_.push_back(std::move(lt));
    }
  }
  for (const ResolvedInstance& inst : deployment_.instances)
    instances_.push_back(std::make_unique<Instance>(inst, *this));
}

Runtime::~Runtime() {
  stop();
  // In reverse config order, and before their libraries (held by the deployment) go.
  while (!instances_.empty()) instances_.pop_back();
}

void Runtime::install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

const QosOverride* Runtime::qos_override(const std::string& topic) const {
  auto it = deployment_.qos.find(topic);
  return it == deployment_.qos.end() ? nullptr : &it->second;
}

void Runtime::log(const std::string& who, beckon_log_level level, const std::string& message) {
  if (level < options_.log_level) return;
  std::ostringstream line;
  line << "[" << std::fixed << std::setprecision(3) << std::setw(9) << clock_.elapsed_s() << "] "
       << level_name(level) << " " << who << ": " << message << "\n";
  std::lock_guard lock(log_mutex_);
  std::ostream& os = level >= BECKON_LOG_WARN ? std::cerr : std::cout;
  os << line.str() << std::flush;
}

void Runtime::report_health(const Instance& instance) {
  if (!options_.publish_health) return;
  const InstanceStatus s = instance.status();
  std::lock_guard lock(health_mutex_);
  Sample<beckon_msg_Health> h;
  set_stamp(h->header, clock_.now_ns(), "");
  assign(h->instance, s.name);
  assign(h->plugin, s.plugin);
  assign(h->state, to_string(s.state));
  assign(h->error, s.error);
  h->rejected = s.rejected;
  h->heartbeat = heartbeats_[s.name];
  dds_write(health_writer_.get(), h.get());
}

void Runtime::heartbeat() {
  for (const auto& inst : instances_) {
    {
      std::lock_guard lock(health_mutex_);
      ++heartbeats_[inst->name()];
    }
    report_health(*inst);
  }
}

// A deployment winds down `linger` s after its last sensor's input ended (sensors that never end,
// a microphone, keep it running), or after any other instance ended it (an "exit" command).
void Runtime::input_finished(const std::string& who) {
  std::lock_guard lock(finish_mutex_);
  std::size_t sensors = 0;
  bool from_sensor = false;
  for (const auto& inst : instances_)
    if (inst->kind() == BECKON_KIND_SENSOR) {
      ++sensors;
      from_sensor = from_sensor || inst->name() == who;
    }
  if (from_sensor) finished_sensors_.insert(who);
  std::ostringstream msg;
  if (from_sensor && finished_sensors_.size() < sensors) {
    const std::size_t left = sensors - finished_sensors_.size();
    msg << "input finished; waiting for " << left << " other input" << (left == 1 ? "" : "s");
    log(who, BECKON_LOG_INFO, msg.str());
    return;
  }
  const std::int64_t at = clock_.monotonic_ns() + static_cast<std::int64_t>(deployment_.linger_s * 1e9);
  if (!finish_at_ns_ || at < *finish_at_ns_) finish_at_ns_ = at;
  msg << (from_sensor ? "input finished" : "finished") << "; stopping in " << deployment_.linger_s << " s";
  log(who, BECKON_LOG_INFO, msg.str());
}

bool Runtime::start() {
  const bool realtime = clock_.mode() == ClockMode::realtime;
  if (realtime) {
    for (auto& inst : instances_) inst->start_thread();
    bus_log_stop_ = false;
    if (!log_topics_.empty())
      bus_log_thread_ = std::thread([this] {
        while (!bus_log_stop_) {
          drain_bus_log();
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
      });
  }
  for (auto& inst : instances_)
    if (inst->transition(Transition::configure) != Outcome::success) {
      log("host", BECKON_LOG_ERROR, "instance '" + inst->name() + "' failed to configure");
      return false;
    }
  for (auto& inst : instances_)
    if (inst->transition(Transition::activate) != Outcome::success) {
      log("host", BECKON_LOG_ERROR, "instance '" + inst->name() + "' failed to activate");
      return false;
    }
  next_heartbeat_ns_ = clock_.monotonic_ns() + kHeartbeatNs;
  drain_bus_log();
  return true;
}

bool Runtime::run_replay_step(std::int64_t end_ns) {
  // Every instance handles what is ready, in config order, until the whole deployment is quiet;
  // only then does time move, to the earliest deadline. Same inputs, same traffic, every run.
  bool progressed = true;
  while (progressed) {
    progressed = false;
    for (auto& inst : instances_) {
      progressed |= inst->poll();
      drain_bus_log();
    }
    if (g_signal || stop_requested_) return false;
  }
  std::optional<std::int64_t> next;
  for (const auto& inst : instances_)
    if (const auto d = inst->next_deadline(); d && (!next || *d < *next)) next = d;
  if (options_.publish_health && next && next_heartbeat_ns_ < *next) next = next_heartbeat_ns_;
  {
    std::lock_guard lock(finish_mutex_);
    if (finish_at_ns_ && (!next || *finish_at_ns_ <= *next)) {
      clock_.advance_to(*finish_at_ns_);
      return false;
    }
  }
  if (!next || *next > end_ns) {
    // Quiet until the end: time still reaches it (spin(5) is 5 s later even with no timer);
    // a run without an end just stops, as nothing will ever happen again.
    if (next || end_ns != std::numeric_limits<std::int64_t>::max()) clock_.advance_to(end_ns);
    return false;
  }
  clock_.advance_to(*next);
  if (options_.publish_health && clock_.monotonic_ns() >= next_heartbeat_ns_) {
    heartbeat();
    next_heartbeat_ns_ += kHeartbeatNs;
    drain_bus_log();
  }
  return true;
}

void Runtime::run(std::optional<double> duration_s) {
  const std::int64_t start = clock_.monotonic_ns();
  const std::int64_t end = duration_s ? start + static_cast<std::int64_t>(*duration_s * 1e9)
                                      : std::numeric_limits<std::int64_t>::max();
  if (clock_.mode() == ClockMode::replay) {
    while (run_replay_step(end)) {
    }
    return;
  }
  while (!g_signal && !stop_requested_) {
    const std::int64_t now = clock_.monotonic_ns();
    if (now >= end) break;
    {
      std::lock_guard lock(finish_mutex_);
      if (finish_at_ns_ && now >= *finish_at_ns_) break;
    }
    if (options_.publish_health && now >= next_heartbeat_ns_) {
      heartbeat();
      next_heartbeat_ns_ = now + kHeartbeatNs;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (g_signal) log("host", BECKON_LOG_INFO, "signal received, shutting down");
}

void Runtime::spin(double seconds) {
  if (clock_.mode() == ClockMode::replay) {
    const std::int64_t end = clock_.monotonic_ns() + static_cast<std::int64_t>(seconds * 1e9);
    while (run_replay_step(end)) {
    }
    // Work made ready by the last step (e.g. a sample written just now) is handled too.
    for (auto& inst : instances_) inst->poll();
    return;
  }
  std::this_thread::sleep_for(std::chrono::nanoseconds(static_cast<std::int64_t>(seconds * 1e9)));
}

void Runtime::stop() {
  if (stopped_.exchange(true)) return;
  // Backends first, so robots stop before their command sources go away.
  std::vector<Instance*> order;
  for (auto it = instances_.rbegin(); it != instances_.rend(); ++it)
    if ((*it)->kind() == BECKON_KIND_BACKEND) order.push_back(it->get());
  for (auto it = instances_.rbegin(); it != instances_.rend(); ++it)
    if ((*it)->kind() != BECKON_KIND_BACKEND) order.push_back(it->get());
  for (Instance* inst : order)
    if (inst->state() == State::active) inst->transition(Transition::deactivate);
  for (Instance* inst : order)
    if (inst->state() == State::inactive) inst->transition(Transition::cleanup);
  for (Instance* inst : order)
    if (inst->state() != State::finalized) inst->transition(Transition::shutdown);
  drain_bus_log();
  for (Instance* inst : order) inst->stop_thread();
  bus_log_stop_ = true;
  if (bus_log_thread_.joinable()) bus_log_thread_.join();
  drain_bus_log();
}

Outcome Runtime::transition(const std::string& instance, Transition t) { return find(instance).transition(t); }

std::vector<InstanceStatus> Runtime::status() const {
  std::vector<InstanceStatus> out;
  for (const auto& inst : instances_) out.push_back(inst->status());
  return out;
}

Instance& Runtime::find(const std::string& name) {
  for (auto& inst : instances_)
    if (inst->name() == name) return *inst;
  throw std::invalid_argument("no instance named '" + name + "'");
}

void Runtime::start_executor(const std::string& instance) { find(instance).start_thread(); }

void Runtime::drain_bus_log() {
  if (log_topics_.empty()) return;
  std::lock_guard lock(bus_log_mutex_);
  for (LogTopic& lt : log_topics_) {
    constexpr std::size_t kBatch = 64;
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    while (true) {
      const dds_return_t n = dds_take(lt.reader.get(), samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const std::int64_t t = clock_.mode() == ClockMode::replay ? clock_.now_ns() : infos[i].source_timestamp;
        bus_log_ << recording::sample_line(t, lt.name, std::string(lt.type->name), lt.type->to_json(samples[i])) << "\n";
      }
      dds_return_loan(lt.reader.get(), samples, n);
      if (n < static_cast<dds_return_t>(kBatch)) break;
    }
  }
  bus_log_.flush();
}

}  // namespace beckon::host
