// beckon-gesture (run as `beckon gesture`): makes and inspects template databases for gesture.dtw.
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "beckon/recording/recording.hpp"
#include "beckon/gesture/database.hpp"
#include "beckon/skeleton/msr_action3d.hpp"
#include "beckon/gesture/segmenter.hpp"
#include "beckon/skeleton/bridge.hpp"

namespace fs = std::filesystem;
using namespace beckon::gesture;
using namespace beckon::skeleton;

namespace {

constexpr const char* kUsage =
    R"(usage: beckon gesture train --format msr-action3d DIR -o DB [--actions FILE] [--subjects 1,3,...]
                             [--features hands|hands-elbows|arms|body] [--origin spine|shoulder-centre|...]
       beckon gesture train --format recording FILE... --label LABEL -o DB [--append] [--whole]
       beckon gesture info DB
train, msr-action3d: one template per clip of DIR, labelled with the action's name
  (high_arm_wave, ...); --actions keeps the actions of an ActionSet file, --subjects those subjects.
train, recording: templates from Skeleton samples recorded with `beckon record`: each gesture the
  resting-pose segmentation finds (as gesture.dtw would), or each file whole with --whole; --append
  adds them to an existing DB (its feature settings are kept).
The database stores the feature settings and a rejection distance (95th percentile of every
template's distance to its nearest same-class template, x 1.25). Exit 0 done, 2 bad input.
)";

std::vector<int> int_list(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ','))
    try {
      out.push_back(std::stoi(item));
    } catch (const std::exception&) {
      throw std::invalid_argument("'" + item + "' is not a number");
    }
  return out;
}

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

int train(int argc, char** argv) {
  std::string format, output, label, actions_file;
  std::vector<std::string> inputs;
  std::vector<int> subjects;
  bool append = false, whole = false;
  FeatureOptions f;
  std::string command = "beckon gesture train";
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    command += " " + a;
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      command += std::string(" ") + argv[i + 1];
      return argv[++i];
    };
    if (a == "--format") format = value();
    else if (a == "-o" || a == "--output") output = value();
    else if (a == "--label") label = value();
    else if (a == "--actions") actions_file = value();
    else if (a == "--subjects") subjects = int_list(value());
    else if (a == "--features") f.set = parse_feature_set(value());
    else if (a == "--origin") f.origin = parse_origin(value());
    else if (a == "--append") append = true;
    else if (a == "--whole") whole = true;
    else if (a.rfind("--", 0) == 0) throw std::invalid_argument("unknown option '" + a + "'");
    else inputs.push_back(a);
  }
  if (output.empty()) throw std::invalid_argument("-o DB is required");
  if (inputs.empty()) throw std::invalid_argument("give the clips to train from");
  TemplateDatabase db;
  if (append) {
    if (!fs::exists(output)) throw std::invalid_argument("--append: " + output + " does not exist");
    db = load_database(output);
  } else {
    db.features = f;
  }
  std::size_t added = 0, skipped = 0;
  if (format == "msr-action3d") {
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
  } else if (format == "recording") {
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
  } else {
    throw std::invalid_argument("--format must be msr-action3d or recording");
  }
  if (db.templates.empty()) throw std::invalid_argument("no templates: nothing usable in the input");
  db.reject_distance = suggested_reject_distance(db.templates, {});
  db.created_by = command + " (" + now_text() + ")";
  save_database(db, output);
  std::set<std::string> labels;
  for (const Template& t : db.templates) labels.insert(t.label);
  std::printf("%s: %zu templates (%zu added, %zu skipped), %zu classes, reject_distance %.4f\n", output.c_str(),
              db.templates.size(), added, skipped, labels.size(), db.reject_distance);
  return 0;
}

int info(int argc, char** argv) {
  if (argc != 3) throw std::invalid_argument("usage: beckon gesture info DB");
  const TemplateDatabase db = load_database(argv[2]);
  std::map<std::string, std::pair<int, std::size_t>> classes;  // label -> (count, frames)
  for (const Template& t : db.templates) {
    auto& c = classes[t.label];
    ++c.first;
    c.second += t.sequence.length();
  }
  std::printf("%s\n  created by: %s\n  features: %s (legs at weight %.2f) relative to the %s (%s), min_confidence %.2f, centred %s\n"
              "  %zu templates of %zu dims, reject_distance %.4f\n",
              argv[2], db.created_by.c_str(), feature_set_name(db.features.set).c_str(), db.features.leg_weight,
              joint_name(db.features.origin).c_str(), db.features.follow_origin ? "each frame" : "clip median", db.features.min_confidence, db.features.center ? "yes" : "no",
              db.templates.size(), db.templates.front().sequence.dims(), db.reject_distance);
  for (const auto& [label, c] : classes)
    std::printf("  %-22s %3d template(s), %.0f frames on average\n", label.c_str(), c.first,
                static_cast<double>(c.second) / c.first);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string command = argc > 1 ? argv[1] : "";
    if (command == "train") return train(argc, argv);
    if (command == "info") return info(argc, argv);
    std::cout << kUsage;
    return command == "--help" || command == "-h" ? 0 : 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "beckon gesture: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {  // DatabaseError, RecordingError: bad input files
    std::cerr << "beckon gesture: " << e.what() << "\n";
    return 2;
  }
}
