// beckon eval scenario FILE... [--json] [--jobs N] [--keep DIR] [--verbose]: runs every case of
// the scenario files against their deployments (replay clock) and reports pass/fail per case and
// the accuracy, overall and per group.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "beckon/json.hpp"
#include "scenario.hpp"

extern char** environ;

namespace fs = std::filesystem;
using namespace beckon;
using namespace beckon::scenario;

namespace {

constexpr const char* kUsage =
    R"(usage: beckon eval scenario FILE... [--json] [--jobs N] [--keep DIR] [--verbose] [--timeout S]
Runs each case of each scenario file: writes the case's audio track (speech at its times; `say`
spoken by espeak-ng) and skeleton track (clips and pointings at their times, the person standing
in between), runs the scenario's deployment on them with `--clock replay --bus-log`, and checks the
commands on beckon/command and the final odometry against the case's expectations.
Prints PASS/FAIL per case with what was heard, seen and executed, then n, correct and accuracy,
overall and per group (docs/scenarios.md describes the format).
  --json      print exactly one JSON object: n, correct, accuracy, groups, cases
  --jobs N    cases run in parallel (default 1); each gets its own DDS domain through
              ROS_DOMAIN_ID, so the deployment's domain must follow it (the shipped ones do)
  --keep DIR  keep each case's tracks, bus log and output in DIR/<scenario>/<case>
  --verbose   print each failing case's deployment output
  --timeout S seconds one case may take (default 300)
Exit codes: 0 every case passed, 1 a case failed, 2 bad input (a scenario that cannot be read).
)";

struct Result {
  const Scenario* scenario = nullptr;
  const Case* c = nullptr;
  Verdict verdict;
  Observed observed;
  std::string output;  // the deployment's output, for --verbose
};

fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Runs beckon with ROS_DOMAIN_ID=domain, output to `log`; -1 when it did not finish in time.
int run_beckon(const std::vector<std::string>& args, int domain, const fs::path& log, double timeout_s) {
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e)
    if (std::string_view(*e).rfind("ROS_DOMAIN_ID=", 0) != 0) env_text.emplace_back(*e);
  env_text.push_back("ROS_DOMAIN_ID=" + std::to_string(domain));
  std::vector<char*> envp, argv;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -2;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

Result run_case(const Scenario& s, const Case& c, const fs::path& dir, int domain, double timeout_s) {
  Result r{&s, &c, {}, {}, {}};
  try {
    fs::remove_all(dir);
    const Tracks tracks = write_tracks(c, s.tail_s, dir);
    const fs::path bus_log = dir / "bus.jsonl", log = dir / "run.log";
    std::vector<std::string> args = {(self_dir() / "beckon").string(), "run", s.deployment.string(), "--clock",
                                     "replay", "--bus-log", bus_log.string(),
                                     "--set", s.audio_instance + ".input=" + tracks.audio.string(),
                                     "--set", s.skeleton_instance + ".input=" + tracks.skeleton.string()};
    for (const std::string& set : s.set) args.insert(args.end(), {"--set", set});
    const int exit = run_beckon(args, domain, log, timeout_s);
    r.output = slurp(log);
    if (exit != 0) {
      r.verdict.problems.push_back(exit == -1   ? "the deployment did not finish within the timeout"
                                   : exit == -2 ? "cannot start " + args[0]
                                                : "the deployment exited with code " + std::to_string(exit));
      return r;
    }
    r.observed = read_bus_log(s, bus_log);
    r.verdict = judge(c, r.observed);
  } catch (const std::exception& e) {
    r.verdict.pass = false;
    r.verdict.problems.push_back(e.what());
  }
  return r;
}

