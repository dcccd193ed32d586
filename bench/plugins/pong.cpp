// bench.pong: the far side of the bus benchmarks. Echoes every Ping it receives (the loaned sample
// itself, so seq, sent_ns and payload come back unchanged) and counts what arrives; with
// echo=false it only counts (throughput), but still answers bench.ping's handshake probes.
// Counts go to the JSON file named by `results` when the instance is deactivated.
// Both ports use Qos::command (reliable, keep-last 10, volatile, 1 s lifespan), as bench.ping.
#include <fstream>
#include <limits>

#include "beckon/plugin.hpp"

namespace {

class BenchPong : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "bench.pong",
        .kind = beckon::Kind::fusion,
        .version = "1.0.0",
        .description = "Benchmark echo: sends every Ping back, counts them.",
        .license = "Apache-2.0",
        .params = {Param::boolean(
                       "echo", true,
                       "send every sample back (false: count only; probes are always answered)"),
                   Param::path("results", "", "write the counts here as JSON (empty: log only)")},
        .topics = {
            beckon::reads<beckon_msg_Ping>("in", "bench/ping", beckon::Qos::command, "pings"),
            beckon::writes<beckon_msg_Ping>("out", "bench/pong", beckon::Qos::command, "echoes")}};
  }

  void on_configure() override {
    echo_ = param<bool>("echo");
    results_ = param<std::string>("results");
    out_ = publisher<beckon_msg_Ping>("out");
    subscribe<beckon_msg_Ping>("in", [this](const beckon_msg_Ping& s) { on_ping(s); });
  }

  void on_deactivate() override { write_results(); }

 private:
  static constexpr std::uint64_t kProbeBase = std::uint64_t{1} << 62;  // as bench.ping

  void on_ping(const beckon_msg_Ping& s) {
    if (s.seq >= kProbeBase) {
      ++probes_;
      out_.publish(s);
      return;
    }
    const std::int64_t now = now_ns();
    if (received_ == 0) first_ns_ = now;
    last_ns_ = now;
    ++received_;
    min_seq_ = std::min(min_seq_, s.seq);
    max_seq_ = std::max(max_seq_, s.seq);
    if (echo_) {
      if (out_.publish(s)) ++echoed_;
      else ++write_failures_;
    }
  }

  void write_results() {
    beckon::Json r = beckon::Json::object();
    r["received"] = beckon::Json(static_cast<long long>(received_));
    r["echoed"] = beckon::Json(static_cast<long long>(echoed_));
    r["probes"] = beckon::Json(static_cast<long long>(probes_));
    r["write_failures"] = beckon::Json(static_cast<long long>(write_failures_));
    r["min_seq"] = beckon::Json(static_cast<long long>(received_ ? min_seq_ : 0));
    r["max_seq"] = beckon::Json(static_cast<long long>(max_seq_));
    r["first_ns"] = beckon::Json(static_cast<long long>(first_ns_));
    r["last_ns"] = beckon::Json(static_cast<long long>(last_ns_));
    const std::string text = beckon::json::dump(r);
    if (results_.empty()) {
      log_info("results: ", text);
      return;
    }
    std::ofstream f(results_, std::ios::trunc);
    f << text << "\n";
    if (!f) log_error("cannot write results to ", results_);
  }

  bool echo_ = true;
  std::string results_;
  beckon::Publisher<beckon_msg_Ping> out_;
  std::uint64_t received_ = 0, echoed_ = 0, probes_ = 0, write_failures_ = 0;
  std::uint64_t min_seq_ = std::numeric_limits<std::uint64_t>::max(), max_seq_ = 0;
  std::int64_t first_ns_ = 0, last_ns_ = 0;
};

}  // namespace

BECKON_PLUGIN(BenchPong)
