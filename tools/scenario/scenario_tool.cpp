// beckon-scenario (`beckon scenario generate`): a scenario set from recorded speech and skeleton
// clips. (The synthetic gestures' templates: `beckon gesture synthetic`.)
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "beckon/cli/cli.hpp"
#include "beckon/gesture/database.hpp"
#include "beckon/gesture/features.hpp"
#include "scenario.hpp"
#include "beckon/gesture/segmenter.hpp"

namespace fs = std::filesystem;
using namespace beckon;
using namespace beckon::gesture;
using namespace beckon::skeleton;

namespace {

// --- generate ------------------------------------------------------------------------------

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

struct GenerateOptions {
  fs::path speech_dir, skeleton_dir, out_dir;
  std::vector<int> test_subjects;  // empty: every subject, one at a time
  std::string segmentation = "clips", templates = "all";
};

int generate(GenerateOptions o) {
  fs::path &speech_dir = o.speech_dir, &skeleton_dir = o.skeleton_dir, &out_dir = o.out_dir;
  std::vector<int>& test_subjects = o.test_subjects;
  const std::string &segmentation = o.segmentation, &templates = o.templates;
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
  cli::Command app("beckon scenario", "generate ...", "Makes scenario sets (docs/scenarios.md). Exit codes: 0 written, 2 bad input.");
  app.require_subcommand(1);
  GenerateOptions o;
  CLI::App* generate_cmd = cli::subcommand(
      app, "generate",
      "--speech DIR --skeleton DIR -o OUTDIR [--test-subjects 1,2,...] [--segmentation clips|rest]\n"
      "                                [--templates all|commands]",
      "Mixes recorded speech (DIR/gsc and DIR/robotwords: ../shared/data/speech) and MSR Action3D\n"
      "skeleton clips (../shared/data/skeleton/msr-action3d) into seed 000's pairs, with the expected\n"
      "outcome of each, and writes OUTDIR/sNN/generated.yaml per test subject (default: every subject)\n"
      "for `beckon eval scenario`:\n"
      "  agreeing       a clip of a command's gesture with a recording of the same command's word\n"
      "  conflicting    a gesture with a different command's word: the more confident one must win;\n"
      "                 a stop gesture with another word: stop\n"
      "  complementary  \"go\" with a pointing (made from the test subject's own body), both orders\n"
      "  distractor     a clip of an action that means no command, no words: the robot must not move\n"
      "Subject NN's file uses only its clips; its template database, OUTDIR/sNN/gestures.json, holds\n"
      "every other subject's (leave one subject out), so no clip is recognised by itself.\n"
      "Words: go stop left right (gsc), front back left right stop (robotwords); gestures as\n"
      "fusion.integrator's default table (high_arm_wave and two_hand_wave stop, forward_punch forward,\n"
      "draw_x backward, horizontal_arm_wave left, side_boxing right).\n"
      "--segmentation: clips (default) tells gesture.dtw where each recorded clip starts and ends, as\n"
      "the dataset is cut; rest makes it find the gesture between resting poses, as it does live.\n"
      "--templates: all (default) keeps every MSR action in the database, so a movement that means\n"
      "nothing can be recognised as such; commands keeps only the eight that fusion's default table\n"
      "maps to commands (the six above, draw_tick and draw_circle), as seed 000's database did.");
  generate_cmd->add_option("--speech", o.speech_dir, "folder of the speech corpora (gsc/, robotwords/)")->type_name("DIR")->required();
  generate_cmd->add_option("--skeleton", o.skeleton_dir, "folder of MSR Action3D clips")->type_name("DIR")->required();
  generate_cmd->add_option("-o,--output", o.out_dir, "where the scenario files go")->type_name("OUTDIR")->required();
  generate_cmd->add_option("--test-subjects", o.test_subjects, "subjects to make test files for (default: all)")
      ->delimiter(',')
      ->type_name("1,2,...")
      ->check(cli::between(1, 99));
  generate_cmd->add_option("--segmentation", o.segmentation, "clips or rest")->check(CLI::IsMember({"clips", "rest"}));
  generate_cmd->add_option("--templates", o.templates, "all or commands")->check(CLI::IsMember({"all", "commands"}));
  if (const auto done = cli::parse(app, argc, argv)) return *done;
  try {
    return generate(o);
  } catch (const std::exception& e) {
    std::cerr << "beckon scenario generate: " << e.what() << "\n";
    return cli::kBadInput;
  }
}
