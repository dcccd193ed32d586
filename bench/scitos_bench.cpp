// scitos_bench: how fast the Scitos deployment stops (issue 6: stop -> zero velocity on rt/cmd_vel
// within 20 ms p95). fusion.interpreter, backend.scitos and backend.navigation_sim (an open floor)
// run in their own `beckon run` process; this program writes understood sentences on beckon/intent
// as intent.grammar would, and reads rt/cmd_vel as the Scitos would. Prints figures next to the
// target and a baseline measured in the same run; asserts nothing.
//
//   scitos_bench [--trials N] [--domain D] [--beckon PATH]
//
// Each trial: "stop" and "reset" (to start from a released latch), then "drive forward", "go to
// the kitchen", "drive backward" or "go to the office" in turn (the backend streams Twist, or
// sends a nav2 goal the simulator drives; in turn, so the robot stays on its floor); once the
// robot moves, a random 30-80 ms later "stop", and the time from writing it to the first zero
// Twist read on rt/cmd_vel, and, while navigating, to the goal on rt/goal_pose that cancels the
// route (nav2 pre-empts a goal with a new one; this one is where the robot stands). The stop goes
// through two plugins (interpreter -> backend) in one process. Baseline: a plain Cyclone echo in
// another process (the same two inter-process hops, no beckon in between).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