std::string lines(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out.empty() ? "nothing" : out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<fs::path> files;
  bool json = false, verbose = false;
  int jobs = 1;
  double timeout_s = 300;
  fs::path keep;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "beckon eval scenario: " << a << " needs a value\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--json") json = true;
    else if (a == "--verbose") verbose = true;
    else if (a == "--keep") keep = value();
    else if (a == "--jobs" || a == "--timeout") {
      const std::string v = value();
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (*end || !(x >= 1) || (a == "--jobs" && x > 32)) {
        std::cerr << "beckon eval scenario: " << a << " '" << v << "' is not " << (a == "--jobs" ? "1..32" : "≥ 1 s") << "\n";
        return 2;
      }
      (a == "--jobs" ? void(jobs = int(x)) : void(timeout_s = x));
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "beckon eval scenario: unknown option '" << a << "'\n" << kUsage;
      return 2;
    } else {
      files.emplace_back(a);
    }
  }
  if (files.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  std::vector<Scenario> scenarios;
  try {
    for (const fs::path& f : files) scenarios.push_back(read_scenario(f));
  } catch (const ScenarioError& e) {
    std::cerr << "beckon eval scenario: " << e.what() << "\n";
    return 2;
  }

  // Cases are reported as <scenario>/<case>; same-named files (generated sets) get their folder.
  std::map<const Scenario*, std::string> label;
  for (const Scenario& s : scenarios) {
    const auto same = std::count_if(scenarios.begin(), scenarios.end(),
                                    [&](const Scenario& o) { return o.file.stem() == s.file.stem(); });
    label[&s] = (same > 1 ? s.file.parent_path().filename().string() + "-" : "") + s.file.stem().string();
  }
  // One work item per case; each worker owns a DDS domain, so parallel runs never hear each other.
  std::vector<std::pair<const Scenario*, const Case*>> work;
  for (const Scenario& s : scenarios)
    for (const Case& c : s.cases) work.emplace_back(&s, &c);
  std::vector<Result> results(work.size());
  const fs::path root = keep.empty() ? fs::temp_directory_path() / ("beckon-scenario-" + std::to_string(::getpid())) : keep;
  const char* base_env = std::getenv("BECKON_SCENARIO_DOMAIN");
  const int base_domain = base_env ? std::atoi(base_env) : 200;
  std::atomic<std::size_t> next{0};
  std::mutex print;
  const auto worker = [&](int slot) {
    for (std::size_t i; (i = next++) < work.size();) {
      const auto [s, c] = work[i];
      const fs::path dir = root / label.at(s) / c->name;
      results[i] = run_case(*s, *c, dir, (base_domain + slot) % 233, timeout_s);
      if (json) continue;
      const std::lock_guard lock(print);
      const Result& r = results[i];
      std::cout << (r.verdict.pass ? "PASS  " : "FAIL  ") << label.at(s) << "/" << c->name;
      std::string executed;
      for (const Command& cmd : r.observed.commands) executed += (executed.empty() ? "" : "; ") + describe(cmd);
      std::cout << ": " << (executed.empty() ? "no command" : executed) << "\n";
      std::cout << "      heard " << lines(r.observed.heard) << "; saw " << lines(r.observed.seen) << "\n";
      for (const auto& p : r.verdict.problems) std::cout << "      " << p << "\n";
      if (verbose && !r.verdict.pass) std::cout << r.output << "\n";
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::min<int>(jobs, int(work.size())); ++j) threads.emplace_back(worker, j);
  for (auto& t : threads) t.join();
  if (keep.empty()) {
    std::error_code ec;
    fs::remove_all(root, ec);
  }

  std::map<std::string, std::pair<int, int>> groups;  // group -> (n, correct)
  int correct = 0;
  Json cases = Json::array();
  for (const Result& r : results) {
    correct += r.verdict.pass;
    auto& g = groups[r.c->group.empty() ? "ungrouped" : r.c->group];
    ++g.first, g.second += r.verdict.pass;
    if (!json) continue;
    Json c = Json::object();
    c["scenario"] = Json(r.scenario->file.string());
    c["name"] = Json(r.c->name);
    c["group"] = Json(r.c->group);
    c["pass"] = Json(r.verdict.pass);
    Json problems = Json::array(), commands = Json::array(), heard = Json::array(), seen = Json::array();
    for (const auto& p : r.verdict.problems) problems.push_back(Json(p));
    for (const Command& cmd : r.observed.commands) commands.push_back(Json(describe(cmd)));
    for (const auto& h : r.observed.heard) heard.push_back(Json(h));
    for (const auto& x : r.observed.seen) seen.push_back(Json(x));
    c["problems"] = std::move(problems);
    c["commands"] = std::move(commands);
    c["heard"] = std::move(heard);
    c["seen"] = std::move(seen);
    cases.push_back(std::move(c));
  }
  const int n = int(results.size());
  const double accuracy = n ? double(correct) / n : 0.0;
  if (json) {
    Json out = Json::object(), by_group = Json::object();
    out["n"] = Json(n);
    out["correct"] = Json(correct);
    out["accuracy"] = Json(accuracy);
    for (const auto& [name, g] : groups) {
      Json o = Json::object();
      o["n"] = Json(g.first);
      o["correct"] = Json(g.second);
      o["accuracy"] = Json(double(g.second) / g.first);
      by_group[name] = std::move(o);
    }
    out["groups"] = std::move(by_group);
    out["cases"] = std::move(cases);
    std::cout << out.dump() << "\n";
  } else {
    std::cout << "n " << n << ", correct " << correct << ", accuracy " << (100.0 * accuracy) << " %\n";
    for (const auto& [name, g] : groups)
      std::cout << "  " << name << ": " << g.second << " of " << g.first << "\n";
  }
  return correct == n ? 0 : 1;
}
