// `beckon eval pointing`: seed 003's grounding on real pointing. The VR pointing recordings
// (Schuetz & Fiehler 2024, ../shared/data/pointing/vr-pointing) give, per trial, the index
// fingertip, the eye-fingertip ray and the target; the calibration trials point at small
// targets on a wall 2 m ahead, so the target is exactly known. Around each trial's target N
// candidate objects are placed over a spread of azimuths (seeded; the true target among them),
// lib/deixis grounds the trial's ray among them, and the figures are printed.
#include <algorithm>
#include <array>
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
  double bias_azimuth_deg = 0, bias_elevation_deg = 0;
  bool speech = false, json = false;
  std::string fit = "none";  // none, bias, linear
  std::string ray = "eye-fingertip";
  std::uint64_t seed = 1;
};

// Azimuth about the vertical (Vizard's y) and elevation of a unit vector, rad.
double azimuth_of(const Vec3& v) { return std::atan2(v.x, v.z); }
double elevation_of(const Vec3& v) { return std::asin(std::clamp(v.y, -1.0, 1.0)); }
Vec3 from_angles(double azimuth, double elevation) {
  return {std::sin(azimuth) * std::cos(elevation), std::sin(elevation),
          std::cos(azimuth) * std::cos(elevation)};
}
Vec3 unit_towards(const Vec3& from, const Vec3& to) {
  const Vec3 d{to.x - from.x, to.y - from.y, to.z - from.z};
  const double n = std::hypot(d.x, d.y, d.z);
  return {d.x / n, d.y / n, d.z / n};
}

// People's systematic error (they point above or beside what they mean, more so far to the side):
// a correction of the ray's azimuth and elevation, each a constant (`bias`) or a linear function
// of both (`linear`: 3 coefficients each), least squares over the trials; sigma from the
// corrected angles (a 2-D Gaussian's: sigma^2 = mean(theta^2) / 2).
enum class FitKind { none, bias, linear };

struct Fit {
  std::array<double, 3> azimuth{0, 0, 0}, elevation{0, 0, 0};  // + c0 + c1 * az + c2 * el
  double sigma_deg = 29;
};

Vec3 corrected(const Vec3& direction, const Fit& fit) {
  const double az = azimuth_of(direction), el = elevation_of(direction);
  const auto plus = [&](const std::array<double, 3>& c) { return c[0] + c[1] * az + c[2] * el; };
  return from_angles(az + plus(fit.azimuth), el + plus(fit.elevation));
}

// `start` is kept where the trials cannot fit (too few, or a degenerate spread).
template <class Keep>
Fit fit_trials(const std::vector<Trial>& trials, FitKind kind, const Fit& start, Keep keep) {
  Fit fit = start;
  const std::size_t terms = kind == FitKind::linear ? 3 : 1;
  // Normal equations A c = b of the least squares, solved by Gaussian elimination (3 x 3 at most).
  std::array<std::array<double, 3>, 3> normal{};
  std::array<double, 3> to_az{}, to_el{};
  int n = 0;
  for (const Trial& t : trials) {
    if (!keep(t)) continue;
    const Vec3 truth = unit_towards(t.fingertip, t.target);
    const double az = azimuth_of(t.direction), el = elevation_of(t.direction);
    const std::array<double, 3> x{1, az, el};
    for (std::size_t i = 0; i < terms; ++i) {
      for (std::size_t j = 0; j < terms; ++j) normal[i][j] += x[i] * x[j];
      to_az[i] += x[i] * std::remainder(azimuth_of(truth) - az, 2 * std::numbers::pi);
      to_el[i] += x[i] * (elevation_of(truth) - el);
    }
    ++n;
  }
  if (n < static_cast<int>(terms) + 1) return fit;
  bool singular = false;
  const auto solve = [&](std::array<std::array<double, 3>, 3> a, std::array<double, 3> b) {
    std::array<double, 3> c{};
    for (std::size_t k = 0; k < terms; ++k) {
      if (std::abs(a[k][k]) < 1e-12) {
        singular = true;
        return c;
      }
      for (std::size_t i = k + 1; i < terms; ++i) {
        const double f = a[i][k] / a[k][k];
        for (std::size_t j = k; j < terms; ++j) a[i][j] -= f * a[k][j];
        b[i] -= f * b[k];
      }
    }
    for (std::size_t k = terms; k-- > 0;) {
      double v = b[k];
      for (std::size_t j = k + 1; j < terms; ++j) v -= a[k][j] * c[j];
      c[k] = v / a[k][k];
    }
    return c;
  };
  const auto azimuth = solve(normal, to_az), elevation = solve(normal, to_el);
  if (singular) return fit;
  fit.azimuth = azimuth;
  fit.elevation = elevation;
  double squared = 0;
  for (const Trial& t : trials) {
    if (!keep(t)) continue;
    const double e = deixis::angle_to({t.fingertip, corrected(t.direction, fit)}, t.target);
    squared += e * e;
  }
  fit.sigma_deg = std::sqrt(squared / n / 2) * 180 / std::numbers::pi;
  return fit;
}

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
// The rays of the recordings, all from the index fingertip: the cyclopean, left- and right-eye
// through the fingertip. (The wrist tracker's `glove` position is in another frame than the
// fingertip's, and gaze is missing from some blocks, so neither makes a ray here.)
const std::vector<std::string>& ray_kinds() {
  static const std::vector<std::string> kinds = {"eye-fingertip", "left-eye-fingertip",
                                                 "right-eye-fingertip"};
  return kinds;
}

