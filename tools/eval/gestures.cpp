// `beckon eval gestures`: nearest-template DTW classification of MSR Action3D clips, train/test
// folders or leave-one-subject-out inside one folder.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "beckon/gesture/dtw.hpp"
#include "beckon/gesture/features.hpp"
#include "beckon/json.hpp"
#include "beckon/plot/confusion.hpp"
#include "beckon/plot/stats.hpp"
#include "beckon/skeleton/msr_action3d.hpp"
#include "eval.hpp"

namespace beckon::eval {
namespace {

namespace fs = std::filesystem;
using namespace gesture;
using namespace skeleton;

struct GestureOptions {
  std::string train, test, cross, format = "msr-action3d", actions_file, plot;
  bool json = false;
  int band = -1;
  FeatureOptions features;
};

struct Labelled {
  std::string label;
  int action;  // for the order of rows: the dataset's numbering
  int subject;
  Sequence sequence;
};

std::vector<Labelled> load(const fs::path& dir, const FeatureOptions& f, const std::set<int>& actions, int& skipped) {
  if (!fs::is_directory(dir)) throw std::invalid_argument(dir.string() + ": not a folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (const auto clip = parse_msr_name(entry.path()); clip && (actions.empty() || actions.count(clip->action)))
      files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<Labelled> out;
  for (const fs::path& file : files) {
    try {
      const MsrClip clip = read_msr_clip(file);
      out.push_back({msr_action_name(clip.action), clip.action, clip.subject, features(clip.frames, f)});
    } catch (const SkeletonFileError& e) {
      // One broken recording does not end the evaluation: named, and left out.
      std::cerr << "beckon eval gestures: skipped " << file.string() << ": " << e.what() << "\n";
      ++skipped;
    }
  }
  return out;
}

// The action numbers of an ActionSet file (its lines start with aAA_); empty: every action.
std::set<int> read_actions(const std::string& file) {
  std::set<int> actions;
  if (file.empty()) return actions;
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot read");
  std::string line;
  int a = 0;
  while (std::getline(in, line))
    if (std::sscanf(line.c_str(), "a%2d", &a) == 1) actions.insert(a);
  return actions;
}

int run_gestures(const GestureOptions& o) {
  const std::string &train = o.train, &test = o.test, &cross = o.cross, &plot_path = o.plot;
  const bool json = o.json;
  const int band = o.band;
  const FeatureOptions& f = o.features;
  if (cross.empty() == (train.empty() || test.empty()))
    throw std::invalid_argument("give --cross-subject DIR, or --train DIR and --test DIR");
  const std::set<int> actions = read_actions(o.actions_file);
  int skipped = 0;
  // Folds: (templates, queries).
  std::vector<std::pair<std::vector<Labelled>, std::vector<Labelled>>> folds;
  if (!cross.empty()) {
    const std::vector<Labelled> all = load(cross, f, actions, skipped);
    std::set<int> subjects;
    for (const Labelled& l : all) subjects.insert(l.subject);
    for (const int s : subjects) {
      std::vector<Labelled> tr, te;
      for (const Labelled& l : all) (l.subject == s ? te : tr).push_back(l);
      folds.emplace_back(std::move(tr), std::move(te));
    }
  } else {
    folds.emplace_back(load(train, f, actions, skipped), load(test, f, actions, skipped));
  }

  int n = 0, correct = 0;
  std::map<std::string, std::pair<int, int>> per_class;  // label -> (correct, total)
  std::map<std::pair<std::string, std::string>, int> confusion;
  std::vector<double> times_us;
  for (const auto& [train_set, test_set] : folds) {
    if (train_set.empty() || test_set.empty()) continue;
    std::vector<Template> templates;
    for (const Labelled& l : train_set) templates.push_back({l.label, l.sequence});
    const TemplateIndex index(templates);  // prepared once per fold, as gesture.dtw does at configure
    SearchOptions search;
    search.dtw.band = band;
    for (const Labelled& q : test_set) {
      const auto started = std::chrono::steady_clock::now();
      const SearchResult r = index.nearest(q.sequence, search);
      times_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - started).count());
      const std::string& got = templates[r.best].label;
      ++n;
      auto& pc = per_class[q.label];
      ++pc.second;
      if (got == q.label) ++correct, ++pc.first;
      ++confusion[{q.label, got}];
    }
  }
  if (n == 0) throw std::invalid_argument("no clips to classify");
  Json report = Json::object();
  report["n"] = Json(static_cast<std::int64_t>(n));
  report["correct"] = Json(static_cast<std::int64_t>(correct));
  report["accuracy"] = Json(static_cast<double>(correct) / n);
  report["classify_us_p50"] = Json(beckon::plot::percentile(times_us, 0.5));
  report["classify_us_p95"] = Json(beckon::plot::percentile(times_us, 0.95));
  report["folds"] = Json(static_cast<std::int64_t>(folds.size()));
  report["skipped"] = Json(static_cast<std::int64_t>(skipped));
  Json classes = Json::object();
  for (const auto& [label, pc] : per_class) classes[label] = Json(static_cast<double>(pc.first) / pc.second);
  report["per_class_accuracy"] = std::move(classes);
  // Rows and columns in the dataset's order (action number), not alphabetically.
  std::map<std::string, int> order;
  for (const auto& fold : folds)
    for (const auto& part : {fold.first, fold.second})
      for (const Labelled& l : part) order[l.label] = l.action;
  std::vector<std::string> labels;
  for (const auto& [label, pc] : per_class) labels.push_back(label);
  std::sort(labels.begin(), labels.end(), [&](const std::string& a, const std::string& b) { return order[a] < order[b]; });
  Json matrix = Json::object();
  std::vector<std::vector<int>> counts(labels.size(), std::vector<int>(labels.size(), 0));
  for (std::size_t r = 0; r < labels.size(); ++r) {
    Json row = Json::object();
    for (std::size_t c = 0; c < labels.size(); ++c)
      if (const auto it = confusion.find({labels[r], labels[c]}); it != confusion.end()) {
        row[labels[c]] = Json(static_cast<std::int64_t>(it->second));
        counts[r][c] = it->second;
      }
    matrix[labels[r]] = std::move(row);
  }
  report["confusion"] = std::move(matrix);
  if (!plot_path.empty()) {
    char title[160];
    std::snprintf(title, sizeof title, "%s: accuracy %.1f%% (n=%d, %zu fold(s))",
                  cross.empty() ? "train/test" : "leave one subject out", 100.0 * correct / n, n, folds.size());
    beckon::plot::write_confusion_png(plot_path, title, labels, labels, counts);
  }
  if (json) {
    std::cout << json::dump(report) << "\n";
    return 0;
  }
  std::printf("n %d, correct %d, accuracy %.1f %% (%zu fold(s))\n", n, correct, 100.0 * correct / n, folds.size());
  std::printf("classification per clip: p50 %.0f us, p95 %.0f us\n", beckon::plot::percentile(times_us, 0.5), beckon::plot::percentile(times_us, 0.95));
  std::printf("per class:\n");
  for (const std::string& label : labels) {
    const auto& pc = per_class[label];
    std::printf("  %-20s %3.0f %% of %d\n", label.c_str(), 100.0 * pc.first / pc.second, pc.second);
  }
  std::printf("confusion (rows expected, columns recognised, in the order above):\n");
  for (std::size_t r = 0; r < labels.size(); ++r) {
    std::printf("  %-20.20s", labels[r].c_str());
    for (std::size_t c = 0; c < labels.size(); ++c) std::printf(" %2d", counts[r][c]);
    std::printf("\n");
  }
  return 0;
}
}  // namespace

