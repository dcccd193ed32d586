// `beckon eval handpose`: seed 004's hand-pose recognition scored on labelled clouds, training on
// one set of people and testing on another (synthetic or real captures, same layout).
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "beckon/handpose/training.hpp"
#include "beckon/text/format.hpp"
#include "beckon/json.hpp"
#include "beckon/plot/confusion.hpp"
#include "beckon/plot/stats.hpp"
#include "eval.hpp"

namespace beckon::eval {
namespace {

namespace fs = std::filesystem;
using namespace handpose;

struct HandposeOptions {
  std::string train, test, poses, hand, distance = "chi_square", index = "brute_force",
                                        crop = "scan", plot, descriptor = "esf";
  bool no_wrist_cut = false;
  int k = 10;
  bool json = false;
  TrainOptions training;
};


int run_handpose(HandposeOptions o) {
  Selection selection;
  selection.labels = text::split(o.poses, ',');
  if (!o.hand.empty()) {
    selection.hand = pointing::parse_side(o.hand);
    if (!selection.hand)
      throw std::invalid_argument("--hand: '" + o.hand + "' is not left or right");
  }
  const auto distance = parse_distance(o.distance);
  const auto index = parse_index(o.index);
  if (!distance || !index)
    throw std::invalid_argument("--distance l1|chi_square, --index brute_force|kdtree");
  o.training.distance = *distance;
  o.training.extraction.descriptor = *parse_descriptor(o.descriptor);
  o.training.extraction.wrist_cut = !o.no_wrist_cut;
  const auto started = std::chrono::steady_clock::now();
  // A folder is trained here with the options given; a file is a database trained before.
  Database db = fs::is_directory(o.train)
                    ? handpose::train(Dataset::load(o.train), selection, o.training)
                    : Database::load(o.train);
  const double train_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const Classifier classifier(std::move(db), {.k = o.k, .index = *index});
  const Dataset test = Dataset::load(o.test);
  const Evaluation ev = evaluate(classifier, test, selection,
                                 o.crop == "kdtree" ? CropMethod::kdtree : CropMethod::scan,
                                 [&](int done, int total) {
                                   if (!o.json && done % 200 == 0)
                                     std::fprintf(stderr, "  %d / %d clouds\n", done, total);
                                 });
  if (ev.n == 0) throw std::invalid_argument(o.test + ": no selected clouds to classify");

  Json report = Json::object();
  report["n"] = Json(static_cast<std::int64_t>(ev.n));
  report["correct"] = Json(static_cast<std::int64_t>(ev.correct));
  report["accuracy"] = Json(static_cast<double>(ev.correct) / ev.n);
  report["rejected"] = Json(static_cast<std::int64_t>(ev.rejected));
  report["no_hand"] = Json(static_cast<std::int64_t>(ev.no_hand));
  report["frame_ms_p50"] = Json(plot::percentile(ev.frame_ms, 0.5));
  report["frame_ms_p95"] = Json(plot::percentile(ev.frame_ms, 0.95));
  report["models"] = Json(static_cast<std::int64_t>(classifier.database().models.size()));
  report["distance"] = Json(std::string(to_string(classifier.database().distance)));
  report["index"] = Json(std::string(to_string(*index)));
  report["crop"] = Json(o.crop);
  report["descriptor"] = Json(std::string(to_string(classifier.database().extraction.descriptor)));
  report["wrist_cut"] = Json(classifier.database().extraction.wrist_cut);
  report["voxel_m"] = Json(classifier.database().extraction.voxel_m);
  report["depth_scale"] = Json(classifier.database().extraction.depth_scale);
  report["k"] = Json(static_cast<std::int64_t>(o.k));
  report["reject_distance"] = Json(classifier.database().reject_distance);
  report["train_s"] = Json(train_s);
  std::vector<std::string> labels;
  Json classes = Json::object();
  for (const auto& [label, pc] : ev.per_class) {
    classes[label] = Json(static_cast<double>(pc.first) / pc.second);
    labels.push_back(label);
  }
  report["per_class"] = std::move(classes);
  std::vector<std::string> columns = labels;
  columns.push_back("rejected");
  Json matrix = Json::object();
  std::vector<std::vector<int>> counts(labels.size(), std::vector<int>(columns.size(), 0));
  for (std::size_t r = 0; r < labels.size(); ++r) {
    Json row = Json::object();
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (const auto it = ev.confusion.find({labels[r], columns[c]}); it != ev.confusion.end()) {
        row[columns[c]] = Json(static_cast<std::int64_t>(it->second));
        counts[r][c] = it->second;
      }
    matrix[labels[r]] = std::move(row);
  }
  report["confusion"] = std::move(matrix);
  if (!o.plot.empty()) {
    char title[160];
    std::snprintf(title, sizeof title,
                  "hand poses (synthetic people unseen in training): %.1f%% (n=%d)",
                  100.0 * ev.correct / ev.n, ev.n);
    plot::write_confusion_png(o.plot, title, labels, columns, counts);
  }
  if (o.json) {
    std::cout << json::dump(report) << "\n";
    return 0;
  }
  std::printf("n %d, correct %d, accuracy %.1f %%, rejected %d (no hand %d)\n", ev.n, ev.correct,
              100.0 * ev.correct / ev.n, ev.rejected, ev.no_hand);
  std::printf("per frame (crop + cluster + VFH + k-NN): p50 %.1f ms, p95 %.1f ms\n",
              plot::percentile(ev.frame_ms, 0.5), plot::percentile(ev.frame_ms, 0.95));
  for (std::size_t r = 0; r < labels.size(); ++r) {
    std::printf("  %-10.10s", labels[r].c_str());
    for (std::size_t c = 0; c < columns.size(); ++c) std::printf(" %4d", counts[r][c]);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

void add_handpose(CLI::App& eval, std::vector<Evaluator>& out) {
  auto o = std::make_shared<HandposeOptions>();
  CLI::App* cmd = cli::subcommand(
      eval, "handpose", "--train (DIR | DB.json) --test DIR [--json] [--plot PNG] [options]",
      "Classifies every test cloud's hand (crop, cluster, VFH, distance-weighted k-NN) and prints "
      "n,\n"
      "correct, accuracy, per-class accuracy, the confusion matrix (with a 'rejected' column) and "
      "the\n"
      "time per frame (p50, p95). --train takes a dataset folder (trained here) or a database.\n"
      "Exit codes: 0 done, 2 bad input.");
  cmd->add_option("--train", o->train, "dataset folder or database")->required();
  cmd->add_option("--test", o->test, "dataset folder")->required()->type_name("DIR");
  cmd->add_option("--poses", o->poses, "only these poses (comma-separated)");
  cmd->add_option("--hand", o->hand, "only this hand: left or right");
  cmd->add_option("--distance", o->distance, "l1 or chi_square (when --train is a folder)")
      ->check(CLI::IsMember({"l1", "chi_square"}));
  cmd->add_option("--index", o->index, "brute_force or kdtree (FLANN)")
      ->check(CLI::IsMember({"brute_force", "kdtree"}));
  cmd->add_option("--crop", o->crop, "scan or kdtree (seed 004's radius search)")
      ->check(CLI::IsMember({"scan", "kdtree"}));
  cmd->add_option("-k", o->k, "neighbours that vote")->check(CLI::Range(1, 1000));
  o->training.extraction.voxel_m = 0.005;
  cmd->add_option("--descriptor", o->descriptor,
                  "esf (beckon's default) or vfh (seed 004), when --train is a folder")
      ->check(CLI::IsMember({"esf", "vfh"}));
  cmd->add_flag("--no-wrist-cut", o->no_wrist_cut,
                "keep the forearm in the hand's cluster (seed 004)");
  cmd->add_option("--crop-radius", o->training.extraction.crop_radius_m, "m around the hand joint")
      ->check(cli::at_least(0.01));
  cmd->add_option("--depth-scale", o->training.extraction.depth_scale,
                  "the hand's depth about its centroid, scaled before describing (1 = as seen)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--voxel", o->training.extraction.voxel_m, "voxel grid leaf, m (0 = none)")
      ->check(cli::at_least(0));
  cmd->add_option("--normal-radius", o->training.extraction.normal_radius_m, "m")
      ->check(cli::at_least(0.002));
  cmd->add_option("--outlier-neighbours", o->training.extraction.outlier_neighbours,
                  "statistical outlier removal (0 = none)")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--reject-factor", o->training.reject_factor,
                  "rejection threshold factor (0 = never)")
      ->check(cli::at_least(0));
  cmd->add_flag("--json", o->json, "print exactly one JSON object");
  cmd->add_option("--plot", o->plot, "the confusion matrix as a picture")->type_name("PNG");
  out.push_back({cmd, [o] {
                   try {
                     return run_handpose(*o);
                   } catch (const std::exception& e) {
                     std::cerr << "beckon eval handpose: " << e.what() << "\n";
                     return cli::kBadInput;
                   }
                 }});
}

}  // namespace beckon::eval
