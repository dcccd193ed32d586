// `beckon eval pointing`: seed 003's grounding on real pointing. The VR pointing recordings
// (Schuetz & Fiehler 2024, ../shared/data/pointing/vr-pointing) give, per trial, the index
// fingertip, the eye-fingertip ray and the target; the calibration trials point at small
// targets on a wall 2 m ahead, so the target is exactly known. Around each trial's target N
// candidate objects are placed over a spread of azimuths (seeded; the true target among them),
// lib/deixis grounds the trial's ray among them, and the figures are printed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "beckon/deixis/deixis.hpp"
#include "beckon/json.hpp"
#include "eval.hpp"

namespace beckon::eval {
namespace {

namespace fs = std::filesystem;
using deixis::Vec3;

constexpr double kWallZ = 2.0;  // the calibration targets' wall (Vizard: y up, z ahead), m

struct Trial {
  int participant = 0;
  std::string where;  // file:line
  Vec3 fingertip, direction, target;
};

struct PointingOptions {
  std::string data;
  int objects = 12;
  double spread_deg = 180, sigma_deg = 29, cull_deg = 30, margin = 0.1;
  bool speech = false, json = false;
  std::uint64_t seed = 1;
};

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, '\t')) out.push_back(cell);
  if (!line.empty() && line.back() == '\t') out.emplace_back();
  return out;
}

// The calibration trials of every VRpoint_<participant>_<block>_<date>_<time>.tsv in `folder`
// (the *_events.tsv files are the event logs). Trials with a missing value are skipped.
std::vector<Trial> read_trials(const fs::path& folder) {
  if (!fs::is_directory(folder))
    throw std::invalid_argument(folder.string() + ": not a folder (--data)");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("VRpoint_", 0) == 0 && e.path().extension() == ".tsv" &&
        name.find("_events") == std::string::npos)
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw std::invalid_argument(folder.string() + ": no VRpoint_*.tsv trial files");
  std::vector<Trial> out;
  for (const fs::path& file : files) {
    std::ifstream in(file);
    std::string line;
    if (!std::getline(in, line)) throw std::invalid_argument(file.string() + ": empty");
    const std::vector<std::string> header = split_tabs(line);
    std::map<std::string, std::size_t> column;
    for (std::size_t i = 0; i < header.size(); ++i) column[header[i]] = i;
    for (const char* needed : {"type", "tar_x", "tar_y", "index_x", "index_y", "index_z",
                               "efrc_dir_x", "efrc_dir_y", "efrc_dir_z"})
      if (!column.count(needed))
        throw std::invalid_argument(file.string() + ":1: no column '" + needed + "'");
    const int participant = std::atoi(file.filename().string().substr(8).c_str());
    for (int number = 2; std::getline(in, line); ++number) {
      const std::vector<std::string> cells = split_tabs(line);
      const auto cell = [&](const char* name) -> const std::string& {
        static const std::string empty;
        const std::size_t i = column.at(name);
        return i < cells.size() ? cells[i] : empty;
      };
      if (cell("type") != "cal") continue;
      const auto number_of = [&](const char* name) {
        const std::string& text = cell(name);
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        return text.empty() || *end != '\0' ? std::nan("") : v;
      };
      Trial t{participant,
              file.filename().string() + ":" + std::to_string(number),
              {number_of("index_x"), number_of("index_y"), number_of("index_z")},
              {number_of("efrc_dir_x"), number_of("efrc_dir_y"), number_of("efrc_dir_z")},
              {number_of("tar_x"), number_of("tar_y"), kWallZ}};
      const double n = std::hypot(t.direction.x, t.direction.y, t.direction.z);
      if (!(n > 0.5 && n < 1.5) ||
          !std::isfinite(t.fingertip.x + t.fingertip.y + t.fingertip.z + t.target.x + t.target.y))
        continue;
      t.direction = {t.direction.x / n, t.direction.y / n, t.direction.z / n};
      out.push_back(t);
    }
  }
  if (out.empty())
    throw std::invalid_argument(folder.string() + ": no calibration trial with every value");
  return out;
}

// v turned by `angle` about the vertical (Vizard's y) axis.
Vec3 turned(const Vec3& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x + s * v.z, v.y, -s * v.x + c * v.z};
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(
      std::min<double>(v.size() - 1, std::floor(q * static_cast<double>(v.size()))))];
}

