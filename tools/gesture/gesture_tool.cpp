// beckon-gesture (`beckon gesture train|synthetic|info`): makes and inspects template databases
// for gesture.dtw.
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "beckon/cli/cli.hpp"
#include "beckon/gesture/database.hpp"
#include "beckon/gesture/segmenter.hpp"
#include "beckon/recording/recording.hpp"
#include "beckon/skeleton/bridge.hpp"
#include "beckon/skeleton/msr_action3d.hpp"
#if BECKON_GESTURE_SYNTHETIC
#include "scenario.hpp"
#endif

namespace beckon {
namespace {

namespace fs = std::filesystem;
using namespace gesture;
using namespace skeleton;

struct TrainOptions {
  std::string format, output, label, actions_file, features, origin;
  std::vector<std::string> inputs;
  std::vector<int> subjects;
  bool append = false, whole = false;
  std::string command;  // as typed, for the database's created_by
};

std::set<int> actions_of(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot read");
  std::set<int> actions;
  std::string line;
  int a = 0;
  while (std::getline(in, line))
    if (std::sscanf(line.c_str(), "a%2d", &a) == 1) actions.insert(a);
  return actions;
}

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// One template per clip of an MSR Action3D folder, labelled with the action's name.
std::pair<std::size_t, std::size_t> add_msr_clips(const TrainOptions& o, TemplateDatabase& db) {
  const std::vector<std::string>& inputs = o.inputs;
  const std::vector<int>& subjects = o.subjects;
  const std::string& actions_file = o.actions_file;
  std::size_t added = 0, skipped = 0;
    if (inputs.size() != 1 || !fs::is_directory(inputs[0]))
    throw std::invalid_argument("--format msr-action3d takes one folder of aAA_sSS_eEE_skeleton3D.txt files");
  const std::set<int> actions = actions_file.empty() ? std::set<int>{} : actions_of(actions_file);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(inputs[0]))
    if (const auto m = parse_msr_name(e.path()))
      if ((actions.empty() || actions.count(m->action)) &&
          (subjects.empty() || std::count(subjects.begin(), subjects.end(), m->subject)))
        files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    try {
      const MsrClip clip = read_msr_clip(file);
      db.templates.push_back({msr_action_name(clip.action), features(clip.frames, db.features)});
      db.info.push_back({file.filename().string(), clip.subject});
      ++added;
    } catch (const SkeletonFileError& e) {
      std::cerr << "beckon gesture train: skipped " << file.string() << ": " << e.what() << "\n";
      ++skipped;
    }
  }
  return {added, skipped};
}

// Templates from the Skeleton samples of recordings: each gesture between resting poses, or each
// file whole.
std::pair<std::size_t, std::size_t> add_recordings(const TrainOptions& o, TemplateDatabase& db) {
  const std::vector<std::string>& inputs = o.inputs;
  const std::string& label = o.label;
  const bool whole = o.whole;
  std::size_t added = 0, skipped = 0;
    if (label.empty()) throw std::invalid_argument("--format recording needs --label LABEL");
  for (const std::string& input : inputs) {
    const auto frames = recorded_skeletons(input);
    std::vector<std::vector<SkeletonFrame>> clips;
    if (whole) {
      clips.emplace_back();
      for (const auto& [frame, t] : frames) clips.back().push_back(frame);
    } else {
      RestSegmenter segmenter;
      for (const auto& [frame, t] : frames)
        if (segmenter.push(frame, t) == SegmentEvent::finished) clips.push_back(segmenter.take().frames);
      if (clips.empty())
        std::cerr << "beckon gesture train: " << input
                  << ": no gesture between resting poses (use --whole to take the recording as one)\n";
    }
    int k = 0;
    for (const auto& clip : clips) {
      try {
        db.templates.push_back({label, features(clip, db.features)});
        db.info.push_back({input + "#" + std::to_string(++k), 0});
        ++added;
      } catch (const SkeletonFileError& e) {
        std::cerr << "beckon gesture train: " << input << ": skipped a gesture: " << e.what() << "\n";
        ++skipped;
      }
    }
  }
  return {added, skipped};
}

