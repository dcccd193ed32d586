// What the stop benchmarks share (turtlebot_bench, scitos_bench): RAII DDS entities, child
// processes, percentiles, a waitset Twist reader, and the plain Cyclone echo that is their
// baseline (the same two DDS hops with no beckon in between).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "beckon/msgs.hpp"

extern char** environ;

namespace beckon::bench {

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

inline dds_qos_t* reliable_qos(int depth = 10) {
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

inline std::string self_exe() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

struct Stats {
  double p50 = 0, p95 = 0, max = 0;
  std::size_t n = 0;
};
inline Stats stats(std::vector<double> v) {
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

// Plain Cyclone echo: every Twist on bench/tb/ping goes back on bench/tb/pong, woken by a waitset.
inline int echo_main(int domain) {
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

// Reads samples of T with a waitset; the time of a sample is when the waitset woke for it.
// Reliable, or best effort to match sensor-class writers (odometry).
template <class T>
class Watch {
 public:
  Watch(dds_entity_t participant, const char* topic_name, bool reliable = true) {
    topic_ = Entity(dds_create_topic(participant, beckon::MsgTraits<T>::descriptor(), topic_name, nullptr, nullptr));
    dds_qos_t* q = reliable_qos(1000);
    if (!reliable) dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    reader_ = Entity(dds_create_reader(participant, topic_.get(), q, nullptr));
    dds_delete_qos(q);
    waitset_ = Entity(dds_create_waitset(participant));
    dds_set_status_mask(reader_.get(), DDS_DATA_AVAILABLE_STATUS);
    dds_waitset_attach(waitset_.get(), reader_.get(), 0);
  }
  bool ok() const { return reader_.ok(); }
  // Waits for a sample for which pred holds; its arrival time, or nothing after timeout_s.
  std::optional<Clock::time_point> wait(const std::function<bool(const T&)>& pred, double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
    while (true) {
      const auto now = Clock::now();
      bool found = false;
      constexpr int kBatch = 16;
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      dds_return_t n = 0;
      while ((n = dds_take(reader_.get(), samples, infos, kBatch, kBatch)) > 0) {  // loaned
        for (dds_return_t i = 0; i < n; ++i)
          if (infos[i].valid_data && pred(*static_cast<const T*>(samples[i]))) found = true;  // keep taking
        dds_return_loan(reader_.get(), samples, n);
      }
      if (found) return now;
      if (now >= deadline) return std::nullopt;
      dds_waitset_wait(waitset_.get(), nullptr, 0, std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count());
    }
  }
  void drain() {
    wait([](const T&) { return false; }, 0);
  }

 private:
  Entity topic_, reader_, waitset_;
};
using TwistWatch = Watch<geometry_msgs_msg_dds__Twist_>;

inline bool moving(const geometry_msgs_msg_dds__Twist_& t) { return t.linear_.x_ != 0 || t.angular_.z_ != 0; }
inline bool zero(const geometry_msgs_msg_dds__Twist_& t) { return !moving(t); }

// The baseline side of echo_main: one Twist there and back, timed.
class EchoBaseline {
 public:
  explicit EchoBaseline(dds_entity_t participant) : pongs_(participant, "bench/tb/pong") {
    topic_ = Entity(dds_create_topic(participant, &geometry_msgs_msg_dds__Twist__desc, "bench/tb/ping", nullptr, nullptr));
    dds_qos_t* q = reliable_qos();
    pings_ = Entity(dds_create_writer(participant, topic_.get(), q, nullptr));
    dds_delete_qos(q);
  }
  dds_entity_t writer() const { return pings_.get(); }
  // ms from writing a Twist tagged `tag` to reading it back; nothing after 2 s.
  std::optional<double> round_trip_ms(double tag) {
    geometry_msgs_msg_dds__Twist_ ping{};
    ping.linear_.x_ = tag;
    pongs_.drain();
    const auto t0 = Clock::now();
    dds_write(pings_.get(), &ping);
    const auto t1 = pongs_.wait([&](const auto& t) { return t.linear_.x_ == tag; }, 2.0);
    if (!t1) return std::nullopt;
    return std::chrono::duration<double, std::milli>(*t1 - t0).count();
  }

 private:
  TwistWatch pongs_;
  Entity topic_, pings_;
};

// Waits until `writer` has matched at least n readers (30 s at most).
inline bool matched(dds_entity_t writer, std::uint32_t n) {
  for (int i = 0; i < 3000; ++i) {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer, &st);
    if (st.current_count >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace beckon::bench
