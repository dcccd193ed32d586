// `beckon eval scenario`: runs every case of the scenario files against their deployments
// (replay clock) and reports pass/fail per case and the accuracy, overall and per group.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "beckon/json.hpp"
#include "beckon/deixis/world.hpp"
#include "beckon/plot/path.hpp"
#include "eval.hpp"
#include "scenario.hpp"

namespace beckon::eval {
namespace {

namespace fs = std::filesystem;
using namespace beckon::scenario;

constexpr double kSessionGap_s = 5;  // between cases of a session: longer than fusion's window

struct ScenarioOptions {
  std::vector<fs::path> files;
  bool json = false, verbose = false, show = false, session = false;
  int jobs = 1;
  double timeout_s = 300;
  fs::path keep, plot_dir;
  std::vector<std::string> extra_sets;
  std::string only;
};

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

// Runs the deployment on tracks (none with `inputs: none`) with the case's own settings; the
// observations, or why there are none.
std::optional<Observed> run_deployment(const Scenario& s, const Tracks& tracks, const std::vector<std::string>& sets,
                                       const fs::path& dir, int domain, double timeout_s, std::string& output,
                                       std::string& problem) {
  const fs::path bus_log = dir / "bus.jsonl", log = dir / "run.log";
  std::vector<std::string> args = {(self_dir() / "beckon").string(), "run", s.deployment.string(), "--clock",
                                   s.clock, "--bus-log", bus_log.string()};
  // Only what the checks read: a deployment with a depth camera would log gigabytes of clouds.
  for (const std::string& topic : {s.command_topic, s.intent_topic, s.gesture_topic, s.odometry_topic})
    args.insert(args.end(), {"--bus-log-topic", topic});
  if (!s.own_inputs)
    args.insert(args.end(), {"--set", s.audio_instance + ".input=" + tracks.audio.string(), "--set",
                             s.skeleton_instance + ".input=" + tracks.skeleton.string()});
  for (const std::string& set : s.set) args.insert(args.end(), {"--set", set});
  for (const std::string& set : sets) args.insert(args.end(), {"--set", set});
  const int exit = run_program(args, log, {"ROS_DOMAIN_ID=" + std::to_string(domain)}, timeout_s);
  output = slurp(log);
  if (exit != 0) {
    problem = exit == -1   ? "the deployment did not finish within the timeout"
              : exit == -2 ? "cannot start " + args[0]
                           : "the deployment exited with code " + std::to_string(exit);
    return std::nullopt;
  }
  return read_bus_log(s, bus_log);
}

// Every case of a scenario in one run (--session); results in case order. Poses are not
// checked: the robot goes on from where the previous case left it.
std::vector<Result> run_session(const Scenario& s, const std::vector<const Case*>& cases, const fs::path& dir,
                                int domain, double timeout_s) {
  std::vector<Result> out;
  for (const Case* c : cases) out.push_back({&s, c, {}, {}, {}});
  try {
    fs::remove_all(dir);
    if (s.own_inputs) throw ScenarioError(s.file.string() + ": --session needs tracks to join; this scenario has 'inputs: none'");
    Scenario chosen = s;
    chosen.cases.clear();
    for (const Case* c : cases) chosen.cases.push_back(*c);
    const Session session = write_session(chosen, kSessionGap_s, dir);
    std::string output, problem;
    const auto observed = run_deployment(s, session.tracks, {}, dir, domain, timeout_s, output, problem);
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i].output = i == 0 ? output : "";
      if (!observed) {
        out[i].verdict.problems.push_back(problem);
        continue;
      }
      const double to = i + 1 < out.size() ? session.starts[i + 1] : 1e18;
      out[i].observed = slice(*observed, session.starts[i], to);
      Case unposed = *cases[i];
      unposed.pose.reset();
      out[i].verdict = judge(unposed, out[i].observed);
    }
  } catch (const std::exception& e) {
    for (Result& r : out) r.verdict.problems.push_back(e.what());
  }
  return out;
}

Result run_case(const Scenario& s, const Case& c, const fs::path& dir, int domain, double timeout_s) {
  Result r{&s, &c, {}, {}, {}};
  try {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const Tracks tracks = s.own_inputs ? Tracks{} : write_tracks(c, s.tail_s, dir);
    std::string problem;
    const auto observed = run_deployment(s, tracks, c.set, dir, domain, timeout_s, r.output, problem);
    if (!observed) {
      r.verdict.problems.push_back(problem);
      return r;
    }
    r.observed = *observed;
    r.verdict = judge(c, r.observed);
  } catch (const std::exception& e) {
    r.verdict.pass = false;
    r.verdict.problems.push_back(e.what());
  }
  return r;
}