int train(const TrainOptions& o) {
  TemplateDatabase db;
  if (o.append) {
    if (!fs::exists(o.output)) throw std::invalid_argument("--append: " + o.output + " does not exist");
    db = load_database(o.output);
  } else {
    if (!o.features.empty()) db.features.set = parse_feature_set(o.features);
    if (!o.origin.empty()) db.features.origin = parse_origin(o.origin);
  }
  const auto [added, skipped] = o.format == "msr-action3d" ? add_msr_clips(o, db) : add_recordings(o, db);
  if (db.templates.empty()) throw std::invalid_argument("no templates: nothing usable in the input");
  db.reject_distance = suggested_reject_distance(db.templates, {});
  db.created_by = o.command + " (" + now_text() + ")";
  save_database(db, o.output);
  std::set<std::string> labels;
  for (const Template& t : db.templates) labels.insert(t.label);
  std::printf("%s: %zu templates (%zu added, %zu skipped), %zu classes, reject_distance %.4f\n", o.output.c_str(),
              db.templates.size(), added, skipped, labels.size(), db.reject_distance);
  return cli::kOk;
}

// The template database of the synthetic gestures scenarios can show: variants 0..N-1 of each,
// segmented between resting poses as gesture.dtw segments a live stream.
#if BECKON_GESTURE_SYNTHETIC
int synthetic(const fs::path& output, int variants) {
  TemplateDatabase db;
  const SkeletonFrame body = scenario::standing_pose();
  for (const std::string& label : scenario::synthetic_gestures()) {
    for (int v = 0; v < variants; ++v) {
      std::vector<SkeletonFrame> frames(15, body);  // a second at rest before and after
      const auto g = scenario::synthetic_gesture(label, body, v);
      frames.insert(frames.end(), g.begin(), g.end());
      frames.insert(frames.end(), 15, body);
      RestSegmenter segmenter;
      bool found = false;
      for (std::size_t k = 0; k < frames.size(); ++k)
        if (segmenter.push(frames[k], std::int64_t(k * 1e9 / scenario::kSkeletonRate)) == SegmentEvent::finished) {
          db.templates.push_back({label, features(segmenter.take().frames, db.features)});
          db.info.push_back({"synthetic " + label + " variant " + std::to_string(v), 0});
          found = true;
        }
      if (!found) throw std::runtime_error("synthetic " + label + " variant " + std::to_string(v) + " gives no segment");
    }
  }
  db.reject_distance = suggested_reject_distance(db.templates, {});
  db.created_by = "beckon gesture synthetic --variants " + std::to_string(variants);
  save_database(db, output);
  std::printf("%s: %zu templates, %zu classes, reject_distance %.4f\n", output.c_str(), db.templates.size(),
              scenario::synthetic_gestures().size(), db.reject_distance);
  return cli::kOk;
}

#else
int synthetic(const fs::path&, int) {
  std::cerr << "beckon gesture synthetic: this beckon was built without libsndfile (BECKON_WITH_SNDFILE), which the\n"
               "scenarios' synthetic gestures come with\n";
  return cli::kBadInput;
}
#endif

int info(const std::string& file) {
  const TemplateDatabase db = load_database(file.c_str());
  std::map<std::string, std::pair<int, std::size_t>> classes;  // label -> (count, frames)
  for (const Template& t : db.templates) {
    auto& c = classes[t.label];
    ++c.first;
    c.second += t.sequence.length();
  }
  std::printf("%s\n  created by: %s\n  features: %s (legs at weight %.2f) relative to the %s (%s), min_confidence %.2f, centred %s\n"
              "  %zu templates of %zu dims, reject_distance %.4f\n",
              file.c_str(), db.created_by.c_str(), feature_set_name(db.features.set).c_str(), db.features.leg_weight,
              joint_name(db.features.origin).c_str(), db.features.follow_origin ? "each frame" : "clip median", db.features.min_confidence, db.features.center ? "yes" : "no",
              db.templates.size(), db.templates.front().sequence.dims(), db.reject_distance);
  for (const auto& [label, c] : classes)
    std::printf("  %-22s %3d template(s), %.0f frames on average\n", label.c_str(), c.first,
                static_cast<double>(c.second) / c.first);
  return 0;
}

}  // namespace
}  // namespace beckon

