// bus_bench: bus latency and throughput between two beckon instances in one process and in two
// processes, each next to ddsperf for the same payload in the same session; host start-up with
// 20 instances; resident memory of a deployment. Prints figures next to their targets; asserts
// nothing (exit status 0 unless a measurement could not be made at all).
//
//   bus_bench [--only latency,throughput,startup,rss,load] [--sizes 0,1004] [--rounds N] ...
//   (bus_bench --help for every option; bench/run.sh sets the environment)
//
// Latency: bench.ping sends one Ping, bench.pong sends it back, ping records the round trip with
// the host clock (realtime) and sends the next at once -- the scheme of `ddsperf ping`/`pong`.
// One-way = round trip / 2, for beckon and for ddsperf alike. ddsperf prints one-way figures
// (it records (t_receive - t_send) / 2 of each round trip); the program checks that from
// ddsperf's own output (2 x mean x cnt = the 1 s interval) and prints the check.
// Sizes: a Ping is uint64 seq + int64 sent_ns + sequence<octet> payload, 20 + payload bytes of
// CDR; ddsperf's KS topic is uint32 seq + uint32 keyval + sequence<octet>, and `size S` means
// S bytes of CDR. So payload P is compared with `ddsperf ping size 20+P`.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "beckon/cli/cli.hpp"
#include "beckon/host/config.hpp"
#include "beckon/host/registry.hpp"
#include "beckon/host/runtime.hpp"
#include "beckon/json.hpp"

extern char** environ;

namespace fs = std::filesystem;
using beckon::Json;
namespace host = beckon::host;

namespace {

#ifndef BECKON_BENCH_BECKON_EXE
#define BECKON_BENCH_BECKON_EXE "beckon"
#endif
#ifndef BECKON_BENCH_PLUGIN_DIR
#define BECKON_BENCH_PLUGIN_DIR ""
#endif
#ifndef BECKON_BENCH_SOURCE_DIR
#define BECKON_BENCH_SOURCE_DIR "."
#endif
#ifndef BECKON_BENCH_DDSPERF
#define BECKON_BENCH_DDSPERF "ddsperf"
#endif

constexpr double kInprocTargetUs = 20.0;   // median one-way, one process
constexpr double kCrossRatioTarget = 1.5;  // median one-way across processes / ddsperf's
constexpr double kStartupTargetMs = 200.0;
constexpr double kRssTargetMb = 60.0;

// `dispatch:` of the bench.ping and bench.pong instances (executor or inline), from --dispatch.
std::string g_dispatch = "executor";

struct Options {
  std::vector<std::string> only = {"latency", "throughput", "startup", "rss", "load"};
  std::vector<int> payloads = {0, 1004};
  int rounds = 1;
  int warmup = 2000;
  int count = 50000;
  int tput_count = 200000;
  std::vector<double> tput_rates = {0, 10000, 30000, 100000};  // 0: as fast as possible
  double tput_seconds = 2;
  double ddsperf_s = 6;
  int domain = 42;
  int startup_runs = 10;
  int startup_instances = 20;
  double rss_duration = 3;
  double demo_duration = 20;
  std::string beckon = BECKON_BENCH_BECKON_EXE;
  std::string plugins = BECKON_BENCH_PLUGIN_DIR;
  std::string ddsperf = BECKON_BENCH_DDSPERF;
  std::string rss_config;  // default: configs/demo.yaml when it exists
  std::string baseline_beckon;  // load: an older beckon to compare with, in the same run
  int load_runs = 5;
  std::string rss_args;    // extra arguments for `beckon run CONFIG`
  std::string markdown;    // write the summary table here too
  std::string qos;         // per-topic QoS override for bench/ping and bench/pong (config syntax)
  bool keep = false;
  std::string command_line;
};

// --- small helpers -----------------------------------------------------------------------------
std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::trunc);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