// The deployment's own account of a case: what it heard and saw, what it decided, where the robot
// went (its periodic pose lines left out).
void print_story(const std::string& output) {
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    static const char* kShown[] = {"ears: heard", "gestures: gesture", "pointing: pointing", "fusion: command",
                                   "base: ", "grammar: intent", "sequences: ", "robot: sent"};
    const bool shown = std::any_of(std::begin(kShown), std::end(kShown),
                                   [&](const char* k) { return line.find(k) != std::string::npos; });
    if (shown && line.find(": pose x=") == std::string::npos && line.find("limits") == std::string::npos)
      std::cout << "      | " << line << "\n";
  }
}

// The path and a marker where each command was executed (the last pose at or before it).
void draw_path(const Result& r, const fs::path& png, const std::string& title) {
  std::vector<plot::PathPose> path;
  for (const auto& p : r.observed.path) path.push_back({p.x, p.y, p.yaw_rad});
  if (path.empty()) path.push_back({0, 0, 0});  // no odometry: the robot never reported moving
  std::vector<plot::PathMarker> markers;
  for (const Command& c : r.observed.commands) {
    plot::PathPose at = path.front();
    for (const auto& p : r.observed.path)
      if (p.t_s <= c.t_s) at = {p.x, p.y, p.yaw_rad};
    markers.push_back({at, describe(c)});
  }
  try {
    fs::create_directories(png.parent_path());
    std::vector<plot::PathObject> objects;
    if (!r.scenario->world.empty())
      for (const deixis::Object& o : deixis::load_world(r.scenario->world).objects)
        objects.push_back({o.position.x, o.position.y, o.extent.x, o.extent.y, o.id});
    plot::write_path_png(png.string(), title, path, markers, nullptr, objects);
  } catch (const std::exception& e) {
    std::cerr << "beckon eval scenario: " << e.what() << "\n";
  }
}

std::string lines(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out.empty() ? "nothing" : out;
}

// Every case's result, in file order (cases run on `jobs` threads, each with a DDS domain).
std::vector<Result> run_all(const ScenarioOptions& opt, const std::vector<Scenario>& scenarios) {
  const bool json = opt.json, verbose = opt.verbose, show = opt.show, session = opt.session;
  const int jobs = opt.jobs;
  const double timeout_s = opt.timeout_s;
  const fs::path &keep = opt.keep, &plot_dir = opt.plot_dir;
  const std::string& only = opt.only;
  // Cases are reported as <scenario>/<case>; same-named files (generated sets) get their folder.
  std::map<const Scenario*, std::string> label;
  for (const Scenario& s : scenarios) {
    const auto same = std::count_if(scenarios.begin(), scenarios.end(),
                                    [&](const Scenario& o) { return o.file.stem() == s.file.stem(); });
    label[&s] = (same > 1 ? s.file.parent_path().filename().string() + "-" : "") + s.file.stem().string();
  }
  // One work item per case; each worker owns a DDS domain, so parallel runs never hear each other.
  // One work item per case, or per scenario file in a session; results stay in file order.
  struct Work {
    const Scenario* scenario;
    std::vector<const Case*> cases;
    std::size_t first;  // index of its first result
  };
  std::vector<Work> work;
  std::size_t count = 0;
  for (const Scenario& s : scenarios) {
    std::vector<const Case*> chosen;
    for (const Case& c : s.cases)
      if (c.name.find(only) != std::string::npos) chosen.push_back(&c);
    if (session && !chosen.empty()) {
      work.push_back({&s, chosen, count});
      count += chosen.size();
    } else {
      for (const Case* c : chosen) work.push_back({&s, {c}, count++});
    }
  }
  std::vector<Result> results(count);
  const fs::path root = keep.empty() ? fs::temp_directory_path() / ("beckon-scenario-" + std::to_string(::getpid())) : keep;
  const char* base_env = std::getenv("BECKON_SCENARIO_DOMAIN");
  const int base_domain = base_env ? std::atoi(base_env) : 200;
  std::atomic<std::size_t> next{0};
  std::mutex print;
  const auto report = [&](const Result& r) {
    const std::string name = label.at(r.scenario) + "/" + r.c->name;
    if (!plot_dir.empty()) draw_path(r, plot_dir / label.at(r.scenario) / (r.c->name + ".png"), name);
    if (json) return;
    const std::lock_guard lock(print);
    std::cout << (r.verdict.pass ? "PASS  " : "FAIL  ") << name;
    std::string executed;
    for (const Command& cmd : r.observed.commands) executed += (executed.empty() ? "" : "; ") + describe(cmd);
    std::cout << ": " << (executed.empty() ? "no command" : executed) << "\n";
    std::cout << "      heard " << lines(r.observed.heard) << "; saw " << lines(r.observed.seen) << "\n";
    for (const auto& p : r.verdict.problems) std::cout << "      " << p << "\n";
    if (verbose && !r.verdict.pass) std::cout << r.output << "\n";
    if (show) print_story(r.output);
    if (!plot_dir.empty())
      std::cout << "      path: " << (plot_dir / label.at(r.scenario) / (r.c->name + ".png")).string() << "\n";
  };
  const auto worker = [&](int slot) {
    for (std::size_t i; (i = next++) < work.size();) {
      const Work& w = work[i];
      const int domain = (base_domain + slot) % 233;
      if (session) {
        const auto done = run_session(*w.scenario, w.cases, root / label.at(w.scenario) / "session", domain,
                                      timeout_s * double(w.cases.size()));
        for (std::size_t k = 0; k < done.size(); ++k) results[w.first + k] = done[k];
      } else {
        results[w.first] = run_case(*w.scenario, *w.cases[0], root / label.at(w.scenario) / w.cases[0]->name, domain,
                                    timeout_s);
      }
      for (std::size_t k = 0; k < w.cases.size(); ++k) report(results[w.first + k]);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::min<int>(jobs, int(work.size())); ++j) threads.emplace_back(worker, j);
  for (auto& t : threads) t.join();
  if (keep.empty()) {
    std::error_code ec;
    fs::remove_all(root, ec);
  }

  return results;
}

// PASS/FAIL lines were printed as cases ended; this is the tally (or the one JSON object).
int summarise(const ScenarioOptions& opt, const std::vector<Result>& results) {
  const bool json = opt.json;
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
    std::cout << json::dump(out) << "\n";
  } else {
    std::cout << "n " << n << ", correct " << correct << ", accuracy " << (100.0 * accuracy) << " %\n";
    for (const auto& [name, g] : groups)
      std::cout << "  " << name << ": " << g.second << " of " << g.first << "\n";
  }
  return correct == n ? 0 : 1;
}