int main(int argc, char** argv) {
  using namespace beckon;
  cli::Command app("beckon gesture", "(train | synthetic | info) ...",
                   "Makes and inspects template databases for gesture.dtw. A database stores its feature settings\n"
                   "and a rejection distance (95th percentile of every template's distance to its nearest same-class\n"
                   "template, x 1.25). Exit 0 done, 2 bad input.");
  app.require_subcommand(1);

  auto t = std::make_shared<TrainOptions>();
  for (int i = 1; i < argc; ++i) t->command += std::string(i > 1 ? " " : "beckon gesture ") + argv[i];
  CLI::App* train_cmd = cli::subcommand(
      app, "train",
      "--format msr-action3d DIR -o DB [--actions FILE] [--subjects 1,3,...] [--features F] [--origin J]\n"
      "       beckon gesture train --format recording FILE... --label LABEL -o DB [--append] [--whole]",
      "Makes a template database for gesture.dtw from skeleton clips or recordings.\n"
      "msr-action3d: one template per clip of DIR, labelled with the action's name (high_arm_wave, ...);\n"
      "  --actions keeps the actions of an ActionSet file, --subjects those subjects.\n"
      "recording: templates from Skeleton samples recorded with `beckon record`: each gesture the\n"
      "  resting-pose segmentation finds (as gesture.dtw would), or each file whole with --whole; --append\n"
      "  adds them to an existing DB (its feature settings are kept).");
  train_cmd->add_option("--format", t->format, "what the inputs are")->required()->check(CLI::IsMember({"msr-action3d", "recording"}));
  train_cmd->add_option("INPUT", t->inputs, "a folder of clips (msr-action3d) or recordings")->required();
  train_cmd->add_option("-o,--output", t->output, "the database to write")->type_name("DB")->required();
  train_cmd->add_option("--label", t->label, "the class of every template (recording)");
  train_cmd->add_option("--actions", t->actions_file, "only the actions listed in an ActionSet file")->type_name("FILE");
  train_cmd->add_option("--subjects", t->subjects, "only these subjects (msr-action3d)")->delimiter(',')->type_name("1,3,...");
  train_cmd->add_option("--features", t->features, "hands, hands-elbows, arms or body");
  train_cmd->add_option("--origin", t->origin, "spine, shoulder-centre, hip-centre or head");
  train_cmd->add_flag("--append", t->append, "add to an existing database");
  train_cmd->add_flag("--whole", t->whole, "each recording is one template (no segmentation)");

  fs::path synthetic_output;
  int variants = 5;
  CLI::App* synthetic_cmd = cli::subcommand(
      app, "synthetic", "-o DB [--variants N]",
      "Writes the template database of the synthetic gestures scenarios show.\n"
      "The gestures are high_arm_wave, forward_punch, horizontal_arm_wave and side_boxing: variants 0..N-1\n"
      "of each, segmented between resting poses as gesture.dtw segments a live stream. Scenario events\n"
      "use variant 7 unless they say otherwise, so they are never one of the templates.");
  synthetic_cmd->add_option("-o,--output", synthetic_output, "the database to write")->type_name("DB")->required();
  synthetic_cmd->add_option("--variants", variants, "variants of each gesture")->check(cli::between(1, 100));

  std::string info_file;
  CLI::App* info_cmd = cli::subcommand(app, "info", "DB", "What a template database holds.");
  info_cmd->add_option("DB", info_file, "the database")->required();

  if (const auto done = cli::parse(app, argc, argv)) return *done;
  try {
    if (train_cmd->parsed()) {
      if (t->format == "recording" && t->label.empty()) throw std::invalid_argument("--format recording needs --label LABEL");
      return train(*t);
    }
    if (synthetic_cmd->parsed()) return synthetic(synthetic_output, variants);
    return info(info_file);
  } catch (const std::exception& e) {  // bad arguments, DatabaseError, RecordingError: bad input files
    std::cerr << "beckon gesture: " << e.what() << "\n";
    return cli::kBadInput;
  }
}
