// turtlebot_bench: how fast backend.turtlebot stops a robot. backend.turtlebot runs in its own
// `beckon run` process (model burger, default parameters); this program commands it on
// beckon/command and reads its velocity on rt/cmd_vel, as fusion and a TurtleBot would.
// Prints figures next to their targets and a baseline measured in the same run; asserts nothing.
//
//   turtlebot_bench [--trials N] [--kills K] [--lease-ms L] [--domain D] [--beckon PATH]
//
// Stop latency (issue 5: p95 <= 20 ms): the robot drives ("forward", open-ended) until its Twist
// stream is steady; a random 0-50 ms later a "stop" Intent is written, and the time to the first
// zero Twist read is recorded. Baseline: the same two DDS hops (here -> another process -> here)
// through a plain Cyclone echo process with the same waitset wake-up, no beckon in between.
//
// Dead source (issue 5: <= 0.6 s): a child process writes "forward" with an AUTOMATIC liveliness
// lease of L ms (what a deployment's `qos: {beckon/command: {liveliness_ms: L}}` gives fusion's
// writer) and is SIGKILLed while the robot drives; the time from the kill to the first zero Twist
// is recorded. Baseline: when a plain reader in this process sees the same writer's lease lapse.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "beckon/msgs.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

#ifndef BECKON_BENCH_BECKON_EXE
#define BECKON_BENCH_BECKON_EXE "beckon"
#endif

using Clock = std::chrono::steady_clock;

// A DDS entity deleted with its owner.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t e) : e_(e) {}
  ~Entity() {
    if (e_ > 0) dds_delete(e_);
  }
  Entity(Entity&& o) noexcept : e_(std::exchange(o.e_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      if (e_ > 0) dds_delete(e_);
      e_ = std::exchange(o.e_, 0);
    }
    return *this;
  }
  dds_entity_t get() const { return e_; }
  bool ok() const { return e_ > 0; }

 private:
  dds_entity_t e_ = 0;
};

dds_qos_t* reliable_qos(int depth = 10) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  return q;
}

// A child process: this program again, in another mode, or beckon. Killed and reaped at the end.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& log) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() { kill(SIGKILL); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  bool ok() const { return pid_ > 0; }
  void kill(int sig) {
    if (pid_ <= 0) return;
    ::kill(pid_, sig);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  // SIGKILL without waiting: the caller times what follows.
  void kill_now() const { ::kill(pid_, SIGKILL); }

 private:
  pid_t pid_ = -1;
};

std::string self_exe() { return fs::read_symlink("/proc/self/exe").string(); }

struct Stats {
  double p50 = 0, p95 = 0, max = 0;
  std::size_t n = 0;
};
Stats stats(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * v.size())) - 1)]; };
  s.p50 = at(0.5);
  s.p95 = at(0.95);
  s.max = v.back();
  return s;
}

// --- child modes --------------------------------------------------------------------------------

// Plain Cyclone echo: every Twist on bench/tb/ping goes back on bench/tb/pong, woken by a waitset.
int echo_main(int domain) {
  Entity participant(dds_create_participant(domain, nullptr, nullptr));
  Entity ping_topic(dds_create_topic(participant.get(), &geometry_msgs_msg_dds__Twist__desc, "bench/tb/ping", nullptr, nullptr));
  Entity pong_topic(dds_create_topic(participant.get(), &geometry_msgs_msg_dds__Twist__desc, "bench/tb/pong", nullptr, nullptr));
  dds_qos_t* q = reliable_qos();
  Entity reader(dds_create_reader(participant.get(), ping_topic.get(), q, nullptr));
  Entity writer(dds_create_writer(participant.get(), pong_topic.get(), q, nullptr));
  dds_delete_qos(q);
  Entity waitset(dds_create_waitset(participant.get()));
  dds_set_status_mask(reader.get(), DDS_DATA_AVAILABLE_STATUS);
  dds_waitset_attach(waitset.get(), reader.get(), 0);
  while (true) {
    dds_waitset_wait(waitset.get(), nullptr, 0, DDS_SECS(1));
    geometry_msgs_msg_dds__Twist_ t{};
    void* samples[1] = {&t};
    dds_sample_info_t info;
    while (dds_take(reader.get(), samples, &info, 1, 1) > 0)
      if (info.valid_data) dds_write(writer.get(), &t);
  }
}

