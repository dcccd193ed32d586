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

#include "beckon/cli/cli.hpp"
#include "bench_support.hpp"

namespace fs = std::filesystem;

namespace {

using namespace beckon::bench;

#ifndef BECKON_BENCH_BECKON_EXE
#define BECKON_BENCH_BECKON_EXE "beckon"
#endif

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
  EchoBaseline echo_baseline(participant.get());

  // Up and matched: the backend reads commands and writes velocity, the echo answers.
  if (!matched(commands.get(), 2) || !matched(echo_baseline.writer(), 1)) {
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
    if (const auto ms = echo_baseline.round_trip_ms(i + 1)) echo_ms.push_back(*ms);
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
  // The child modes this program starts itself in (`--echo D`, `--source D L`, see bench_main)
  // are taken before CLI11 parses: internal, fixed argv, so they stay out of the options and help.
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() >= 2 && args[0] == "--echo") return echo_main(std::atoi(args[1].c_str()));
  if (args.size() >= 3 && args[0] == "--source")
    return source_main(std::atoi(args[1].c_str()), std::atoi(args[2].c_str()));
  namespace cli = beckon::cli;
  int trials = 200, kills = 10, lease_ms = 500, domain = 44;
  std::string beckon = BECKON_BENCH_BECKON_EXE;
  cli::Command app(
      "turtlebot_bench", "[--trials N] [--kills K] [--lease-ms L] [--domain D] [--beckon PATH]",
      "How fast backend.turtlebot, in its own beckon run process, stops the robot: on a stop\n"
      "command and when the command source dies. Prints figures next to their targets and a\n"
      "plain DDS baseline measured in the same run; asserts nothing.");
  app.add_option("--trials", trials, "stop-latency trials")
      ->type_name("N")
      ->check(cli::at_least(1));
  app.add_option("--kills", kills, "dead-source trials (the command source SIGKILLed)")
      ->type_name("K")
      ->check(cli::at_least(0));
  app.add_option("--lease-ms", lease_ms, "AUTOMATIC liveliness lease of the command source, ms")
      ->type_name("L")
      ->check(cli::at_least(10));
  app.add_option("--domain", domain, "DDS domain")->type_name("D")->check(cli::between(0, 232));
  app.add_option("--beckon", beckon, "the beckon executable (default from the build)")
      ->type_name("PATH");
  if (const auto done = cli::parse(app, argc, argv)) return *done;
  return bench_main(trials, kills, lease_ms, domain, beckon);
}