// The latched stop state as the interpreter sees it (transient-local reader).
class StopState {
 public:
  explicit StopState(dds_entity_t participant) {
    topic_ = Entity(dds_create_topic(participant, &std_msgs_msg_dds__Bool__desc, "rt/motor_stop",
                                     nullptr, nullptr));
    dds_qos_t* q = reliable_qos(1);
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    reader_ = Entity(dds_create_reader(participant, topic_.get(), q, nullptr));
    dds_delete_qos(q);
  }
  // Waits until the stop reads `on` (5 s at most).
  bool wait_for(bool on) {
    for (int i = 0; i < 500; ++i) {
      std_msgs_msg_dds__Bool_ b{};
      void* samples[1] = {&b};
      dds_sample_info_t info;
      while (dds_take(reader_.get(), samples, &info, 1, 1) > 0)
        if (info.valid_data) last_ = b.data_;
      if (last_ == on) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

 private:
  Entity topic_, reader_;
  bool last_ = false;
};

int bench_main(int trials, int domain, const std::string& beckon) {
  const fs::path dir = fs::temp_directory_path() / ("scitos_bench-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "rooms.yaml") << "rooms:\n  kitchen: [3, 0]\n  office: [-3, 0]\n";
  const fs::path config = dir / "scitos.yaml";
  std::ofstream(config)
      << "beckon: 1\nname: scitos-bench\ndomain: " << domain
      << "\ninstances:\n"
         "  - {name: interpreter, plugin: fusion.interpreter, params: {rooms: rooms.yaml}}\n"
         "  - {name: base, plugin: backend.scitos, params: {speak: false}}\n"
         "  - {name: robot, plugin: backend.navigation_sim}\n";
  Child deployment({beckon, "run", config.string()}, (dir / "deployment.log").string());
  Child echo({self_exe(), "--echo", std::to_string(domain)}, (dir / "echo.log").string());
  if (!deployment.ok() || !echo.ok()) {
    std::fprintf(stderr, "scitos_bench: cannot start %s or the echo process\n", beckon.c_str());
    return 1;
  }

  Entity participant(dds_create_participant(domain, nullptr, nullptr));
  Entity intent_topic(dds_create_topic(participant.get(), &beckon_msg_Intent_desc, "beckon/intent",
                                       nullptr, nullptr));
  dds_qos_t* iq = reliable_qos();
  dds_qset_lifespan(iq, DDS_SECS(1));
  Entity intents(dds_create_writer(participant.get(), intent_topic.get(), iq, nullptr));
  dds_delete_qos(iq);
  TwistWatch twists(participant.get(), "rt/cmd_vel");
  Watch<geometry_msgs_msg_dds__PoseStamped_> goals(participant.get(), "rt/goal_pose");
  Watch<nav_msgs_msg_dds__Odometry_> odometry(participant.get(), "rt/odom", false);
  StopState stop_state(participant.get());
  EchoBaseline echo_baseline(participant.get());
  if (!matched(intents.get(), 1) || !matched(echo_baseline.writer(), 1)) {
    std::fprintf(stderr, "scitos_bench: the deployment or the echo did not come up (logs in %s)\n",
                 dir.c_str());
    return 1;
  }
  const auto say = [&](const char* action, beckon::Slots slots = {}) {
    beckon::Sample<beckon_msg_Intent> intent;
    beckon::assign(intent->action, action);
    beckon::assign(intent->slots, slots);
    beckon::assign(intent->source, "scitos_bench");
    beckon::assign(intent->text, action);
    intent->confidence = 1;
    dds_write(intents.get(), intent.get());
  };
  // The first drive also waits out the rest of discovery (the backend's Twist writer, odometry).
  for (int i = 0; i < 50; ++i) {
    say("forward");
    if (twists.wait(moving, 0.2)) break;
  }

  std::mt19937 rng(42);
  std::uniform_int_distribution<int> jitter_ms(30, 80);
  std::vector<double> driving_ms, navigating_ms, cancel_ms, echo_ms;
  int failed = 0;
  for (int i = 0; i < trials; ++i) {
    const bool navigating = i % 2 == 1;
    const char* room = i % 4 == 1 ? "kitchen" : "office";
    const char* drive = i % 4 == 0 ? "forward" : "backward";
    say("stop");
    if (!stop_state.wait_for(true)) {
      ++failed;
      continue;
    }
    say("reset");
    if (!stop_state.wait_for(false)) {
      ++failed;
      continue;
    }
    if (navigating) {
      goals.drain();
      odometry.drain();  // what the robot did before this trial
      say("navigate", {{"room", room}});
      // The route has started: the simulator's odometry shows it turning or driving.
      const auto going = odometry.wait(
          [](const nav_msgs_msg_dds__Odometry_& o) {
            return o.twist_.twist_.linear_.x_ != 0 || o.twist_.twist_.angular_.z_ != 0;
          },
          2.0);
      if (!going) {
        ++failed;
        continue;
      }
    } else {
      say(drive);
      if (!twists.wait(moving, 2.0)) {
        ++failed;
        continue;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(jitter_ms(rng)));
    twists.drain();
    goals.drain();
    const auto t0 = Clock::now();
    say("stop");
    const auto t1 = twists.wait(zero, 2.0);
    if (!t1) {
      ++failed;
      continue;
    }
    (navigating ? navigating_ms : driving_ms)
        .push_back(std::chrono::duration<double, std::milli>(*t1 - t0).count());
    if (navigating) {
      const auto t2 =
          goals.wait([](const geometry_msgs_msg_dds__PoseStamped_&) { return true; }, 2.0);
      if (t2)
        cancel_ms.push_back(std::chrono::duration<double, std::milli>(*t2 - t0).count());
      else
        ++failed;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(150));  // the repeated zeros go out
    twists.drain();
    if (const auto ms = echo_baseline.round_trip_ms(i + 1)) echo_ms.push_back(*ms);
  }
  std::vector<double> all = driving_ms;
  all.insert(all.end(), navigating_ms.begin(), navigating_ms.end());
  const Stats a = stats(all), d = stats(driving_ms), n = stats(navigating_ms), c = stats(cancel_ms),
              e = stats(echo_ms);
  std::printf(
      "scitos_bench: fusion.interpreter + backend.scitos + backend.navigation_sim in their own "
      "beckon process, "
      "domain %d\n\n",
      domain);
  std::printf(
      "stop latency: 'stop' Intent written -> first zero Twist read on rt/cmd_vel (%zu trials, %d "
      "failed)\n",
      a.n, failed);
  std::printf(
      "  all trials              p50 %7.3f ms   p95 %7.3f ms   max %7.3f ms   target p95 <= 20 ms: "
      "%s\n",
      a.p50, a.p95, a.max, a.n > 0 && a.p95 <= 20 ? "met" : "NOT met");
  std::printf("    driving (Twist stream) p50 %7.3f ms   p95 %7.3f ms   max %7.3f ms\n", d.p50,
              d.p95, d.max);
  std::printf("    navigating (nav2 goal) p50 %7.3f ms   p95 %7.3f ms   max %7.3f ms\n", n.p50,
              n.p95, n.max);
  std::printf(
      "  while navigating, 'stop' -> the cancelling goal read on rt/goal_pose (%zu trials)\n", c.n);
  std::printf("                          p50 %7.3f ms   p95 %7.3f ms   max %7.3f ms\n", c.p50,
              c.p95, c.max);
  std::printf(
      "  baseline: plain echo    p50 %7.3f ms   p95 %7.3f ms   max %7.3f ms   (same two hops, no "
      "beckon)\n",
      e.p50, e.p95, e.max);
  if (e.p95 > 0) std::printf("  p95 ratio to the baseline: %.2f\n", a.p95 / e.p95);
  say("stop");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  deployment.kill(SIGTERM);
  echo.kill(SIGKILL);
  std::error_code ec;
  fs::remove_all(dir, ec);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // The child mode this program starts itself in (`--echo D`, see bench_main) is taken before
  // CLI11 parses: internal, fixed argv, so it stays out of the options and the help.
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() >= 2 && args[0] == "--echo") return echo_main(std::atoi(args[1].c_str()));
  namespace cli = beckon::cli;
  int trials = 200, domain = 45;
  std::string beckon = BECKON_BENCH_BECKON_EXE;
  cli::Command app(
      "scitos_bench", "[--trials N] [--domain D] [--beckon PATH]",
      "How fast the Scitos deployment (fusion.interpreter, backend.scitos,\n"
      "backend.navigation_sim in their own beckon run process) stops on 'stop', driving and\n"
      "navigating. Prints figures next to the target and a plain DDS baseline measured in\n"
      "the same run; asserts nothing.");
  app.add_option("--trials", trials, "stop-latency trials")
      ->type_name("N")
      ->check(cli::at_least(1));
  app.add_option("--domain", domain, "DDS domain")->type_name("D")->check(cli::between(0, 232));
  app.add_option("--beckon", beckon, "the beckon executable (default from the build)")
      ->type_name("PATH");
  if (const auto done = cli::parse(app, argc, argv)) return *done;
  return bench_main(trials, domain, beckon);
}
