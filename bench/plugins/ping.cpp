// bench.ping: the measuring side of the bus benchmarks.
//
// mode latency:    waits until its writer is matched and a first probe comes back (so both
//                  directions are matched), then sends one Ping, waits for the echo, records the
//                  round trip (now_ns() of the host clock minus the sent_ns the echo carries) and
//                  sends the next one at once -- the same scheme as `ddsperf ping`. The first
//                  `warmup` round trips are not recorded.
// mode throughput: after the same handshake, publishes `count` samples as fast as the writer
//                  takes them (or at `rate` samples/s); a bench.pong with echo=false counts them.
// mode idle:       creates its reader and writer and does nothing (start-up and memory figures).
//
// Results go to the JSON file named by `results` when the instance is deactivated; when the run
// is complete the instance reports input_finished, so the deployment winds down.
// Both ports use Qos::command (reliable, keep-last 10, volatile, 1 s lifespan): ddsperf's
// ping/pong is reliable too, so both sides of the comparison pay for the same protocol.
#include <algorithm>
#include <cstring>
#include <fstream>
#include <numeric>

#include "beckon/plugin.hpp"

namespace {

class BenchPing : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "bench.ping",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description = "Benchmark driver: round-trip latency or throughput against bench.pong.",
        .license = "Apache-2.0",
        .params = {Param::string("mode", "latency", "latency, throughput or idle")
                       .one_of({"latency", "throughput", "idle"}),
                   Param::integer(
                       "payload", 0,
                       "octets in Ping.payload (the sample is 20 + payload bytes of CDR)")
                       .range(0, 1 << 20)
                       .unit("B"),
                   Param::integer("warmup", 1000, "round trips sent before recording starts")
                       .range(0, 1e9),
                   Param::integer("count", 20000,
                                  "round trips recorded (latency) or samples sent (throughput)")
                       .range(1, 1e9),
                   Param::real("rate", 0.0,
                               "throughput mode: samples per second, 0 = as fast as possible")
                       .range(0, 1e8)
                       .unit("1/s"),
                   Param::integer("burst", 64, "throughput mode: samples written per executor turn")
                       .range(1, 100000),
                   Param::real("timeout", 30.0,
                               "give up after this many seconds (handshake included)")
                       .range(0.1, 3600)
                       .unit("s"),
                   Param::path("results", "", "write the results here as JSON (empty: log only)")},
        .topics = {
            beckon::writes<beckon_msg_Ping>("out", "bench/ping", beckon::Qos::command, "pings"),
            beckon::reads<beckon_msg_Ping>("in", "bench/pong", beckon::Qos::command, "echoes")}};
  }

  void on_configure() override {
    mode_ = param<std::string>("mode");
    warmup_ = param<std::int64_t>("warmup");
    count_ = param<std::int64_t>("count");
    rate_ = param<double>("rate");
    burst_ = param<std::int64_t>("burst");
    timeout_ns_ = static_cast<std::int64_t>(param<double>("timeout") * 1e9);
    results_ = param<std::string>("results");
    const auto payload = static_cast<std::uint32_t>(param<std::int64_t>("payload"));
    auto& seq = sample_->payload;
    if (payload > 0) {
      seq._buffer = static_cast<std::uint8_t*>(dds_alloc(payload));
      std::memset(seq._buffer, 0x5a, payload);
      seq._maximum = seq._length = payload;
      seq._release = true;
    }
    out_ = publisher<beckon_msg_Ping>("out");
    subscribe<beckon_msg_Ping>("in", [this](const beckon_msg_Ping& s) { on_echo(s); });
    if (mode_ == "latency") rtts_.reserve(static_cast<std::size_t>(count_));
  }

  void on_activate() override {
    if (mode_ == "idle") return;
    phase_ = Phase::handshake;
    started_ns_ = now_ns();
    // Probe every 10 ms until an echo comes back: that proves ping->pong and pong->ping are both
    // matched (a reliable volatile writer drops what it writes before a reader is matched).
    probe_timer_ = every(beckon::milliseconds(10), [this] { probe(); });
    probe();
  }

  void on_deactivate() override {
    phase_ = Phase::done;
    write_results();
  }

 private:
  enum class Phase { idle, handshake, running, done };
  static constexpr std::uint64_t kProbeBase = std::uint64_t{1} << 62;

  bool writer_matched() const {
    dds_publication_matched_status_t st{};
    return dds_get_publication_matched_status(out_.entity(), &st) == DDS_RETCODE_OK && st.current_count > 0;
  }

  void send(std::uint64_t seq) {
    sample_->seq = seq;
    sample_->sent_ns = now_ns();
    if (out_.publish(*sample_)) ++sent_;
    else ++write_failures_;
  }

  void probe() {
    if (phase_ != Phase::handshake) return;
    if (now_ns() - started_ns_ > timeout_ns_) return finish("no echo within the timeout (is bench.pong running?)");
    if (!writer_matched()) return;
    send(kProbeBase + probes_++);
  }

  void on_echo(const beckon_msg_Ping& s) {
    if (phase_ == Phase::handshake && s.seq >= kProbeBase) {
      probe_timer_.cancel();
      handshake_ns_ = now_ns() - started_ns_;
      phase_ = Phase::running;
      run_started_ns_ = now_ns();
      if (mode_ == "latency") {
        watchdog_ = every(beckon::milliseconds(100), [this] { watchdog(); });
        send(next_seq_);
      } else {
        start_throughput();
      }
      return;
    }
    if (phase_ != Phase::running || mode_ != "latency" || s.seq != next_seq_) return;  // late probe etc.
    const std::int64_t now = now_ns();
    ++echoes_;
    if (static_cast<std::int64_t>(next_seq_) > warmup_) rtts_.push_back(now - s.sent_ns);
    if (static_cast<std::int64_t>(rtts_.size()) >= count_) return finish("");
    if (now - started_ns_ > timeout_ns_) return finish("timeout");
    ++next_seq_;
    send(next_seq_);
  }

  // A lost echo (which reliable QoS should prevent) would stall the loop; restart it instead.
  void watchdog() {
    if (phase_ != Phase::running) return;
    if (echoes_ == echoes_at_watchdog_) {
      ++stalls_;
      ++next_seq_;
      send(next_seq_);
    }
    echoes_at_watchdog_ = echoes_;
    if (now_ns() - started_ns_ > timeout_ns_) finish("timeout");
  }

  void start_throughput() {
    if (rate_ > 0) {
      const double period_s = static_cast<double>(burst_) / rate_;
      burst_timer_ = every(beckon::to_nanoseconds(period_s), [this] { write_burst(); });
    } else {
      post([this] { pump(); });
    }
  }

  // As fast as possible: a burst per executor turn, then yield (readers and timers still run).
  void pump() {
    if (phase_ != Phase::running) return;
    write_burst();
    if (phase_ == Phase::running) post([this] { pump(); });
  }

  void write_burst() {
    if (phase_ != Phase::running) return;
    for (std::int64_t i = 0; i < burst_ && static_cast<std::int64_t>(next_seq_) <= count_; ++i) send(next_seq_++);
    if (static_cast<std::int64_t>(next_seq_) > count_) {
      run_ended_ns_ = now_ns();
      finish("");
    } else if (now_ns() - started_ns_ > timeout_ns_) {
      run_ended_ns_ = now_ns();
      finish("timeout");
    }
  }

  void finish(const std::string& problem) {
    if (phase_ == Phase::done) return;
    phase_ = Phase::done;
    finished_ = true;
    problem_ = problem;
    if (run_ended_ns_ == 0) run_ended_ns_ = now_ns();
    if (!problem.empty()) log_warn("stopped: ", problem);
    write_results();
    input_finished();
  }

  static double percentile(const std::vector<std::int64_t>& sorted, double p) {
    if (sorted.empty()) return 0;
    const auto i = static_cast<std::size_t>(p * static_cast<double>(sorted.size() - 1) + 0.5);
    return static_cast<double>(sorted[std::min(i, sorted.size() - 1)]);
  }

  void write_results() {
    beckon::Json r = beckon::Json::object();
    r["mode"] = beckon::Json(mode_);
    r["payload"] = beckon::Json(static_cast<long long>(sample_->payload._length));
    r["complete"] = beckon::Json(finished_ && problem_.empty());
    r["problem"] = beckon::Json(problem_);
    r["handshake_ms"] = beckon::Json(static_cast<double>(handshake_ns_) / 1e6);
    r["sent"] = beckon::Json(static_cast<long long>(sent_));
    r["write_failures"] = beckon::Json(static_cast<long long>(write_failures_));
    r["run_s"] = beckon::Json(static_cast<double>(run_ended_ns_ - run_started_ns_) / 1e9);
    if (mode_ == "latency") {
      std::vector<std::int64_t> sorted = rtts_;
      std::sort(sorted.begin(), sorted.end());
      const double sum = std::accumulate(sorted.begin(), sorted.end(), 0.0);
      beckon::Json rtt = beckon::Json::object();
      rtt["count"] = beckon::Json(static_cast<long long>(sorted.size()));
      rtt["mean_us"] = beckon::Json(sorted.empty() ? 0.0 : sum / static_cast<double>(sorted.size()) / 1e3);
      rtt["min_us"] = beckon::Json(percentile(sorted, 0.0) / 1e3);
      rtt["p50_us"] = beckon::Json(percentile(sorted, 0.5) / 1e3);
      rtt["p90_us"] = beckon::Json(percentile(sorted, 0.9) / 1e3);
      rtt["p99_us"] = beckon::Json(percentile(sorted, 0.99) / 1e3);
      rtt["max_us"] = beckon::Json(percentile(sorted, 1.0) / 1e3);
      r["rtt"] = std::move(rtt);
      r["stalls"] = beckon::Json(static_cast<long long>(stalls_));
    }
    const std::string text = beckon::json::dump(r);
    if (results_.empty()) {
      log_info("results: ", text);
      return;
    }
    std::ofstream f(results_, std::ios::trunc);
    f << text << "\n";
    if (!f) log_error("cannot write results to ", results_);
  }

  std::string mode_;
  std::int64_t warmup_ = 0, count_ = 0, burst_ = 1, timeout_ns_ = 0;
  double rate_ = 0;
  std::string results_, problem_;
  beckon::Sample<beckon_msg_Ping> sample_;
  beckon::Publisher<beckon_msg_Ping> out_;
  Phase phase_ = Phase::idle;
  bool finished_ = false;
  beckon::Timer probe_timer_, watchdog_, burst_timer_;
  std::uint64_t probes_ = 0, next_seq_ = 1, sent_ = 0, write_failures_ = 0, echoes_ = 0,
                echoes_at_watchdog_ = 0, stalls_ = 0;
  std::int64_t started_ns_ = 0, handshake_ns_ = 0, run_started_ns_ = 0, run_ended_ns_ = 0;
  std::vector<std::int64_t> rtts_;
};

}  // namespace

BECKON_PLUGIN(BenchPing)
