// beckon scenario gestures -o DB [--variants N]: the template database for the synthetic gestures.
// beckon scenario generate ...: a scenario set from recorded speech and skeleton clips (below).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "beckon/gesture/database.hpp"
#include "beckon/gesture/features.hpp"
#include "scenario.hpp"
#include "beckon/gesture/segmenter.hpp"

namespace fs = std::filesystem;
using namespace beckon;
using namespace beckon::gesture;
using namespace beckon::skeleton;

namespace {

constexpr const char* kUsage = R"(usage: beckon scenario gestures -o DB [--variants N]
  Writes a gesture template database of the synthetic gestures scenarios can show
  (high_arm_wave, forward_punch, horizontal_arm_wave, side_boxing): variants 0..N-1 (default 5)
  of each, segmented between resting poses as gesture.dtw segments a live stream. Scenario events
  use variant 7 unless they say otherwise, so they are never one of the templates.

usage: beckon scenario generate --speech DIR --skeleton DIR -o OUTDIR [--test-subjects 1,2,...]
                                [--segmentation clips|rest] [--templates all|commands]
  Mixes recorded speech (DIR/gsc and DIR/robotwords: ../shared/data/speech) and MSR Action3D
  skeleton clips (../shared/data/skeleton/msr-action3d) into seed 000's pairs, with the expected
  outcome of each, and writes OUTDIR/sNN/generated.yaml per test subject (default: every subject)
  for `beckon eval scenario`:
    agreeing       a clip of a command's gesture with a recording of the same command's word
    conflicting    a gesture with a different command's word: the more confident one must win;
                   a stop gesture with another word: stop
    complementary  "go" with a pointing (made from the test subject's own body), both orders
    distractor     a clip of an action that means no command, no words: the robot must not move
  Subject NN's file uses only its clips; its template database, OUTDIR/sNN/gestures.json, holds
  every other subject's (leave one subject out), so no clip is recognised by itself.
  Words: go stop left right (gsc), front back left right stop (robotwords); gestures as
  fusion.integrator's default table (high_arm_wave and two_hand_wave stop, forward_punch forward,
  draw_x backward, horizontal_arm_wave left, side_boxing right).
  --segmentation: clips (default) tells gesture.dtw where each recorded clip starts and ends, as
  the dataset is cut; rest makes it find the gesture between resting poses, as it does live.
  --templates: all (default) keeps every MSR action in the database, so a movement that means
  nothing can be recognised as such; commands keeps only the eight that fusion's default table
  maps to commands (the six above, draw_tick and draw_circle), as seed 000's database did.
Exit codes: 0 written, 2 bad input.
)";

int make_gestures(int argc, char** argv) {
  fs::path output;
  int variants = 5;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-o" && i + 1 < argc) output = argv[++i];
    else if (a == "--variants" && i + 1 < argc) variants = std::atoi(argv[++i]);
    else throw std::invalid_argument("unknown argument '" + a + "'");
  }
  if (output.empty() || variants < 1 || variants > 100) throw std::invalid_argument("give -o DB and --variants 1..100");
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
  db.created_by = "beckon scenario gestures --variants " + std::to_string(variants);
  save_database(db, output);
  std::printf("%s: %zu templates, %zu classes, reject_distance %.4f\n", output.c_str(), db.templates.size(),
              scenario::synthetic_gestures().size(), db.reject_distance);
  return 0;
}


// --- generate ------------------------------------------------------------------------------

std::vector<int> int_list(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end || v < 1 || v > 99) throw std::invalid_argument("'" + text + "' is not a list of subjects");
    out.push_back(int(v));
  }
  return out;
}

std::vector<fs::path> wavs_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".wav") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

int clip_subject(const fs::path& file) {
  const auto m = parse_msr_name(file);
  return m ? m->subject : 0;
}

std::string yaml_quote(const std::string& s) { return "'" + s + "'"; }