// A command source with an AUTOMATIC lease: sends "forward" once matched, then waits to be killed.
int source_main(int domain, int lease_ms) {
  Entity participant(dds_create_participant(domain, nullptr, nullptr));
  Entity topic(dds_create_topic(participant.get(), &beckon_msg_Intent_desc, "beckon/command", nullptr, nullptr));
  dds_qos_t* q = reliable_qos();
  dds_qset_lifespan(q, DDS_SECS(1));
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(lease_ms));
  Entity writer(dds_create_writer(participant.get(), topic.get(), q, nullptr));
  dds_delete_qos(q);
  // The backend's reader and the bench's liveliness reader.
  for (int i = 0; i < 1000; ++i) {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer.get(), &st);
    if (st.current_count >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  beckon::Sample<beckon_msg_Intent> intent;
  beckon::assign(intent->action, "forward");
  beckon::assign(intent->source, "turtlebot_bench");
  intent->confidence = 1;
  dds_write(writer.get(), intent.get());
  std::printf("sent\n");
  std::fflush(stdout);
  while (true) std::this_thread::sleep_for(std::chrono::seconds(1));
}

// --- the measuring side -------------------------------------------------------------------------

// Reads Twists with a waitset; the time of a sample is when the waitset woke for it.
class TwistWatch {
 public:
  TwistWatch(dds_entity_t participant, const char* topic_name) {
    topic_ = Entity(dds_create_topic(participant, &geometry_msgs_msg_dds__Twist__desc, topic_name, nullptr, nullptr));
    dds_qos_t* q = reliable_qos(1000);
    reader_ = Entity(dds_create_reader(participant, topic_.get(), q, nullptr));
    dds_delete_qos(q);
    waitset_ = Entity(dds_create_waitset(participant));
    dds_set_status_mask(reader_.get(), DDS_DATA_AVAILABLE_STATUS);
    dds_waitset_attach(waitset_.get(), reader_.get(), 0);
  }
  bool ok() const { return reader_.ok(); }
  // Waits for a Twist for which pred holds; its arrival time, or nothing after timeout_s.
  std::optional<Clock::time_point> wait(const std::function<bool(const geometry_msgs_msg_dds__Twist_&)>& pred,
                                        double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
    while (true) {
      geometry_msgs_msg_dds__Twist_ t{};
      void* samples[1] = {&t};
      dds_sample_info_t info;
      const auto now = Clock::now();
      bool found = false;
      while (dds_take(reader_.get(), samples, &info, 1, 1) > 0)
        if (info.valid_data && pred(t)) found = true;  // keep taking: leave nothing stale behind
      if (found) return now;
      if (now >= deadline) return std::nullopt;
      dds_waitset_wait(waitset_.get(), nullptr, 0, std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count());
    }
  }
  void drain() {
    wait([](const auto&) { return false; }, 0);
  }

 private:
  Entity topic_, reader_, waitset_;
};

bool moving(const geometry_msgs_msg_dds__Twist_& t) { return t.linear_.x_ != 0 || t.angular_.z_ != 0; }
bool zero(const geometry_msgs_msg_dds__Twist_& t) { return !moving(t); }

// The lease lapse of a command writer as a plain reader sees it (a DDS listener thread).
std::atomic<std::int64_t> g_lapsed_ns{0};
void on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t status, void*) {
  if (status.not_alive_count_change > 0) g_lapsed_ns = Clock::now().time_since_epoch().count();
}