void add_gestures(CLI::App& eval, std::vector<Evaluator>& out) {
  auto o = std::make_shared<GestureOptions>();
  CLI::App* cmd = cli::subcommand(
      eval, "gestures", "(--train DIR --test DIR | --cross-subject DIR) [--json] [--plot PNG] [options]",
      "Classifies every test clip by its nearest training template under DTW (gesture.dtw's exact\n"
      "search) and prints n, correct, accuracy, per-class accuracy, the confusion matrix and the\n"
      "classification time per clip (p50, p95). --cross-subject: leave one subject out in turn.\n"
      "Labels are the actions' names (high_arm_wave, ...).\n"
      "Exit codes: 0 done, 2 bad input (unreadable folder or clip, no clips).");
  cmd->add_option("--train", o->train, "folder of MSR Action3D clips to take templates from")->type_name("DIR");
  cmd->add_option("--test", o->test, "folder of clips to classify")->type_name("DIR");
  cmd->add_option("--cross-subject", o->cross, "one folder, leave one subject out in turn")->type_name("DIR");
  cmd->add_option("--format", o->format, "clip format")->check(CLI::IsMember({"msr-action3d"}));
  cmd->add_flag("--json", o->json, "print exactly one JSON object");
  cmd->add_option("--plot", o->plot, "the confusion matrix as a picture")->type_name("PNG");
  cmd->add_option("--band", o->band, "Sakoe-Chiba band (frames; -1 = none)")->check(cli::at_least(-1));
  const std::map<std::string, FeatureSet> sets = {
      {"hands", FeatureSet::hands}, {"hands-elbows", FeatureSet::hands_elbows}, {"arms", FeatureSet::arms}, {"body", FeatureSet::body}};
  cmd->add_option("--features", o->features.set, "joints the features use")
      ->transform(CLI::CheckedTransformer(sets, CLI::ignore_case));
  const std::map<std::string, MsrJoint> origins = {
      {"spine", spine}, {"shoulder-centre", shoulder_center}, {"hip-centre", hip_center}, {"head", head}};
  cmd->add_option("--origin", o->features.origin, "joint positions are taken relative to")
      ->transform(CLI::CheckedTransformer(origins, CLI::ignore_case));
  cmd->add_flag("!--no-center", o->features.center, "keep each value's offset (no centring over the clip)");
  cmd->add_option("--velocity", o->features.velocity_weight, "append the frame-to-frame change, times W")
      ->type_name("W")
      ->check(cli::at_least(0));
  cmd->add_option("--actions", o->actions_file, "only the actions listed in an ActionSet file (its lines start with aAA_)")
      ->type_name("FILE");
  out.push_back({cmd, [o] {
                   try {
                     return run_gestures(*o);
                   } catch (const std::exception& e) {
                     std::cerr << "beckon eval gestures: " << e.what() << "\n";
                     return cli::kBadInput;
                   }
                 }});
}

}  // namespace beckon::eval