int generate(int argc, char** argv) {
  fs::path speech_dir, skeleton_dir, out_dir;
  std::vector<int> test_subjects;  // empty: every subject, one at a time
  std::string segmentation = "clips", templates = "all";
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
    if (a == "--speech") speech_dir = argv[++i];
    else if (a == "--skeleton") skeleton_dir = argv[++i];
    else if (a == "-o") out_dir = argv[++i];
    else if (a == "--test-subjects") test_subjects = int_list(argv[++i]);
    else if (a == "--segmentation") segmentation = argv[++i];
    else if (a == "--templates") templates = argv[++i];
    else throw std::invalid_argument("unknown argument '" + a + "'");
  }
  if (templates != "all" && templates != "commands")
    throw std::invalid_argument("--templates is all or commands, not '" + templates + "'");
  if (segmentation != "clips" && segmentation != "rest")
    throw std::invalid_argument("--segmentation is clips or rest, not '" + segmentation + "'");
  if (speech_dir.empty() || skeleton_dir.empty() || out_dir.empty())
    throw std::invalid_argument("give --speech DIR --skeleton DIR -o OUTDIR");
  if (!fs::is_directory(skeleton_dir)) throw std::invalid_argument(skeleton_dir.string() + " is not a folder");
  speech_dir = fs::absolute(speech_dir), skeleton_dir = fs::absolute(skeleton_dir);
  fs::create_directories(out_dir);

  // Speech recordings per command, and the gesture classes that mean each command.
  std::map<std::string, std::vector<fs::path>> words;
  const auto add_words = [&](const std::string& command, const fs::path& dir) {
    for (const fs::path& f : wavs_in(dir)) words[command].push_back(f);
  };
  add_words("go", speech_dir / "gsc/go");
  for (const char* w : {"stop", "left", "right"}) add_words(w, speech_dir / "gsc" / w), add_words(w, speech_dir / "robotwords" / w);
  add_words("forward", speech_dir / "robotwords/front");
  add_words("backward", speech_dir / "robotwords/back");
  for (const auto& [command, files] : words)
    if (files.empty()) throw std::invalid_argument("no recordings of '" + command + "' under " + speech_dir.string());
  const std::map<int, std::string> gesture_command = {{1, "stop"},     {11, "stop"},    {5, "forward"},
                                                      {7, "backward"}, {2, "left"},     {12, "right"}};

  std::vector<fs::path> files;
  std::set<int> subjects;
  for (const auto& e : fs::directory_iterator(skeleton_dir))
    if (const auto m = parse_msr_name(e.path())) files.push_back(e.path()), subjects.insert(m->subject);
  std::sort(files.begin(), files.end());
  if (test_subjects.empty()) test_subjects.assign(subjects.begin(), subjects.end());
  if (files.empty()) throw std::invalid_argument("no MSR Action3D clips in " + skeleton_dir.string());

  // Deterministic pairing: each command's recordings are used in turn, across all subjects.
  std::map<std::string, std::size_t> next_word;
  const auto word = [&](const std::string& command) {
    const auto& pool = words.at(command);
    return pool[next_word[command]++ % pool.size()];
  };
  const fs::path source_dir = fs::path(BECKON_SOURCE_DIR);
  int n = 0, written = 0, conflict = 0, pointing = 0;
  for (const int test : test_subjects) {
    // Templates from every other subject; test clips from this one (leave one subject out).
    TemplateDatabase db;
    struct TestClip {
      fs::path file;
      std::string command;
      double duration_s;
    };
    std::vector<TestClip> clips;
    std::vector<fs::path> distractors;  // this subject's clips of actions that mean nothing here
    for (const fs::path& file : files) {
      try {
        const MsrClip clip = read_msr_clip(file);
        if (clip.subject != test && (templates == "all" || gesture_command.count(clip.action) ||
                                     clip.action == 8 || clip.action == 9)) {
          db.templates.push_back({msr_action_name(clip.action), features(clip.frames, db.features)});
          db.info.push_back({file.filename().string(), clip.subject});
        } else if (gesture_command.count(clip.action)) {
          clips.push_back({file, gesture_command.at(clip.action), double(clip.frames.size()) / scenario::kSkeletonRate});
        } else if (clip.subject == test && clip.action != 8 && clip.action != 9 && clip.instance == 1) {
          distractors.push_back(file);
        }
      } catch (const SkeletonFileError& e) {
        if (clip_subject(file) == test) std::cerr << "beckon scenario generate: skipped " << file.string() << ": " << e.what() << "\n";
      }
    }
    if (db.templates.empty() || clips.empty()) {
      std::cerr << "beckon scenario generate: subject " << test << ": no test clips or no templates, skipped\n";
      continue;
    }
    char name[16];
    std::snprintf(name, sizeof name, "s%02d", test);
    const fs::path dir = out_dir / name;
    fs::create_directories(dir);
    // The threshold for people the templates have not seen: nearest same-class templates of
    // other subjects (a subject's own repetitions are much closer than a new person's).
    std::vector<int> template_subjects;
    for (const TemplateInfo& i : db.info) template_subjects.push_back(i.subject);
    db.reject_distance = suggested_reject_distance(db.templates, template_subjects, {});
    db.created_by = "beckon scenario generate (every subject but " + std::to_string(test) + ")";
    save_database(db, dir / "gestures.json");

    std::ostringstream y;
    y << "# Generated by: beckon scenario generate --speech " << speech_dir.string() << " --skeleton "
      << skeleton_dir.string() << "\n# Subject " << test << "'s clips; gestures.json holds every other subject's."
      << " Run: beckon eval scenario " << (dir / "generated.yaml").string() << "\n";
    y << "beckon-scenario: 1\ndeployment: " << (source_dir / "configs/turtlebot-sim.yaml").string()
      << "\ninputs: {audio: recordings, skeleton: camera}\nset:\n  - gestures.database=./gestures.json\n"
      << "  - grammar.grammar=" << (source_dir / "configs/grammars/command-words.gram").string() << "\n"
      << "  - ears.grammar=" << (source_dir / "configs/grammars/command-words.gram").string() << "\n"
      << "  - gestures.segmentation=" << segmentation << "\n  - fusion.go_distance=0.5\ncases:\n";
    const auto start_case = [&](const std::string& group, const std::string& what) {
      y << "  - name: " << yaml_quote(group + "-" + std::to_string(++n) + "-" + what) << "\n    group: " << group << "\n";
    };
    // Speech as the gesture ends: people speak as they move, and both then fall in one window.
    const auto speech_at = [](const TestClip& c) { return std::max(0.5, 0.5 + c.duration_s - 1.0); };
    const std::vector<std::string> commands = {"forward", "backward", "left", "right", "stop"};
    for (const TestClip& c : clips) {
      const fs::path w = word(c.command);
      start_case("agreeing", c.command + "-" + c.file.stem().string());
      y << "    events:\n      - {at: 0.5, skeleton: " << yaml_quote(c.file.string()) << "}\n      - {at: "
        << speech_at(c) << ", speech: " << yaml_quote(w.string()) << "}\n    expect: [{action: " << c.command << "}]\n";
      // The same clip with a different command's word; a stop gesture answers every word with stop.
      const auto own = std::find(commands.begin(), commands.end(), c.command) - commands.begin();
      const std::string other = commands[(own + 1 + conflict++ % 3) % 4];
      const fs::path ow = word(other);
      start_case("conflicting", other + "-vs-" + c.command + "-" + c.file.stem().string());
      y << "    events:\n      - {at: 0.5, skeleton: " << yaml_quote(c.file.string()) << "}\n      - {at: "
        << speech_at(c) << ", speech: " << yaml_quote(ow.string()) << "}\n";
      if (c.command == "stop") y << "    expect: [{action: stop}]\n";
      else y << "    winner: {speech: " << other << ", gesture: " << c.command << "}\n";
    }
    // Complementary: "go" and a pointing made on this subject's own body, in both orders.
    const std::vector<double> angles = {-60, -30, 30, 60};
    for (int k = 0; k < 4; ++k, ++pointing) {
      const double angle = angles[pointing % angles.size()];
      const TestClip& body = clips[std::size_t(k * 5) % clips.size()];
      const fs::path w = word("go");
      const bool go_first = pointing % 2 == 0;
      start_case("complementary", std::string(go_first ? "go-then-point" : "point-then-go") + "-" +
                                      std::to_string(int(angle)));
      y << "    person: " << yaml_quote(body.file.string()) << "\n    events:\n";
      if (go_first)
        y << "      - {at: 0.5, speech: " << yaml_quote(w.string()) << "}\n      - {at: 1.8, point: " << angle << "}\n";
      else
        y << "      - {at: 0.5, point: " << angle << "}\n      - {at: 2.2, speech: " << yaml_quote(w.string()) << "}\n";
      y << "    expect: [{action: go, angle: " << -angle << "}]\n";
    }
    // Distractors: a movement that means no command (bend, jogging, golf swing, ...), no words:
    // the robot must not move. Six per subject, the actions in turn.
    for (std::size_t k = 0; k < 6 && !distractors.empty(); ++k) {
      const fs::path& d = distractors[(k * 2 + std::size_t(test)) % distractors.size()];
      const auto m = parse_msr_name(d);
      start_case("distractor", msr_action_name(m->action) + "-" + d.stem().string());
      y << "    events:\n      - {at: 0.5, skeleton: " << yaml_quote(d.string()) << "}\n    expect: []\n";
    }
    std::ofstream(dir / "generated.yaml") << y.str();
    ++written;
  }
  std::printf("%s: %d cases in %d files (%s/sNN/generated.yaml)\n", out_dir.c_str(), n, written, out_dir.c_str());
  return written ? 0 : 2;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "";
  try {
    if (command == "gestures") return make_gestures(argc, argv);
    if (command == "generate") return generate(argc, argv);
    if (command == "-h" || command == "--help") {
      std::cout << kUsage;
      return 0;
    }
    std::cerr << kUsage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "beckon scenario " << command << ": " << e.what() << "\n";
    return 2;
  }
}