int run_pointing(const PointingOptions& o) {
  std::vector<Trial> trials;
  try {
    trials = read_trials(o.data);
  } catch (const std::exception& e) {
    std::cerr << "beckon eval pointing: " << e.what() << "\n";
    return cli::kBadInput;
  }
  deixis::Options options;
  options.sigma_deg = o.sigma_deg;
  options.cull_deg = o.cull_deg;
  options.aim = deixis::Aim::centre;
  static const std::vector<std::string> kColours = {"red",    "green", "blue",
                                                    "yellow", "white", "black"};
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  std::uniform_int_distribution<int> slot(0, o.objects - 1),
      colour(0, static_cast<int>(kColours.size()) - 1);
  int correct = 0, asked = 0, wrong_silent = 0, none_pointed = 0;
  double squared_error = 0;
  std::vector<double> ms;
  std::map<int, std::pair<int, int>> per_participant;  // participant -> (n, correct)
  const double spread = o.spread_deg * std::numbers::pi / 180, step = spread / o.objects;
  for (const Trial& t : trials) {
    const deixis::Ray ray{t.fingertip, t.direction};
    const Vec3 to_target{t.target.x - t.fingertip.x, t.target.y - t.fingertip.y,
                         t.target.z - t.fingertip.z};
    const double error = deixis::angle_to(ray, t.target);
    squared_error += error * error;
    // N objects at the target's distance and height over the spread, the true one in a random slot.
    const int truth = slot(rng);
    std::vector<deixis::Object> world;
    const double truth_angle = -spread / 2 + step * (truth + 0.5);
    for (int k = 0; k < o.objects; ++k) {
      const double a = k == truth ? truth_angle : -spread / 2 + step * (k + 0.5 + jitter(rng));
      const Vec3 v = turned(to_target, a - truth_angle);
      deixis::Object obj{std::to_string(k),
                         "object",
                         {{"colour", kColours[static_cast<std::size_t>(colour(rng))]}},
                         {t.fingertip.x + v.x, t.fingertip.y + v.y, t.fingertip.z + v.z},
                         {0, 0, 0}};
      world.push_back(std::move(obj));
    }
    const auto started = std::chrono::steady_clock::now();
    std::vector<double> p = deixis::target_probabilities(ray, world, options);
    // A spoken attribute (the target's colour) keeps the objects that match, pointed-at first
    // (seed 003): the others' probabilities go to 0 when any match has some.
    if (o.speech) {
      const std::string said = world[static_cast<std::size_t>(truth)].attributes.at("colour");
      std::vector<double> matching = p;
      bool any = false;
      for (std::size_t k = 0; k < world.size(); ++k) {
        if (world[k].attributes.at("colour") != said) matching[k] = 0;
        any = any || matching[k] > 0;
      }
      if (any) p = matching;
    }
    std::vector<std::size_t> order(p.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return p[a] > p[b]; });
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
            .count());
    const bool pointed = p[order[0]] > 0;
    const bool ask = !pointed || (order.size() > 1 && p[order[0]] - p[order[1]] < o.margin);
    const bool right = pointed && static_cast<int>(order[0]) == truth;
    none_pointed += !pointed;
    asked += ask;
    correct += right;
    wrong_silent += !right && !ask;
    auto& pp = per_participant[t.participant];
    ++pp.first;
    pp.second += right;
  }
  const int n = static_cast<int>(trials.size());
  // The sigma that fits these errors best (a 2-D Gaussian's angle: sigma^2 = mean(theta^2) / 2).
  const double sigma_fit = std::sqrt(squared_error / n / 2) * 180 / std::numbers::pi;
  Json participants = Json::object();
  for (const auto& [who, nc] : per_participant)
    participants[std::to_string(who)] = Json(static_cast<double>(nc.second) / nc.first);
  Json report = Json::object();
  report["n"] = Json(n);
  report["correct"] = Json(correct);
  report["accuracy"] = Json(static_cast<double>(correct) / n);
  report["objects"] = Json(o.objects);
  report["spread_deg"] = Json(o.spread_deg);
  report["ray"] = Json("eye-fingertip");
  report["speech"] = Json(o.speech);
  report["sigma_deg"] = Json(o.sigma_deg);
  report["sigma_fit_deg"] = Json(sigma_fit);
  report["clarifications"] = Json(static_cast<double>(asked) / n);
  report["wrong_without_asking"] = Json(wrong_silent);
  report["nothing_within_cull"] = Json(none_pointed);
  report["ms_p95"] = Json(percentile(ms, 0.95));
  report["per_participant"] = std::move(participants);
  if (o.json) {
    std::cout << json::dump(report) << "\n";
  } else {
    std::cout << n << " trials, " << o.objects << " objects over " << o.spread_deg << " deg"
              << (o.speech ? " with a spoken colour" : "") << ": " << correct << " right ("
              << 100.0 * correct / n << " %), would ask in " << 100.0 * asked / n
              << " %, wrong without asking " << wrong_silent << "; sigma fit " << sigma_fit
              << " deg\n";
  }
  return 0;
}

}  // namespace

void add_pointing(CLI::App& eval, std::vector<Evaluator>& out) {
  auto o = std::make_shared<PointingOptions>();
  CLI::App* cmd = cli::subcommand(eval, "pointing",
                                  "--data DIR [--objects N] [--spread DEG] [--speech] [--json]",
                                  "Seed 003's grounding on real pointing: each calibration trial "
                                  "of the VR pointing recordings in DIR\n"
                                  "(../shared/data/pointing/vr-pointing/data) with N candidate "
                                  "objects over DEG degrees of azimuth\n"
                                  "around its target (seeded; the target among them), grounded on "
                                  "the trial's eye-fingertip ray by\n"
                                  "lib/deixis (Gaussian P(target | pose), the 30 degree cull). "
                                  "--speech also says the target's colour.\n"
                                  "Exit codes: 0 done, 2 bad input.");
  cmd->add_option("--data", o->data, "folder of VRpoint_*.tsv files")->required()->type_name("DIR");
  cmd->add_option("--objects", o->objects, "candidate objects per trial")
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--spread", o->spread_deg, "degrees of azimuth they are spread over")
      ->check(CLI::Range(1.0, 360.0));
  cmd->add_option("--sigma", o->sigma_deg, "P(target | pose)'s sigma, degrees")
      ->check(CLI::Range(0.1, 90.0));
  cmd->add_option("--cull", o->cull_deg, "objects beyond this angle get nothing, degrees")
      ->check(CLI::Range(0.1, 180.0));
  cmd->add_option("--margin", o->margin,
                  "ask when the two best are closer than this in probability")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--seed", o->seed, "where the candidates go");
  cmd->add_flag("--speech", o->speech, "the target's colour is said too");
  cmd->add_flag(
      "--json", o->json,
      "print one JSON object: n, correct, accuracy, sigma_deg, clarifications, ms_p95, ...");
  out.push_back({cmd, [o] { return run_pointing(*o); }});
}

}  // namespace beckon::eval