std::optional<Json> read_json(const fs::path& p) {
  const std::string text = read_text(p);
  if (text.empty()) return std::nullopt;
  try {
    return beckon::json::parse(text);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

double num(const Json& j, std::string_view key) {
  const Json* v = beckon::json::find(j, key);
  return v && v->is_number() ? beckon::json::to_double(*v) : std::nan("");
}

std::string fmt(double v, int precision = 1) {
  if (std::isnan(v)) return "n/a";
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

std::string loadavg() {
  std::string s = read_text("/proc/loadavg");
  if (auto sp = s.find(' ', s.find(' ', s.find(' ') + 1) + 1); sp != std::string::npos) s.resize(sp);
  return s;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string quote(const std::string& s) { return "\"" + s + "\""; }

// --- summary -----------------------------------------------------------------------------------
struct Row {
  std::string figure, measured, target, verdict, command;
};
std::vector<Row> g_rows;

void section(const std::string& title) {
  std::cout << "\n=== " << title << "   (load average " << loadavg() << ")\n" << std::flush;
}

// --- child processes ---------------------------------------------------------------------------
struct Child {
  pid_t pid = -1;
  fs::path out;
  std::string command;
};

// env: extra NAME=VALUE entries (replacing inherited ones); unset: names to drop.
Child spawn(const std::vector<std::string>& argv, const fs::path& out, const std::vector<std::string>& env = {},
            const std::vector<std::string>& unset = {}) {
  std::vector<std::string> envs;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('='));
    const bool replaced = std::any_of(env.begin(), env.end(), [&](const std::string& x) {
      return x.compare(0, name.size() + 1, name + "=") == 0;
    });
    if (!replaced && std::find(unset.begin(), unset.end(), name) == unset.end()) envs.push_back(entry);
  }
  envs.insert(envs.end(), env.begin(), env.end());
  std::vector<char*> envp, args;
  for (auto& e : envs) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_copy = argv;
  for (auto& a : argv_copy) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  Child c;
  c.out = out;
  for (const auto& a : argv) c.command += (c.command.empty() ? "" : " ") + a;
  const int rc = posix_spawnp(&c.pid, args[0], &fa, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return c;
}

bool alive(const Child& c) {
  int status = 0;
  return c.pid > 0 && waitpid(c.pid, &status, WNOHANG) == 0;
}

// Waits for the child; after sig (0: none) and grace seconds, SIGKILL. Returns the wait status.
int finish(Child& c, int sig, double grace_s) {
  if (c.pid <= 0) return -1;
  if (sig) kill(c.pid, sig);
  const std::int64_t deadline = steady_ns() + static_cast<std::int64_t>(grace_s * 1e9);
  int status = 0;
  while (true) {
    const pid_t r = waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid || r < 0) break;
    if (steady_ns() > deadline) {
      kill(c.pid, SIGKILL);
      waitpid(c.pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  c.pid = -1;
  return status;
}

// --- beckon runs -------------------------------------------------------------------------------
struct Bench {
  Options opt;
  fs::path tmp;
  host::Registry registry;
  int run_id = 0;

  fs::path file(const std::string& name) { return tmp / (std::to_string(++run_id) + "-" + name); }

  // bench_topics: the deployment uses bench/ping and bench/pong, so --qos applies.
  std::string header(const std::string& name, bool bench_topics = false) const {
    std::ostringstream y;
    y << "beckon: 1\nname: " << name << "\ndomain: " << opt.domain << "\nclock: realtime\nlinger: 0.3\n";
    if (bench_topics && !opt.qos.empty())
      y << "qos:\n  bench/ping: {" << opt.qos << "}\n  bench/pong: {" << opt.qos << "}\n";
    y << "instances:\n";
    return y.str();
  }

  static std::string ping_yaml(const std::string& name, const std::string& mode, int payload, int warmup,
                               long long count, const fs::path& results, const std::string& remap = "",
                               const std::string& extra = "") {
    std::ostringstream y;
    y << "  - name: " << name << "\n    plugin: bench.ping\n    params: {mode: " << mode << ", payload: " << payload
      << ", warmup: " << warmup << ", count: " << count << ", timeout: 60, results: " << quote(results.string())
      << extra << "}\n    dispatch: " << g_dispatch << "\n";
    if (!remap.empty()) y << "    remap: " << remap << "\n";
    return y.str();
  }

  static std::string pong_yaml(const std::string& name, bool echo, const fs::path& results,
                               const std::string& remap = "") {
    std::ostringstream y;
    y << "  - name: " << name << "\n    plugin: bench.pong\n    params: {echo: " << (echo ? "true" : "false")
      << ", results: " << quote(results.string()) << "}\n    dispatch: " << g_dispatch << "\n";
    if (!remap.empty()) y << "    remap: " << remap << "\n";
    return y.str();
  }

  // Loads and runs a deployment in this process until it winds down (or timeout_s).
  bool run_here(const fs::path& config, double timeout_s) {
    try {
      host::Deployment d = host::load_deployment(config, registry);
      host::Runtime::Options o;
      o.log_level = BECKON_LOG_WARN;
      host::Runtime rt(std::move(d), o);
      if (!rt.start()) {
        rt.stop();
        return false;
      }
      rt.run(timeout_s);
      rt.stop();
      return true;
    } catch (const host::ConfigError& e) {
      std::cerr << e.what();
    } catch (const std::exception& e) {
      std::cerr << "bus_bench: " << e.what() << "\n";
    }
    return false;
  }

  Child spawn_beckon(const fs::path& config, const std::string& tag, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv = {opt.beckon, "run", config.string(), "--log-level", "warn"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return spawn(argv, file(tag + ".out"), {"BECKON_PLUGIN_PATH=" + opt.plugins});
  }

  struct Latency {
    bool ok = false;
    double p50_rtt = NAN, p90_rtt = NAN, p99_rtt = NAN, mean_rtt = NAN, min_rtt = NAN;
    long long count = 0;
    double handshake_ms = NAN;
    std::string note;
  };

  static Latency latency_of(const std::optional<Json>& r) {
    Latency l;
    if (!r) {
      l.note = "no results";
      return l;
    }
    const Json* rtt = beckon::json::find(*r, "rtt");
    const Json* complete = beckon::json::find(*r, "complete");
    l.ok = rtt && complete && complete->is_boolean() && beckon::json::to_bool(*complete);
    if (rtt) {
      l.p50_rtt = num(*rtt, "p50_us");
      l.p90_rtt = num(*rtt, "p90_us");
      l.p99_rtt = num(*rtt, "p99_us");
      l.mean_rtt = num(*rtt, "mean_us");
      l.min_rtt = num(*rtt, "min_us");
      l.count = static_cast<long long>(num(*rtt, "count"));
    }
    l.handshake_ms = num(*r, "handshake_ms");
    if (const Json* p = beckon::json::find(*r, "problem"); p && p->is_string()) l.note = beckon::json::to_string(*p);
    return l;
  }

  Latency beckon_latency(bool cross, int payload) {
    const fs::path ping_res = file("ping.json"), pong_res = file("pong.json");
    Child pong;
    std::string y = header(cross ? "bench-latency-client" : "bench-latency-inproc", true);
    if (cross) {
      const fs::path pong_cfg = file("pong.yaml");
      write_text(pong_cfg, header("bench-pong", true) + pong_yaml("pong", true, pong_res));
      pong = spawn_beckon(pong_cfg, "pong");
    } else {
      y += pong_yaml("pong", true, pong_res);
    }
    y += ping_yaml("ping", "latency", payload, opt.warmup, opt.count, ping_res);
    const fs::path cfg = file("ping.yaml");
    write_text(cfg, y);
    const bool ran = run_here(cfg, 90);
    if (cross) {
      if (!alive(pong)) std::cerr << "bus_bench: the pong process ended early; see " << pong.out << "\n";
      finish(pong, SIGTERM, 5);
    }
    Latency l = latency_of(read_json(ping_res));
    if (!ran) l.ok = false;
    return l;
  }

  struct Throughput {
    bool ok = false;
    double sent = 0, received = 0, lost = 0, write_failures = 0;
    double send_rate = NAN, recv_rate = NAN;
  };

  // rate 0: count samples as fast as the writer takes them; else rate samples/s for tput_seconds.
  Throughput beckon_throughput(bool cross, int payload, double rate) {
    const fs::path ping_res = file("ping.json"), pong_res = file("pong.json");
    Child pong;
    std::string y = header(cross ? "bench-tput-client" : "bench-tput-inproc", true);
    if (cross) {
      const fs::path pong_cfg = file("pong.yaml");
      write_text(pong_cfg, header("bench-sink", true) + pong_yaml("sink", false, pong_res));
      pong = spawn_beckon(pong_cfg, "sink");
    } else {
      y += pong_yaml("sink", false, pong_res);
    }
    long long count = opt.tput_count;
    std::string extra;
    if (rate > 0) {
      // Smooth offered load: a small burst every >= 200 us.
      const int burst = std::max(1, static_cast<int>(std::lround(rate * 200e-6)));
      count = std::llround(rate * opt.tput_seconds);
      extra = ", rate: " + fmt(rate, 0) + ", burst: " + std::to_string(burst);
    }
    y += ping_yaml("source", "throughput", payload, 0, count, ping_res, "", extra);
    const fs::path cfg = file("source.yaml");
    write_text(cfg, y);
    const bool ran = run_here(cfg, 90);
    if (cross) {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let the sink drain
      finish(pong, SIGTERM, 5);
    }
    Throughput t;
    const auto pr = read_json(ping_res);
    const auto sr = read_json(pong_res);
    if (!pr || !sr) return t;
    t.sent = num(*pr, "sent");
    t.write_failures = num(*pr, "write_failures");
    t.received = num(*sr, "received");
    t.lost = t.sent - t.received;
    t.send_rate = t.sent / num(*pr, "run_s");
    const double span_s = (num(*sr, "last_ns") - num(*sr, "first_ns")) / 1e9;
    t.recv_rate = span_s > 0 ? t.received / span_s : NAN;
    const Json* complete = beckon::json::find(*pr, "complete");
    t.ok = ran && complete && complete->is_boolean() && beckon::json::to_bool(*complete);
    return t;
  }

  // --- ddsperf -------------------------------------------------------------------------------
  struct PerfLatency {
    bool ok = false;
    double p50 = NAN, p90 = NAN, p99 = NAN, mean = NAN;  // one-way, as ddsperf prints them
    double check = NAN;  // 2 x mean x cnt per 1 s interval: ~1.0 if the figures are RTT/2
    long long count = 0;
    std::string command;
  };

  std::vector<std::string> ddsperf_base() const {
    return {opt.ddsperf, "-i", std::to_string(opt.domain), "-D", fmt(opt.ddsperf_s, 0)};
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& a : v) s += (s.empty() ? "" : " ") + a;
    return s;
  }

  static PerfLatency parse_ping(const std::string& text) {
    static const std::regex re(
        R"(size (\d+) mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us 99% ([\d.]+)us max ([\d.]+)us cnt (\d+))");
    std::vector<double> p50, p90, p99, mean, check;
    long long count = 0;
    bool first = true;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
      const auto& m = *it;
      const double cnt = std::stod(m[8]);
      if (first || cnt < 100) {  // discovery interval / a partial last one
        first = false;
        continue;
      }
      mean.push_back(std::stod(m[2]));
      p50.push_back(std::stod(m[4]));
      p90.push_back(std::stod(m[5]));
      p99.push_back(std::stod(m[6]));
      check.push_back(2 * std::stod(m[2]) * 1e-6 * cnt);
      count += static_cast<long long>(cnt);
    }
    PerfLatency r;
    r.ok = !p50.empty();
    r.p50 = median(p50);
    r.p90 = median(p90);
    r.p99 = median(p99);
    r.mean = median(mean);
    r.check = median(check);
    r.count = count;
    return r;
  }

  // Cross-process: `ddsperf pong` in one process, `ddsperf ping size S` in another.
  PerfLatency ddsperf_latency(bool cross, int size, const std::string& trigger) {
    std::vector<std::string> ping = ddsperf_base();
    if (!cross) ping.push_back("-L");
    ping.insert(ping.end(), {"ping", "size", std::to_string(size)});
    if (!trigger.empty()) ping.push_back(trigger);
    Child pong;
    std::vector<std::string> pong_cmd = ddsperf_base();
    pong_cmd[4] = fmt(opt.ddsperf_s + 3, 0);
    pong_cmd.push_back("pong");
    if (!trigger.empty()) pong_cmd.push_back(trigger);
    if (cross) pong = spawn(pong_cmd, file("ddsperf-pong.out"));
    else ping.push_back("pong");  // one process answers its own pings (with -L)
    Child p = spawn(ping, file("ddsperf-ping.out"));
    finish(p, 0, opt.ddsperf_s + 10);
    if (cross) finish(pong, SIGINT, 3);
    PerfLatency r = parse_ping(read_text(p.out));
    r.command = cross ? join(pong_cmd) + " & " + join(ping) : join(ping);
    return r;
  }

  struct PerfThroughput {
    bool ok = false;
    double rate = NAN;  // samples/s, median of full intervals
    double total = 0, lost = 0;
    std::string command;
  };

  // keep_last 0: ddsperf's default (reliable keep-all); else -k N on both sides.
  PerfThroughput ddsperf_throughput(int size, int keep_last) {
    std::vector<std::string> sub = ddsperf_base();
    sub[4] = fmt(opt.ddsperf_s + 3, 0);
    std::vector<std::string> pub = ddsperf_base();
    if (keep_last > 0) {
      for (auto* v : {&sub, &pub}) v->insert(v->begin() + 1, {"-k", std::to_string(keep_last)});
    }
    sub.push_back("sub");
    pub.insert(pub.end(), {"pub", "size", std::to_string(size)});
    Child s = spawn(sub, file("ddsperf-sub.out"));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    Child p = spawn(pub, file("ddsperf-pub.out"));
    finish(p, 0, opt.ddsperf_s + 10);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    finish(s, SIGINT, 3);
    static const std::regex re(R"(size (\d+) total (\d+) lost (\d+) delta (\d+) lost (\d+) rate ([\d.]+) kS/s)");
    const std::string text = read_text(s.out);
    std::vector<double> rates;
    PerfThroughput r;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
      rates.push_back(std::stod((*it)[6]) * 1e3);
      r.total = std::stod((*it)[2]);
      r.lost = std::stod((*it)[3]);
    }
    // Full intervals only: not the first (discovery) nor the last (the publisher stopping).
    if (rates.size() > 2) rates = std::vector<double>(rates.begin() + 1, rates.end() - 1);
    r.ok = !rates.empty();
    r.rate = median(rates);
    r.command = join(sub) + " & " + join(pub);
    return r;
  }

  // --- sections ------------------------------------------------------------------------------
  void latency() {
    for (const int payload : opt.payloads) {
      const int size = 20 + payload;
      section("Latency, Ping payload " + std::to_string(payload) + " B = " + std::to_string(size) +
              " B of CDR; ddsperf `size " + std::to_string(size) + "`");
      std::vector<double> b_cross, b_in, d_cross, d_cross_ws, d_in, ratio_cross, ratio_cross_ws, ratio_in, checks;
      std::vector<double> b_cross_p99, b_in_p99, d_cross_p99, d_in_p99;
      PerfLatency last_dc, last_dcw, last_di;
      for (int round = 1; round <= opt.rounds; ++round) {
        // ddsperf and beckon back to back, so both see the same machine load.
        last_dc = ddsperf_latency(true, size, "");
        last_dcw = ddsperf_latency(true, size, "waitset");
        const Latency bc = beckon_latency(true, payload);
        last_di = ddsperf_latency(false, size, "");
        const Latency bi = beckon_latency(false, payload);
        std::cout << "round " << round << "/" << opt.rounds << "  (one-way = RTT/2, us)\n";
        std::cout << "  " << std::left << std::setw(44) << "run" << std::right << std::setw(9) << "p50"
                  << std::setw(9) << "p90" << std::setw(9) << "p99" << std::setw(9) << "mean" << std::setw(10)
                  << "samples" << "\n";
        auto line = [](const std::string& name, double p50, double p90, double p99, double mean, long long n,
                       const std::string& note) {
          std::cout << "  " << std::left << std::setw(44) << name << std::right << std::setw(9) << fmt(p50, 2)
                    << std::setw(9) << fmt(p90, 2) << std::setw(9) << fmt(p99, 2) << std::setw(9) << fmt(mean, 2)
                    << std::setw(10) << n << (note.empty() ? "" : "  " + note) << "\n";
        };
        line("ddsperf 2 processes, listener (default)", last_dc.p50, last_dc.p90, last_dc.p99, last_dc.mean,
             last_dc.count, last_dc.ok ? "" : "NO OUTPUT");
        line("ddsperf 2 processes, waitset", last_dcw.p50, last_dcw.p90, last_dcw.p99, last_dcw.mean,
             last_dcw.count, last_dcw.ok ? "" : "NO OUTPUT");
        line("beckon 2 processes (beckon run pong.yaml)", bc.p50_rtt / 2, bc.p90_rtt / 2, bc.p99_rtt / 2,
             bc.mean_rtt / 2, bc.count,
             (bc.ok ? "" : "INCOMPLETE " + bc.note) + " handshake " + fmt(bc.handshake_ms, 0) + " ms");
        line("ddsperf 1 process (-L, waitset)", last_di.p50, last_di.p90, last_di.p99, last_di.mean, last_di.count,
             last_di.ok ? "" : "NO OUTPUT");
        line("beckon 1 process (host::Runtime, 2 instances)", bi.p50_rtt / 2, bi.p90_rtt / 2, bi.p99_rtt / 2,
             bi.mean_rtt / 2, bi.count, bi.ok ? "" : "INCOMPLETE " + bi.note);
        std::cout << "  beckon round trips (us): 2 processes p50 " << fmt(bc.p50_rtt, 2) << " min "
                  << fmt(bc.min_rtt, 2) << "; 1 process p50 " << fmt(bi.p50_rtt, 2) << " min "
                  << fmt(bi.min_rtt, 2) << "\n";
        if (last_dc.ok) checks.push_back(last_dc.check);
        if (last_dc.ok && bc.ok) {
          b_cross.push_back(bc.p50_rtt / 2);
          b_cross_p99.push_back(bc.p99_rtt / 2);
          d_cross.push_back(last_dc.p50);
          d_cross_p99.push_back(last_dc.p99);
          ratio_cross.push_back(bc.p50_rtt / 2 / last_dc.p50);
        }
        if (last_dcw.ok) d_cross_ws.push_back(last_dcw.p50);
        if (last_dcw.ok && bc.ok) ratio_cross_ws.push_back(bc.p50_rtt / 2 / last_dcw.p50);
        if (bi.ok) {
          b_in.push_back(bi.p50_rtt / 2);
          b_in_p99.push_back(bi.p99_rtt / 2);
        }
        if (last_di.ok) {
          d_in.push_back(last_di.p50);
          d_in_p99.push_back(last_di.p99);
        }
        if (bi.ok && last_di.ok) ratio_in.push_back(bi.p50_rtt / 2 / last_di.p50);
      }
      std::cout << "  ddsperf self-check: 2 x mean x cnt = " << fmt(median(checks), 3)
                << " s per 1 s interval -> ddsperf's figures are "
                << (std::fabs(median(checks) - 1) < 0.1 ? "one-way (half the round trip)" : "NOT one-way: check!")
                << "\n";
      const std::string sz = std::to_string(size) + " B";
      const std::string rounds = opt.rounds > 1 ? " (median of " + std::to_string(opt.rounds) + " rounds)" : "";
      const double rc = median(ratio_cross);
      const double bin = median(b_in);
      std::cout << "  -> 2 processes: beckon p50 one-way " << fmt(median(b_cross), 2) << " us vs ddsperf "
                << fmt(median(d_cross), 2) << " us: ratio " << fmt(rc, 2) << " (target <= " << kCrossRatioTarget
                << ") " << (rc <= kCrossRatioTarget ? "MET" : "NOT MET") << rounds << "\n"
                << "                   vs ddsperf in waitset mode (a thread hand-off per hop, as beckon's executor) "
                << fmt(median(d_cross_ws), 2) << " us: ratio " << fmt(median(ratio_cross_ws), 2) << "\n"
                << "  -> 1 process:   beckon p50 one-way " << fmt(bin, 2) << " us (target <= " << kInprocTargetUs
                << " us) " << (bin <= kInprocTargetUs ? "MET" : "NOT MET") << "; ddsperf -L " << fmt(median(d_in), 2)
                << " us, ratio " << fmt(median(ratio_in), 2) << rounds << "\n";
      g_rows.push_back({"one-way latency p50, 2 processes, " + sz + " (beckon)", fmt(median(b_cross), 1) + " us",
                        "<= 1.5 x ddsperf", "x" + fmt(rc, 2) + " of ddsperf: " + (rc <= kCrossRatioTarget ? "met" : "NOT met") +
                            "; x" + fmt(median(ratio_cross_ws), 2) + " of ddsperf waitset",
                        "bus_bench --only latency: `beckon run pong.yaml` + bench.ping in bus_bench"});
      g_rows.push_back({"one-way latency p50, 2 processes, " + sz + " (ddsperf, listener)",
                        fmt(median(d_cross), 1) + " us", "reference", "waitset mode: " + fmt(median(d_cross_ws), 1) + " us",
                        "`" + last_dc.command + "`"});
      g_rows.push_back({"one-way latency p99, 2 processes, " + sz, fmt(median(b_cross_p99), 1) + " us (ddsperf " +
                                                                      fmt(median(d_cross_p99), 1) + " us)",
                        "-", "x" + fmt(median(b_cross_p99) / median(d_cross_p99), 2), "as above"});
      g_rows.push_back({"one-way latency p50, 1 process, " + sz + " (beckon)", fmt(bin, 1) + " us",
                        "<= 20 us", std::string(bin <= kInprocTargetUs ? "met" : "NOT met") + "; x" +
                                        fmt(median(ratio_in), 2) + " of ddsperf -L (" + fmt(median(d_in), 1) + " us)",
                        "bus_bench --only latency: host::Runtime with bench.pong + bench.ping; `" + last_di.command + "`"});
      g_rows.push_back({"one-way latency p99, 1 process, " + sz, fmt(median(b_in_p99), 1) + " us (ddsperf -L " +
                                                                     fmt(median(d_in_p99), 1) + " us)",
                        "-", "-", "as above"});
    }
  }

  void throughput() {
    for (const int payload : opt.payloads) {
      const int size = 20 + payload;
      section("Throughput, " + std::to_string(size) + " B samples, ping -> pong (echo off), reliable keep-last 10;\n" +
              "    full speed = " + std::to_string(opt.tput_count) + " samples as fast as the writer takes them; " +
              "fixed rates for " + fmt(opt.tput_seconds, 0) + " s each. lost = sent - received (overwritten in the\n" +
              "    sink's keep-last-10 history while its executor was behind)");
      const PerfThroughput d = ddsperf_throughput(size, 0);
      const PerfThroughput d10 = ddsperf_throughput(size, 10);
      std::cout << "  " << std::left << std::setw(34) << "run" << std::right << std::setw(10) << "offered/s"
                << std::setw(12) << "sent/s" << std::setw(13) << "received/s" << std::setw(10) << "sent"
                << std::setw(10) << "received" << std::setw(9) << "lost" << std::setw(8) << "lost%" << "\n";
      auto line = [](const std::string& name, double rate, const Throughput& t) {
        std::cout << "  " << std::left << std::setw(34) << name << std::right << std::setw(10)
                  << (rate > 0 ? fmt(rate, 0) : "max") << std::setw(12) << fmt(t.send_rate, 0) << std::setw(13)
                  << fmt(t.recv_rate, 0) << std::setw(10) << fmt(t.sent, 0) << std::setw(10) << fmt(t.received, 0)
                  << std::setw(9) << fmt(t.lost, 0) << std::setw(8) << fmt(100 * t.lost / t.sent, 2)
                  << (t.ok ? "" : "  INCOMPLETE") << "\n";
      };
      const std::string sz = std::to_string(size) + " B";
      for (const bool cross : {true, false}) {
        const std::string name = cross ? "beckon 2 processes" : "beckon 1 process";
        Throughput full;
        double best_clean = NAN;  // highest fixed rate with <= 0.1 % lost
        for (const double rate : opt.tput_rates) {
          const Throughput t = beckon_throughput(cross, payload, rate);
          line(name, rate, t);
          if (rate <= 0) full = t;
          else if (t.ok && t.lost <= 0.001 * t.sent && (std::isnan(best_clean) || rate > best_clean)) best_clean = rate;
        }
        std::string figure = fmt(full.recv_rate / 1e3, 1) + " k/s received at full speed (" +
                             fmt(full.send_rate / 1e3, 1) + " k/s sent, " + fmt(100 * full.lost / full.sent, 1) + " % lost)";
        g_rows.push_back({"throughput, " + std::string(cross ? "2 processes, " : "1 process, ") + sz, figure,
                          "(figure only)",
                          "highest swept rate with <= 0.1 % lost: " +
                              (std::isnan(best_clean) ? std::string("none") : fmt(best_clean / 1e3, 0) + " k/s") +
                              (cross ? "; ddsperf pub/sub " + fmt(d.rate / 1e3, 1) + " k/s, lost " + fmt(d.lost, 0) +
                                           " (keep-all), " + fmt(d10.rate / 1e3, 1) + " k/s, lost " +
                                           fmt(100 * d10.lost / std::max(1.0, d10.total + d10.lost), 1) + " % (-k 10)"
                                     : ""),
                          "bus_bench --only throughput" +
                              std::string(cross ? "; `" + d.command + "`; `" + d10.command + "`" : "")});
      }
      std::cout << "  " << std::left << std::setw(34) << "ddsperf pub/sub 2 processes" << std::right << std::setw(10)
                << "max" << std::setw(12) << "-" << std::setw(13) << fmt(d.rate, 0) << std::setw(10) << "-"
                << std::setw(10) << fmt(d.total, 0) << std::setw(9) << fmt(d.lost, 0) << std::setw(8) << "-"
                << (d.ok ? "" : "  NO OUTPUT") << "  (reliable keep-all: the writer waits for the reader)\n";
      std::cout << "  " << std::left << std::setw(34) << "ddsperf -k 10 pub/sub 2 processes" << std::right
                << std::setw(10) << "max" << std::setw(12) << "-" << std::setw(13) << fmt(d10.rate, 0) << std::setw(10)
                << "-" << std::setw(10) << fmt(d10.total, 0) << std::setw(9) << fmt(d10.lost, 0) << std::setw(8)
                << fmt(100 * d10.lost / std::max(1.0, d10.total + d10.lost), 2) << (d10.ok ? "" : "  NO OUTPUT")
                << "  (reliable keep-last 10, as beckon)\n";
    }
  }

  void startup() {
    const int n = opt.startup_instances;
    section("Start-up: host::Runtime construction -> all " + std::to_string(n) + " instances active, " +
            std::to_string(opt.startup_runs) + " runs");
    std::string y = header("bench-startup");
    for (int i = 0; i < n; ++i) {
      const std::string k = std::to_string(i / 2);
      const std::string remap = "{in: bench/ping/" + k + ", out: bench/pong/" + k + "}";
      const std::string remap_ping = "{out: bench/ping/" + k + ", in: bench/pong/" + k + "}";
      if (i % 2 == 0) y += pong_yaml("pong" + k, true, "", remap);
      else y += ping_yaml("ping" + k, "idle", 0, 0, 1, "", remap_ping);
    }
    const fs::path cfg = file("startup.yaml");
    write_text(cfg, y);
    const std::int64_t l0 = steady_ns();
    host::Deployment deployment = host::load_deployment(cfg, registry);
    const double load_ms = (steady_ns() - l0) / 1e6;
    std::vector<double> start_ms, stop_ms;
    bool all_active = true;
    for (int run = 0; run < opt.startup_runs; ++run) {
      host::Runtime::Options o;
      o.log_level = BECKON_LOG_WARN;
      const std::int64_t t0 = steady_ns();
      auto rt = std::make_unique<host::Runtime>(deployment, o);
      const bool ok = rt->start();
      const std::int64_t t1 = steady_ns();
      for (const auto& s : rt->status()) all_active &= s.state == host::State::active;
      all_active &= ok && static_cast<int>(rt->status().size()) == n;
      rt->stop();
      rt.reset();
      stop_ms.push_back((steady_ns() - t1) / 1e6);
      start_ms.push_back((t1 - t0) / 1e6);
    }
    std::cout << "  runs (ms):";
    for (double v : start_ms) std::cout << " " << fmt(v, 1);
    const double med = median(start_ms);
    std::cout << "\n  median " << fmt(med, 1) << " ms, min " << fmt(*std::min_element(start_ms.begin(), start_ms.end()), 1)
              << ", max " << fmt(*std::max_element(start_ms.begin(), start_ms.end()), 1) << " (target <= "
              << kStartupTargetMs << " ms) " << (med <= kStartupTargetMs && all_active ? "MET" : "NOT MET")
              << (all_active ? "" : "  (not all instances became active!)") << "\n"
              << "  config load with validation (once): " << fmt(load_ms, 1) << " ms; stop + teardown median "
              << fmt(median(stop_ms), 1) << " ms\n";
    // The whole CLI, as a user sees it: exec, plugin scan, config, start, stop, exit.
    std::vector<double> cli_ms;
    for (int run = 0; run < 5; ++run) {
      const std::int64_t t0 = steady_ns();
      Child c = spawn_beckon(cfg, "startup-cli", {"--duration", "0"});
      const int status = finish(c, 0, 30);
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0) cli_ms.push_back((steady_ns() - t0) / 1e6);
    }
    std::cout << "  `beckon run startup.yaml --duration 0` exec to exit, median of " << cli_ms.size() << ": "
              << fmt(median(cli_ms), 1) << " ms (includes plugin scan, stop and DDS teardown)\n";
    g_rows.push_back({"start-up, Runtime construction to " + std::to_string(n) + " instances active",
                      fmt(med, 1) + " ms (median of " + std::to_string(opt.startup_runs) + ")", "<= 200 ms",
                      med <= kStartupTargetMs && all_active ? "met" : "NOT met",
                      "bus_bench --only startup (10 bench.pong + 10 bench.ping idle)"});
    g_rows.push_back({"whole CLI run, exec to exit, same " + std::to_string(n) + " instances",
                      fmt(median(cli_ms), 1) + " ms", "(figure only)", "-",
                      "`beckon run startup.yaml --duration 0` (BECKON_PLUGIN_PATH=bench-plugins)"});
  }

  struct Memory {
    double hwm_mb = NAN, rss_mb = NAN;
    int threads = 0;
    int status = 0;
  };

  static std::optional<Memory> read_status(pid_t pid) {
    std::ifstream f("/proc/" + std::to_string(pid) + "/status");
    if (!f) return std::nullopt;
    Memory m;
    bool any = false;
    for (std::string line; std::getline(f, line);) {
      auto kb = [&](const char* key) {
        return line.rfind(key, 0) == 0 ? std::strtod(line.c_str() + std::strlen(key), nullptr) / 1024.0 : NAN;
      };
      if (double v = kb("VmHWM:"); !std::isnan(v)) m.hwm_mb = v, any = true;
      if (double v = kb("VmRSS:"); !std::isnan(v)) m.rss_mb = v;
      if (line.rfind("Threads:", 0) == 0) m.threads = std::atoi(line.c_str() + 8);
    }
    return any ? std::optional<Memory>(m) : std::nullopt;  // a zombie has no VmHWM any more
  }

  // Polls VmHWM (peak RSS of the process after exec) every 5 ms until the process exits. (Not
  // wait4's ru_maxrss: for a spawned child it also counts the parent's pages before exec.)
  Memory measure(const std::vector<std::string>& argv, const std::vector<std::string>& env,
                 const std::vector<std::string>& unset, const std::string& tag,
                 std::chrono::microseconds poll = std::chrono::milliseconds(5)) {
    Child c = spawn(argv, file(tag + ".out"), env, unset);
    Memory peak;
    const std::int64_t deadline =
        steady_ns() + static_cast<std::int64_t>((std::max(opt.rss_duration, opt.demo_duration) + 30) * 1e9);
    while (steady_ns() < deadline) {
      if (auto m = read_status(c.pid)) {
        if (std::isnan(peak.hwm_mb) || m->hwm_mb >= peak.hwm_mb) peak.hwm_mb = m->hwm_mb;
        peak.rss_mb = m->rss_mb;
        peak.threads = std::max(peak.threads, m->threads);
      }
      int status = 0;
      if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
        c.pid = -1;
        peak.status = status;
        break;
      }
      std::this_thread::sleep_for(poll);
    }
    if (c.pid > 0) peak.status = finish(c, SIGTERM, 5);
    return peak;
  }

  // The shared objects a run initialises (the dynamic loader's own count: LD_DEBUG=files prints
  // one "calling init" line per object, the dlopened plugins and their dependencies included).
  int shared_objects(const std::vector<std::string>& argv, std::vector<std::string> env,
                     const std::vector<std::string>& unset, const std::string& tag) {
    const fs::path out = file(tag + ".ld");
    env.push_back("LD_DEBUG=files");
    Child c = spawn(argv, out, env, unset);
    finish(c, 0, 60);
    std::ifstream in(out);
    int n = 0;
    for (std::string line; std::getline(in, line);) n += line.find("calling init:") != std::string::npos ? 1 : 0;
    return n;
  }

  // What a deployment costs to load: the demo run for no time at all (exec, plugin lookup, config,
  // start, stop, exit), each variant run in turn so that a noisy machine slows all of them alike.
  // Variants: an older beckon if given (it loads every library on its search path), this beckon
  // with a cold registry cache (it indexes every library once, and writes the cache), and with a
  // warm one (it loads only the libraries of the types the config names).
  void load() {
    section("Loading: `beckon run configs/demo.yaml --clock replay --duration 0`, " +
            std::to_string(opt.load_runs) + " runs of each variant, interleaved");
    const fs::path demo = fs::path(BECKON_BENCH_SOURCE_DIR) / "configs/demo.yaml";
    struct Variant {
      std::string name, beckon;
      bool cold_cache;
      std::vector<double> ms, peak_mb;
      int objects = 0, failures = 0;
    };
    std::vector<Variant> variants;
    if (!opt.baseline_beckon.empty()) variants.push_back({"baseline " + opt.baseline_beckon, opt.baseline_beckon, true, {}, {}});
    variants.push_back({"this beckon, cold registry cache", opt.beckon, true, {}, {}});
    variants.push_back({"this beckon, warm registry cache", opt.beckon, false, {}, {}});
    const fs::path warm_cache = tmp / "registry-warm.json";
    // Each beckon finds its own build's plugins; the bench plugins stay out of the search path.
    const std::vector<std::string> unset = {"BECKON_PLUGIN_PATH"};
    auto env_for = [&](const Variant& v, int run) {
      const fs::path cache = v.cold_cache ? tmp / ("registry-cold-" + std::to_string(run) + ".json") : warm_cache;
      return std::vector<std::string>{"ROS_DOMAIN_ID=" + std::to_string(opt.domain), "BECKON_REGISTRY=" + cache.string()};
    };
    auto argv_for = [&](const Variant& v) {
      return std::vector<std::string>{v.beckon, "run", demo.string(), "--clock", "replay", "--duration", "0"};
    };
    // The warm cache is written by one run before the measured ones.
    Child first = spawn(argv_for(variants.back()), file("load-warmup.out"), env_for(variants.back(), 0), unset);
    finish(first, 0, 60);
    for (int run = 1; run <= opt.load_runs; ++run)
      for (Variant& v : variants) {
        const std::int64_t t0 = steady_ns();
        const Memory m = measure(argv_for(v), env_for(v, run), unset, "load", std::chrono::microseconds(500));
        const double ms = (steady_ns() - t0) / 1e6;
        if (!WIFEXITED(m.status) || WEXITSTATUS(m.status) != 0) {
          ++v.failures;
          continue;
        }
        v.ms.push_back(ms);
        v.peak_mb.push_back(m.hwm_mb);
      }
    for (Variant& v : variants) v.objects = shared_objects(argv_for(v), env_for(v, 0), unset, "load-objects");
    const Variant& base = variants.front();
    const double base_ms = median(base.ms), base_mb = median(base.peak_mb);
    std::cout << "  " << std::left << std::setw(52) << "variant" << std::right << std::setw(10) << "exec-exit"
              << std::setw(10) << "ratio" << std::setw(11) << "peak RSS" << std::setw(8) << "ratio" << std::setw(9)
              << "objects" << "\n";
    for (const Variant& v : variants) {
      const double ms = median(v.ms), mb = median(v.peak_mb);
      std::cout << "  " << std::left << std::setw(52) << v.name << std::right << std::setw(7) << fmt(ms, 1) << " ms"
                << std::setw(10) << fmt(ms / base_ms, 2) << std::setw(7) << fmt(mb, 1) << " MiB" << std::setw(8)
                << fmt(mb / base_mb, 2) << std::setw(9) << v.objects
                << (v.failures ? "  (" + std::to_string(v.failures) + " runs failed)" : "") << "\n";
      g_rows.push_back({"demo load, " + v.name, fmt(ms, 1) + " ms, " + fmt(mb, 1) + " MiB, " + std::to_string(v.objects) +
                            " objects", "(figure only)", fmt(ms / base_ms, 2) + "x time, " + fmt(mb / base_mb, 2) + "x RSS",
                        "bus_bench --only load (median of " + std::to_string(v.ms.size()) + ", VmHWM polled every 0.5 ms)"});
    }
    std::cout << "  ratios against the first row; exec-exit and peak RSS are medians, objects is the\n"
              << "  dynamic loader's count of shared objects initialised (LD_DEBUG=files), one run each.\n";
  }

  void rss() {
    section("Resident memory (peak RSS = VmHWM of the beckon process)");
    fs::path demo = opt.rss_config.empty() ? fs::path(BECKON_BENCH_SOURCE_DIR) / "configs/demo.yaml" : fs::path(opt.rss_config);
    const bool have_demo = fs::exists(demo);
    auto report = [&](const std::string& what, std::vector<std::string> argv, const Memory& m,
                      const std::vector<std::string>& env = {}) {
      argv.insert(argv.begin(), env.begin(), env.end());  // for display: NAME=VALUE beckon run ...
      const bool ran = WIFEXITED(m.status) && WEXITSTATUS(m.status) == 0;
      std::cout << "  " << what << ": peak " << fmt(m.hwm_mb, 1) << " MB, last RSS " << fmt(m.rss_mb, 1)
                << " MB, threads " << m.threads << ", exit "
                << (WIFEXITED(m.status) ? std::to_string(WEXITSTATUS(m.status)) : "signal") << "  (target <= "
                << kRssTargetMb << " MB) " << (ran && m.hwm_mb <= kRssTargetMb ? "MET" : ran ? "NOT MET" : "RUN FAILED")
                << "\n    " << join(argv) << "\n";
      g_rows.push_back({"peak RSS, " + what, fmt(m.hwm_mb, 1) + " MB", "<= 60 MB",
                        ran ? (m.hwm_mb <= kRssTargetMb ? "met" : "NOT met") : "run failed (exit " + std::to_string(WEXITSTATUS(m.status)) + ")",
                        "`" + join(argv) + "` (VmHWM polled every 5 ms)"});
    };
    if (have_demo) {
      // The demo's plugins come from the normal search path; the bench plugins stay out of it.
      std::vector<std::string> unset;
      if (const char* pp = std::getenv("BECKON_PLUGIN_PATH"); pp && opt.plugins == pp) unset.push_back("BECKON_PLUGIN_PATH");
      std::vector<std::string> extra = split(opt.rss_args, ' ');
      // ROS_DOMAIN_ID: the demo's domain is ${ROS_DOMAIN_ID:-0}; keep it on the bench domain.
      const std::vector<std::string> env = {"ROS_DOMAIN_ID=" + std::to_string(opt.domain)};
      std::vector<std::string> rt = {opt.beckon, "run", demo.string(), "--duration", fmt(opt.demo_duration, 0)};
      rt.insert(rt.end(), extra.begin(), extra.end());
      report(demo.filename().string() + " realtime", rt, measure(rt, env, unset, "demo-realtime"), env);
      std::vector<std::string> rp = {opt.beckon, "run", demo.string(), "--clock", "replay", "--duration",
                                     fmt(opt.demo_duration, 0)};
      rp.insert(rp.end(), extra.begin(), extra.end());
      report(demo.filename().string() + " replay", rp, measure(rp, env, unset, "demo-replay"), env);
    } else {
      std::cout << "  " << demo << " does not exist (yet): measuring a bench deployment of the same shape\n"
                << "  instead (3 instances; pings flowing). Point --rss-config at the demo when it is there.\n";
    }
    // A stand-in (or a comparison): 3 bench instances, one round trip after another throughout.
    const fs::path cfg = file("rss-bench.yaml");
    write_text(cfg, header("bench-rss") + pong_yaml("pong", true, "") +
                        ping_yaml("ping", "latency", 1004, 0, 1000000000, "") +
                        pong_yaml("spare", true, "", "{in: bench/spare/in, out: bench/spare/out}"));
    std::vector<std::string> argv = {opt.beckon, "run", cfg.string(), "--log-level", "warn", "--duration",
                                     fmt(opt.rss_duration, 0)};
    const std::vector<std::string> env = {"BECKON_PLUGIN_PATH=" + opt.plugins};
    report("bench deployment (bench.ping + 2 bench.pong, 1 KiB pings) realtime", argv,
           measure(argv, env, {}, "rss-bench"), env);
  }

  void summary() {
    section("Summary");
    std::ostringstream md;
    md << "| figure | measured | target | ratio / verdict | command |\n|---|---|---|---|---|\n";
    for (const Row& r : g_rows) {
      std::cout << "  " << std::left << std::setw(62) << r.figure << " " << std::setw(36) << r.measured << " "
                << std::setw(18) << r.target << " " << r.verdict << "\n";
      md << "| " << r.figure << " | " << r.measured << " | " << r.target << " | " << r.verdict << " | " << r.command
         << " |\n";
    }
    std::cout << "  command: " << opt.command_line << "\n";
    if (!opt.markdown.empty()) {
      write_text(opt.markdown, md.str());
      std::cout << "  Markdown table written to " << opt.markdown << "\n";
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 0; i < argc; ++i) opt.command_line += (i ? " " : "") + std::string(argv[i]);
  namespace cli = beckon::cli;
  cli::Command app(
      "bus_bench", "[options]",
      "Bus latency and throughput (one process and two) next to ddsperf, host start-up and\n"
      "resident memory, and what a deployment costs to load. Prints figures next to their\n"
      "targets; asserts nothing (bench/run.sh sets the environment).");
  app.add_option("--only", opt.only, "any of latency,throughput,startup,rss,load")
      ->type_name("LIST")
      ->delimiter(',')
      ->check(CLI::IsMember({"latency", "throughput", "startup", "rss", "load"}).description(""));
  app.add_option("--dispatch", g_dispatch,
                 "dispatch of the ping and pong instances: executor or inline")
      ->type_name("MODE")
      ->check(CLI::IsMember({"executor", "inline"}).description(""));
  app.add_option("--sizes", opt.payloads,
                 "Ping payload octets, comma-separated (default 0,1004 = 20 B and 1 KiB\n"
                 "of CDR; ddsperf runs with size 20+P)")
      ->type_name("LIST")
      ->delimiter(',')
      ->check(cli::at_least(0));
  app.add_option("--rounds", opt.rounds, "repeat each latency comparison N times, report medians")
      ->type_name("N")
      ->check(cli::at_least(1));
  app.add_option("--warmup", opt.warmup, "latency: round trips discarded per run")
      ->type_name("N")
      ->check(cli::at_least(0));
  app.add_option("--count", opt.count, "latency: round trips recorded per run")
      ->type_name("N")
      ->check(cli::at_least(1));
  app.add_option("--tput-count", opt.tput_count, "throughput at full speed: samples sent per run")
      ->type_name("N")
      ->check(cli::at_least(1));
  app.add_option("--tput-rates", opt.tput_rates,
                 "offered rates in samples/s, comma-separated, 0 = as fast as possible")
      ->type_name("LIST")
      ->delimiter(',')
      ->check(cli::at_least(0));
  app.add_option("--tput-seconds", opt.tput_seconds, "length of each fixed-rate run")
      ->type_name("S")
      ->check(cli::kFinite);
  app.add_option("--ddsperf-seconds", opt.ddsperf_s,
                 "duration of each ddsperf run (the first interval is skipped)")
      ->type_name("S")
      ->check(cli::kFinite);
  app.add_option("--domain", opt.domain,
                 "DDS domain for every run (away from the default domain 0)")
      ->type_name("D")
      ->check(cli::between(0, 232));
  app.add_option("--startup-runs", opt.startup_runs, "start-up repetitions")
      ->type_name("N")
      ->check(cli::at_least(1));
  app.add_option("--startup-instances", opt.startup_instances,
                 "instances in the start-up deployment")
      ->type_name("N")
      ->check(cli::at_least(2));
  app.add_option("--rss-config", opt.rss_config,
                 "deployment whose memory is measured (default configs/demo.yaml if\n"
                 "present, else a bench deployment)")
      ->type_name("FILE");
  app.add_option("--rss-args", opt.rss_args, "adds arguments to beckon run (--rss-args \"ARGS\")")
      ->type_name("ARGS");
  app.add_option("--rss-duration", opt.rss_duration,
                 "realtime run length of the bench deployment's memory figure")
      ->type_name("S")
      ->check(cli::kFinite);
  app.add_option("--demo-duration", opt.demo_duration,
                 "--duration cap for the demo's realtime run (it stops by itself)")
      ->type_name("S")
      ->check(cli::kFinite);
  app.add_option("--baseline-beckon", opt.baseline_beckon,
                 "load: an older beckon (its own build's plugins) measured beside this one")
      ->type_name("PATH");
  app.add_option("--load-runs", opt.load_runs,
                 "load: runs of each variant, interleaved (medians reported)")
      ->type_name("N")
      ->check(cli::at_least(1));
  app.add_option("--beckon", opt.beckon, "the beckon executable (default from the build)")
      ->type_name("PATH");
  app.add_option("--plugins", opt.plugins, "the bench plugin directory (default from the build)")
      ->type_name("DIR");
  app.add_option("--ddsperf", opt.ddsperf, "the ddsperf executable (default from the build)")
      ->type_name("PATH");
  app.add_option("--qos", opt.qos,
                 "override the QoS of bench/ping and bench/pong in the latency and\n"
                 "throughput runs, in config syntax, e.g. --qos \"lifespan_ms: 0\"\n"
                 "(default: Qos::command)")
      ->type_name("SETTINGS");
  app.add_option("--markdown", opt.markdown, "also write the summary table as Markdown")
      ->type_name("FILE");
  app.add_flag("--keep", opt.keep,
               "keep the temporary directory (configs, results, ddsperf output)");
  // --rss-args takes arguments for beckon run, which start with "--": CLI11 would read such a
  // value as an option, so "--rss-args ARGS" is handed to it as "--rss-args=ARGS".
  std::vector<std::string> args(argv, argv + argc);
  for (std::size_t i = 1; i + 1 < args.size(); ++i)
    if (args[i] == "--rss-args") {
      args[i] += "=" + args[i + 1];
      args.erase(args.begin() + static_cast<std::ptrdiff_t>(i) + 1);
    }
  std::vector<const char*> args_c;
  for (const std::string& a : args) args_c.push_back(a.c_str());
  if (const auto done = cli::parse(app, static_cast<int>(args_c.size()), args_c.data()))
    return *done;

  // Traffic stays on loopback: without a configuration, use the repository's loopback file.
  if (!std::getenv("CYCLONEDDS_URI") || !*std::getenv("CYCLONEDDS_URI")) {
    const std::string uri = "file://" + (fs::path(BECKON_BENCH_SOURCE_DIR) / "tools/cyclonedds-loopback.xml").string();
    setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  }
  Bench b;
  b.opt = opt;
  char tmpl[] = "/tmp/beckon-bench-XXXXXX";
  if (!mkdtemp(tmpl)) {
    std::perror("mkdtemp");
    return 1;
  }
  b.tmp = tmpl;
  b.registry.scan({opt.plugins});
  for (const char* t : {"bench.ping", "bench.pong"})
    if (!b.registry.find(t)) {
      std::cerr << "bus_bench: plugin type " << t << " not found in " << opt.plugins << "\n";
      for (const auto& p : b.registry.problems()) std::cerr << "  " << p << "\n";
      return 1;
    }
  std::cout << "bus_bench: " << std::thread::hardware_concurrency() << " CPUs, load average " << loadavg()
            << "\n  CYCLONEDDS_URI=" << std::getenv("CYCLONEDDS_URI") << "\n  beckon " << opt.beckon
            << "\n  bench plugins " << opt.plugins << "\n  ddsperf " << opt.ddsperf << "\n  domain " << opt.domain
            << ", temporary files in " << b.tmp.string() << "\n"
            << "  QoS of the bench topics: Qos::command (reliable, keep-last 10, volatile, 1 s lifespan)"
            << (opt.qos.empty() ? "" : " overridden with {" + opt.qos + "}") << ";\n"
            << "  ddsperf ping/pong: reliable, keep-last 1; ddsperf pub/sub: reliable, keep-all.\n";
  auto want = [&](const char* s) { return std::find(opt.only.begin(), opt.only.end(), s) != opt.only.end(); };
  int rc = 0;
  try {
    if (want("latency")) b.latency();
    if (want("throughput")) b.throughput();
    if (want("startup")) b.startup();
    if (want("rss")) b.rss();
    if (want("load")) b.load();
  } catch (const std::exception& e) {
    std::cerr << "bus_bench: " << e.what() << "\n";
    rc = 1;
  }
  b.summary();
  if (!opt.keep) fs::remove_all(b.tmp);
  else std::cout << "  kept " << b.tmp.string() << "\n";
  return rc;
}