int run_scenarios(const ScenarioOptions& opt) {
  std::vector<Scenario> scenarios;
  try {
    for (const fs::path& f : opt.files) {
      scenarios.push_back(read_scenario(f));
      scenarios.back().set.insert(scenarios.back().set.end(), opt.extra_sets.begin(), opt.extra_sets.end());
    }
  } catch (const ScenarioError& e) {
    std::cerr << "beckon eval scenario: " << e.what() << "\n";
    return cli::kBadInput;
  }
  return summarise(opt, run_all(opt, scenarios));
}

}  // namespace

void add_scenario(CLI::App& eval, std::vector<Evaluator>& out) {
  auto o = std::make_shared<ScenarioOptions>();
  CLI::App* cmd = cli::subcommand(
      eval, "scenario", "FILE... [--json] [--jobs N] [--keep DIR] [--verbose] [--timeout S] [options]",
      "Runs each case of each scenario file: writes the case's audio track (speech at its times; `say`\n"
      "spoken by espeak-ng) and skeleton track (clips and pointings at their times, the person standing\n"
      "in between), runs the scenario's deployment on them with `--clock replay --bus-log` (or the\n"
      "scenario's clock), and checks the\n"
      "commands on beckon/command and the final odometry against the case's expectations. With\n"
      "`inputs: none` the deployment's own sensors make the input (a scripted cloud.synthetic, set per case).\n"
      "Prints PASS/FAIL per case with what was heard, seen and executed, then n, correct and accuracy,\n"
      "overall and per group (docs/scenarios.md describes the format).\n"
      "Exit codes: 0 every case passed, 1 a case failed, 2 bad input (a scenario that cannot be read).");
  cmd->add_option("FILE", o->files, "scenario files")->required();
  cmd->add_flag("--json", o->json, "print exactly one JSON object: n, correct, accuracy, groups, cases");
  cmd->add_option("--jobs", o->jobs,
                  "cases run in parallel; each gets its own DDS domain through ROS_DOMAIN_ID, so the\n"
                  "deployment's domain must follow it (the shipped ones do)")
      ->type_name("N")
      ->check(cli::between(1, 32));
  cmd->add_option("--keep", o->keep, "keep each case's tracks, bus log and output in DIR/<scenario>/<case>")->type_name("DIR");
  cmd->add_flag("--verbose", o->verbose, "print each failing case's deployment output");
  cmd->add_option("--timeout", o->timeout_s, "seconds one case may take")->type_name("S")->check(cli::at_least(1));
  cmd->add_option("--set", o->extra_sets, "one more --set for every run, after the scenario's own (to try a parameter)")
      ->type_name("INST.PARAM=VALUE");
  cmd->add_option("--case", o->only, "only the cases whose name contains TEXT")->type_name("TEXT");
  cmd->add_flag("--show", o->show, "print what each case's deployment recognised and did (commands, the robot's poses)");
  cmd->add_option("--plot", o->plot_dir, "write DIR/<scenario>/<case>.png: the robot's path with a marker per command")
      ->type_name("DIR");
  cmd->add_flag("--session", o->session,
                "run each file's cases one after another in one deployment (5 s apart), as a person talks to a\n"
                "robot for a while: the recognisers are warm, poses are not checked");
  out.push_back({cmd, [o] { return run_scenarios(*o); }});
}

}  // namespace beckon::eval