int bench_main(int trials, int kills, int lease_ms, int domain, const std::string& beckon) {
  const fs::path dir = fs::temp_directory_path() / ("turtlebot_bench-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path config = dir / "robot.yaml";
  std::ofstream(config) << "beckon: 1\nname: tb-bench\ndomain: " << domain
                        << "\ninstances:\n  - name: base\n    plugin: backend.turtlebot\n"
                           "    params: {model: burger, print_period: 0}\n";
  Child backend({beckon, "run", config.string()}, (dir / "backend.log").string());
  Child echo({self_exe(), "--echo", std::to_string(domain)}, (dir / "echo.log").string());
  if (!backend.ok() || !echo.ok()) {
    std::fprintf(stderr, "turtlebot_bench: cannot start %s or the echo process\n", beckon.c_str());
    return 1;
  }

  Entity participant(dds_create_participant(domain, nullptr, nullptr));
  Entity command_topic(dds_create_topic(participant.get(), &beckon_msg_Intent_desc, "beckon/command", nullptr, nullptr));
  dds_qos_t* cq = reliable_qos();
  dds_qset_lifespan(cq, DDS_SECS(1));
  Entity commands(dds_create_writer(participant.get(), command_topic.get(), cq, nullptr));
  dds_delete_qos(cq);
  dds_listener_t* listener = dds_create_listener(nullptr);
  dds_lset_liveliness_changed(listener, &on_liveliness);
  dds_qos_t* lq = reliable_qos();
  Entity liveliness_reader(dds_create_reader(participant.get(), command_topic.get(), lq, listener));
  dds_delete_qos(lq);
  dds_delete_listener(listener);
  TwistWatch twists(participant.get(), "rt/cmd_vel");
  TwistWatch pongs(participant.get(), "bench/tb/pong");
  Entity ping_topic(dds_create_topic(participant.get(), &geometry_msgs_msg_dds__Twist__desc, "bench/tb/ping", nullptr, nullptr));
  dds_qos_t* pq = reliable_qos();
  Entity pings(dds_create_writer(participant.get(), ping_topic.get(), pq, nullptr));
  dds_delete_qos(pq);

  // Up and matched: the backend reads commands and writes velocity, the echo answers.
  const auto matched = [](dds_entity_t writer, std::uint32_t n) {
    for (int i = 0; i < 3000; ++i) {
      dds_publication_matched_status_t st{};
      dds_get_publication_matched_status(writer, &st);
      if (st.current_count >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  if (!matched(commands.get(), 2) || !matched(pings.get(), 1)) {
    std::fprintf(stderr, "turtlebot_bench: the backend or the echo did not come up (logs in %s)\n", dir.c_str());
    return 1;
  }
  const auto send = [&](const char* action) {
    beckon::Sample<beckon_msg_Intent> intent;
    beckon::assign(intent->action, action);
    beckon::assign(intent->source, "turtlebot_bench");
    intent->confidence = 1;
    dds_write(commands.get(), intent.get());
  };
  // The first command also waits out the rest of discovery (the backend's Twist writer).
  for (int i = 0; i < 50; ++i) {
    send("forward");
    if (twists.wait(moving, 0.2)) break;
  }
  send("stop");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  twists.drain();

  std::mt19937 rng(42);
  std::uniform_int_distribution<int> jitter_ms(0, 50);
  std::vector<double> stop_ms, echo_ms;
  int failed = 0;
  for (int i = 0; i < trials; ++i) {
    send("forward");
    if (!twists.wait(moving, 2.0)) {
      ++failed;
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(30 + jitter_ms(rng)));
    twists.drain();
    const auto t0 = Clock::now();
    send("stop");
    const auto t1 = twists.wait(zero, 2.0);
    if (!t1) {
      ++failed;
      continue;
    }
    stop_ms.push_back(std::chrono::duration<double, std::milli>(*t1 - t0).count());
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the repeated zeros go out
    twists.drain();
    // Baseline, interleaved so both see the same machine load.
    geometry_msgs_msg_dds__Twist_ ping{};
    ping.linear_.x_ = i + 1;
    pongs.drain();
    const auto e0 = Clock::now();
    dds_write(pings.get(), &ping);
    const auto e1 = pongs.wait([&](const auto& t) { return t.linear_.x_ == ping.linear_.x_; }, 2.0);
    if (e1) echo_ms.push_back(std::chrono::duration<double, std::milli>(*e1 - e0).count());
  }
  const Stats s = stats(stop_ms), e = stats(echo_ms);
  std::printf("turtlebot_bench: backend.turtlebot (model burger, 20 Hz) in its own beckon process, domain %d\n\n", domain);
  std::printf("stop latency: stop Intent written -> first zero Twist read on rt/cmd_vel (%zu trials, %d failed)\n",
              s.n, failed);
  std::printf("  backend.turtlebot       p50 %7.3f ms   p95 %7.3f ms   max %7.3f ms   target p95 <= 20 ms: %s\n", s.p50,
              s.p95, s.max, s.n > 0 && s.p95 <= 20 ? "met" : "NOT met");
  std::printf("  baseline: plain echo    p50 %7.3f ms   p95 %7.3f ms   max %7.3f ms   (same two hops, no beckon)\n\n",
              e.p50, e.p95, e.max);
  std::fflush(stdout);

  std::vector<double> dead_s, lapse_s, overhead_ms;
  int dead_failed = 0;
  for (int i = 0; i < kills; ++i) {
    send("stop");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    twists.drain();
    Child source({self_exe(), "--source", std::to_string(domain), std::to_string(lease_ms)},
                 (dir / ("source" + std::to_string(i) + ".log")).string());
    if (!source.ok() || !twists.wait(moving, 10.0)) {
      ++dead_failed;
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200 + jitter_ms(rng)));
    twists.drain();
    g_lapsed_ns = 0;
    const auto t0 = Clock::now();
    source.kill_now();
    const auto t1 = twists.wait(zero, 5.0);
    if (!t1) {
      ++dead_failed;
      continue;
    }
    dead_s.push_back(std::chrono::duration<double>(*t1 - t0).count());
    // The plain reader's view of the same lapse (its listener may fire just after our zero).
    for (int k = 0; k < 200 && g_lapsed_ns == 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (g_lapsed_ns != 0) {
      const Clock::time_point lapsed{Clock::duration(g_lapsed_ns.load())};
      lapse_s.push_back(std::chrono::duration<double>(lapsed - t0).count());
      overhead_ms.push_back(std::chrono::duration<double, std::milli>(*t1 - lapsed).count());
    }
  }
  const Stats d = stats(dead_s), l = stats(lapse_s), o = stats(overhead_ms);
  std::printf("dead source: command source process SIGKILLed -> first zero Twist read (AUTOMATIC lease %d ms, %zu trials, "
              "%d failed)\n",
              lease_ms, d.n, dead_failed);
  std::printf("  backend.turtlebot       p50 %7.3f s    p95 %7.3f s    max %7.3f s    target <= 0.6 s: %s\n", d.p50, d.p95,
              d.max, d.n > 0 && d.max <= 0.6 ? "met" : "NOT met");
  std::printf("  baseline: lease lapse   p50 %7.3f s    p95 %7.3f s    max %7.3f s    (a plain reader here sees the writer "
              "lapse)\n",
              l.p50, l.p95, l.max);
  // Each process checks leases on its own schedule, so this is beckon's share only roughly.
  std::printf("  zero Twist minus the plain reader's lapse, per trial: p50 %.3f ms  max %.3f ms\n", o.p50, o.max);
  send("stop");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  backend.kill(SIGTERM);
  echo.kill(SIGKILL);
  std::error_code ec;
  fs::remove_all(dir, ec);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() >= 2 && args[0] == "--echo") return echo_main(std::atoi(args[1].c_str()));
  if (args.size() >= 3 && args[0] == "--source") return source_main(std::atoi(args[1].c_str()), std::atoi(args[2].c_str()));
  int trials = 200, kills = 10, lease_ms = 500, domain = 44;
  std::string beckon = BECKON_BENCH_BECKON_EXE;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const bool value = i + 1 < args.size();
    if (args[i] == "--trials" && value) trials = std::atoi(args[++i].c_str());
    else if (args[i] == "--kills" && value) kills = std::atoi(args[++i].c_str());
    else if (args[i] == "--lease-ms" && value) lease_ms = std::atoi(args[++i].c_str());
    else if (args[i] == "--domain" && value) domain = std::atoi(args[++i].c_str());
    else if (args[i] == "--beckon" && value) beckon = args[++i];
    else {
      std::fprintf(stderr,
                   "usage: turtlebot_bench [--trials N] [--kills K] [--lease-ms L] [--domain D] [--beckon PATH]\n");
      return 2;
    }
  }
  if (trials < 1 || kills < 0 || lease_ms < 10 || domain < 0 || domain > 232) {
    std::fprintf(stderr, "turtlebot_bench: bad arguments\n");
    return 2;
  }
  return bench_main(trials, kills, lease_ms, domain, beckon);
}