std::vector<Trial> read_trials(const fs::path& folder, const std::string& ray) {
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
    std::vector<std::string> needed = {"type", "tar_x", "tar_y", "index_x", "index_y", "index_z"};
    const std::map<std::string, std::vector<std::string>> prefixes = {
        {"eye-fingertip", {"efrc_dir_"}},
        {"left-eye-fingertip", {"efrcL_dir_"}},
        {"right-eye-fingertip", {"efrcR_dir_"}}};
    for (const std::string& prefix : prefixes.at(ray))  // the ray's columns
      for (const char* axis : {"x", "y", "z"}) needed.push_back(prefix + axis);
    for (const std::string& name : needed)
      if (!column.count(name))
        throw std::invalid_argument(file.string() + ":1: no column '" + name + "'");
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
      const auto vec = [&](const std::string& prefix) {
        return Vec3{number_of((prefix + "x").c_str()), number_of((prefix + "y").c_str()),
                    number_of((prefix + "z").c_str())};
      };
      const Vec3 index = vec("index_");
      Trial t{participant,
              file.filename().string() + ":" + std::to_string(number),
              index,
              {},
              {number_of("tar_x"), number_of("tar_y"), kWallZ}};
      if (ray == "eye-fingertip") t.direction = vec("efrc_dir_");
      if (ray == "left-eye-fingertip") t.direction = vec("efrcL_dir_");
      if (ray == "right-eye-fingertip") t.direction = vec("efrcR_dir_");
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
  if (o.fit != "none" && (o.bias_azimuth_deg != 0 || o.bias_elevation_deg != 0)) {
    std::cerr << "beckon eval pointing: --bias-azimuth and --bias-elevation are for --fit none "
                 "(a fit finds its own)\n";
    return cli::kBadInput;
  }
  std::vector<Trial> trials;
  try {
    trials = read_trials(o.data, o.ray);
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
  int correct = 0, asked = 0, wrong_silent = 0, none_pointed = 0, right_silent = 0;
  double squared_error = 0;
  // --fit: each participant's trials are grounded with the bias and sigma fitted on the other
  // participants only (leave one participant out), as a person the system never saw.
  const FitKind kind = o.fit == "linear" ? FitKind::linear
                       : o.fit == "bias" ? FitKind::bias
                                         : FitKind::none;
  std::map<int, Fit> fits;
  Fit given;
  given.azimuth[0] = o.bias_azimuth_deg * std::numbers::pi / 180;
  given.elevation[0] = o.bias_elevation_deg * std::numbers::pi / 180;
  given.sigma_deg = o.sigma_deg;
  for (const Trial& t : trials)
    if (!fits.count(t.participant))
      fits[t.participant] =
          kind == FitKind::none ? given : fit_trials(trials, kind, given, [&](const Trial& u) {
            return u.participant != t.participant;
          });
  const Fit everyone = kind == FitKind::none
                           ? given
                           : fit_trials(trials, kind, given, [](const Trial&) { return true; });
  std::vector<double> ms;
  std::map<int, std::pair<int, int>> per_participant;  // participant -> (n, correct)
  const double spread = o.spread_deg * std::numbers::pi / 180, step = spread / o.objects;
  for (const Trial& t : trials) {
    const Fit& fit = fits.at(t.participant);
    options.sigma_deg = fit.sigma_deg;
    const deixis::Ray ray{t.fingertip, corrected(t.direction, fit)};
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
    right_silent += right && !ask;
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
  report["ray"] = Json(o.ray);
  report["speech"] = Json(o.speech);
  report["sigma_deg"] = Json(everyone.sigma_deg);
  report["sigma_fit_deg"] = Json(sigma_fit);
  report["fit"] = Json(o.fit);
  const auto coefficients = [](const std::array<double, 3>& c) {
    Json out = Json::array();
    out.push_back(Json(c[0] * 180 / std::numbers::pi));  // degrees
    out.push_back(Json(c[1]));                           // per radian of azimuth
    out.push_back(Json(c[2]));                           // per radian of elevation
    return out;
  };
  report["azimuth_correction"] = coefficients(everyone.azimuth);
  report["elevation_correction"] = coefficients(everyone.elevation);
  report["margin"] = Json(o.margin);
  report["clarifications"] = Json(static_cast<double>(asked) / n);
  report["correct_without_asking"] = Json(static_cast<double>(right_silent) / n);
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
  cmd->add_option("--ray", o->ray, "which ray of the recordings points")
      ->check(CLI::IsMember(ray_kinds()));
  cmd->add_option("--fit", o->fit,
                  "correct the rays and fit sigma, for each participant on the others only (leave "
                  "one out): none, bias (constant azimuth and elevation offsets) or linear (each a "
                  "linear function of both); sigma_deg and *_correction report the fit over all")
      ->check(CLI::IsMember({"none", "bias", "linear"}));
  cmd->add_option("--bias-azimuth", o->bias_azimuth_deg, "added to each ray's azimuth, degrees");
  cmd->add_option("--bias-elevation", o->bias_elevation_deg,
                  "added to each ray's elevation, degrees");
  cmd->add_flag(
      "--json", o->json,
      "print one JSON object: n, correct, accuracy, sigma_deg, clarifications, ms_p95, ...");
  out.push_back({cmd, [o] { return run_pointing(*o); }});
}

}  // namespace beckon::eval
