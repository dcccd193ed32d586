// beckon-eval-gestures (run as `beckon eval gestures`): nearest-template DTW classification of
// MSR Action3D clips, train/test folders or leave-one-subject-out inside one folder.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "beckon/json.hpp"
#include "beckon/plot/confusion.hpp"
#include "beckon/plot/stats.hpp"
#include "beckon/gesture/dtw.hpp"
#include "beckon/gesture/features.hpp"
#include "beckon/skeleton/msr_action3d.hpp"

namespace fs = std::filesystem;
using beckon::Json;
using namespace beckon::gesture;
using namespace beckon::skeleton;

namespace {

constexpr const char* kUsage =
    R"(usage: beckon eval gestures (--train DIR --test DIR | --cross-subject DIR) [--format msr-action3d]
                            [--json] [--plot PNG] [--band B] [--features hands|hands-elbows|arms|body]
                            [--origin spine|shoulder-centre|hip-centre|head] [--no-center]
                            [--velocity W] [--actions FILE]
Classifies every test clip by its nearest training template under DTW (gesture.dtw's exact
search) and prints n, correct, accuracy, per-class accuracy, the confusion matrix and the
classification time per clip (p50, p95). --cross-subject: leave one subject out in turn.
--actions FILE: only the actions listed in an ActionSet file (its lines start with aAA_).
--plot PNG: the confusion matrix as a picture. Labels are the actions' names (high_arm_wave, ...).
Exit codes: 0 done, 2 bad input (unreadable folder or clip, no clips).
)";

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

int run(int argc, char** argv) {
  std::string train, test, cross, format = "msr-action3d", actions_file, plot_path;
  bool json = false;
  int band = -1;
  FeatureOptions f;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--train") train = value();
    else if (a == "--test") test = value();
    else if (a == "--cross-subject") cross = value();
    else if (a == "--format") format = value();
    else if (a == "--band") band = std::stoi(value());
    else if (a == "--actions") actions_file = value();
    else if (a == "--plot") plot_path = value();
    else if (a == "--velocity") f.velocity_weight = std::stof(value());
    else if (a == "--no-center") f.center = false;
    else if (a == "--origin") {
      const std::string v = value();
      if (v == "spine") f.origin = spine;
      else if (v == "shoulder-centre") f.origin = shoulder_center;
      else if (v == "hip-centre") f.origin = hip_center;
      else if (v == "head") f.origin = head;
      else throw std::invalid_argument("--origin: spine, shoulder-centre, hip-centre or head, not '" + v + "'");
    }
    else if (a == "--features") {
      const std::string v = value();
      if (v == "hands") f.set = FeatureSet::hands;
      else if (v == "hands-elbows") f.set = FeatureSet::hands_elbows;
      else if (v == "arms") f.set = FeatureSet::arms;
      else if (v == "body") f.set = FeatureSet::body;
      else throw std::invalid_argument("--features: hands or hands-elbows, not '" + v + "'");
    } else if (a == "--json") json = true;
    else if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else throw std::invalid_argument("unknown argument '" + a + "'");
  }
  if (format != "msr-action3d") throw std::invalid_argument("--format: only msr-action3d is known");
  if (cross.empty() == (train.empty() || test.empty()))
    throw std::invalid_argument("give --cross-subject DIR, or --train DIR and --test DIR");
  std::set<int> actions;
  if (!actions_file.empty()) {
    std::ifstream in(actions_file);
    if (!in) throw std::invalid_argument(actions_file + ": cannot read");
    std::string line;
    int a = 0;
    while (std::getline(in, line))
      if (std::sscanf(line.c_str(), "a%2d", &a) == 1) actions.insert(a);
  }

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
    std::cout << report.dump() << "\n";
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

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::cerr << "beckon eval gestures: " << e.what() << "\n" << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "beckon eval gestures: " << e.what() << "\n";
    return 2;
  }
}
