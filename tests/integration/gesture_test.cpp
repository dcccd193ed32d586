// Gestures end to end, as users run them: `beckon gesture train`, `beckon eval gestures`,
// skeleton.file -> gesture.dtw deployments (pre-segmented clips and resting-pose segmentation),
// `beckon record` and replay.file, and bad input (truncated clips, a ten-minute clip, a missing
// database). Clips are MSR Action3D text files made here from arm kinematics, so the tests run
// without ../shared; the shared recordings are used when present.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

constexpr int kDomainRecord = 230;

// Joint positions in the Kinect's skeleton space (x to the sensor's left = the person's right,
// y up, z away from the sensor), a person 2.5 m away facing it.
struct P {
  double x, y, z;
};

enum class Move { right_side, left_forward, both_forward };

// MSR Action3D frames, one per arm angle (degrees from straight down).
std::string frames_text(Move move, const std::vector<double>& angles_deg, double lean = 0) {
  std::ostringstream out;
  for (const double angle_deg : angles_deg) {
    const double a = angle_deg * std::numbers::pi / 180.0;
    const P sc{lean, 0.40, 2.5}, ls{-0.18 + lean, 0.38, 2.5}, rs{0.18 + lean, 0.38, 2.5};
    const auto arm = [&](P s, bool raised, bool side, double sign) {
      const P dir = !raised ? P{0, -1, 0}
                            : side ? P{sign * std::sin(a), -std::cos(a), 0} : P{0, -std::cos(a), -std::sin(a)};
      const auto at = [&](double l) { return P{s.x + l * dir.x, s.y + l * dir.y, s.z + l * dir.z}; };
      return std::array<P, 3>{at(0.28), at(0.53), at(0.61)};  // elbow, wrist, hand
    };
    const bool right = move == Move::right_side || move == Move::both_forward;
    const bool left = move == Move::left_forward || move == Move::both_forward;
    const auto r = arm(rs, right, move == Move::right_side, +1);
    const auto l = arm(ls, left, false, -1);
    const P joints[20] = {ls,  rs,  sc, {lean, 0.2, 2.5}, {-0.1 + lean, -0.02, 2.5}, {0.1 + lean, -0.02, 2.5},
                          {lean, 0, 2.5}, l[0], r[0], l[1], r[1], l[2], r[2], {-0.1, -0.45, 2.5}, {0.1, -0.45, 2.5},
                          {-0.1, -0.85, 2.5}, {0.1, -0.85, 2.5}, {-0.1, -0.9, 2.4}, {0.1, -0.9, 2.4},
                          {lean, 0.65, 2.5}};
    for (const P& j : joints) out << j.x << " " << j.y << " " << j.z << " 1\n";
  }
  return out.str();
}

// One clip: `rest` frames at rest, the arm(s) raised to `peak` degrees and lowered over `frames`
// frames, `rest` frames at rest again.
std::string clip_text(Move move, int frames, double peak_deg, int rest = 6, double lean = 0) {
  std::vector<double> angles(static_cast<std::size_t>(rest), 0.0);
  for (int i = 0; i < frames; ++i) angles.push_back(peak_deg * std::sin(std::numbers::pi * (i + 1) / (frames + 1)));
  angles.insert(angles.end(), static_cast<std::size_t>(rest), 0.0);
  return frames_text(move, angles, lean);
}

// a01 = right arm to the side, a02 = left arm forward, a10 = both arms forward; instances differ
// in speed and height.
void write_clips(const TempDir& dir, const std::string& folder, int subject, int speed_offset) {
  const std::vector<std::pair<int, Move>> actions = {{1, Move::right_side}, {2, Move::left_forward}, {10, Move::both_forward}};
  for (const auto& [action, move] : actions)
    for (int e = 1; e <= 2; ++e) {
      char name[64];
      std::snprintf(name, sizeof name, "%s/a%02d_s%02d_e%02d_skeleton3D.txt", folder.c_str(), action, subject, e);
      dir.write(name, clip_text(move, 18 + 6 * e + speed_offset, 95 + 15 * e - speed_offset));
    }
}

std::vector<Json> gestures_in(const fs::path& bus_log) {
  std::ifstream in(bus_log);
  std::stringstream text;
  text << in.rdbuf();
  std::vector<Json> out;
  for (const Json& line : json_lines(text.str()))
    if (string_at(line, "topic") == "humans/bodies/gesture") out.push_back(line.at("data"));
  return out;
}

std::string deployment(const fs::path& db, const std::string& input, const std::string& segmentation,
                       const std::string& extra = "") {
  return "beckon: 1\nname: gestures\nclock: replay\nlinger: 1\ninstances:\n"
         "  - name: clips\n    plugin: skeleton.file\n    params: {input: " + input + ", gap: 0.5}\n"
         "  - name: dtw\n    plugin: gesture.dtw\n    params: {database: " + db.string() +
         ", segmentation: " + segmentation + extra + "}\n";
}

class Gestures : public ::testing::Test {
 protected:
  void SetUp() override {
    write_clips(dir_, "train", 1, 0);
    write_clips(dir_, "test", 2, 3);
    const RunResult r = beckon({"gesture", "train", "--format", "msr-action3d", (dir_ / "train").string(), "-o",
                                db_.string()}, dir_);
    ASSERT_EQ(r.exit.code, 0) << r.description;
    ASSERT_NE(r.out.find("6 templates"), std::string::npos) << r.out;
  }
  TempDir dir_;
  fs::path db_ = dir_ / "templates.json";
};

TEST_F(Gestures, TrainInfoAndEvalOnTrainTestFolders) {
  const RunResult info = beckon({"gesture", "info", db_.string()}, dir_);
  EXPECT_EQ(info.exit.code, 0) << info.description;
  EXPECT_NE(info.out.find("high_arm_wave"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("6 templates"), std::string::npos) << info.out;

  const RunResult r = beckon({"eval", "gestures", "--train", (dir_ / "train").string(), "--test",
                              (dir_ / "test").string(), "--json", "--plot", (dir_ / "confusion.png").string()}, dir_);
  ASSERT_EQ(r.exit.code, 0) << r.description;
  const Json report = json::parse(r.out);
  EXPECT_EQ(json::to_int(report.at("n")), 6);
  EXPECT_EQ(json::to_int(report.at("correct")), 6);
  EXPECT_DOUBLE_EQ(json::to_double(report.at("accuracy")), 1.0);
  EXPECT_GT(json::to_double(report.at("classify_us_p50")), 0.0);
  EXPECT_EQ(json::to_int(report.at("confusion").at("hand_clap").at("hand_clap")), 2);
  EXPECT_GT(fs::file_size(dir_ / "confusion.png"), 1000u);
}

TEST_F(Gestures, ReplayedClipsAreRecognisedWholeAndByTheRestingPose) {
  for (const std::string segmentation : {"clips", "rest"}) {
    // Six nearly identical templates make a tight reject_distance (0.25); a segment cut at the
    // resting pose carries more rest frames than the clips and lands just beyond it, so this
    // checks the labels with rejection by distance off (AStrangerMovement... tests rejection).
    const fs::path config = dir_.write("g-" + segmentation + ".yaml",
                                       deployment(db_, (dir_ / "test").string(), segmentation,
                                                  segmentation == "rest" ? ", reject_distance: 0" : ""));
    const fs::path log = dir_ / ("bus-" + segmentation + ".jsonl");
    const RunResult r = beckon({"run", config.string(), "--bus-log", log.string()}, dir_, 120);
    ASSERT_EQ(r.exit.code, 0) << r.description;
    const std::vector<Json> gestures = gestures_in(log);
    ASSERT_EQ(gestures.size(), 6u) << segmentation << "\n" << r.out << r.err;
    // Clips in name order: a01 x2, a02 x2, a10 x2.
    const std::vector<std::string> expected = {"high_arm_wave", "high_arm_wave", "horizontal_arm_wave",
                                               "horizontal_arm_wave", "hand_clap", "hand_clap"};
    for (std::size_t i = 0; i < gestures.size(); ++i) {
      const Json& g = gestures[i];
      EXPECT_FALSE(json::to_bool(g.at("rejected"))) << segmentation << " " << i << ": " << json::dump(g);
      EXPECT_EQ(json::to_string(g.at("label")), expected[i]) << segmentation << " " << i;
      // The distribution covers every class of the database and sums to one.
      double total = 0;
      for (const Json& c : json::to_array(g.at("distribution"))) total += json::to_double(c.at("probability"));
      EXPECT_EQ(json::to_array(g.at("distribution")).size(), 3u);
      EXPECT_NEAR(total, 1.0, 1e-9);
      EXPECT_EQ(json::to_string(json::to_array(g.at("distribution"))[0].at("label")), expected[i]);
      EXPECT_GE(json::to_double(g.at("confidence")), 0.3);
      if (segmentation == "clips") {
        EXPECT_EQ(json::to_string(g.at("expected")), expected[i]);
      }
    }
  }
}

TEST_F(Gestures, AStrangerMovementIsRejectedByDistance) {
  // The left arm raised to the side was never trained: nearest distances are far beyond what the
  // database's classes show among themselves.
  dir_.write("odd/a05_s03_e01_skeleton3D.txt", clip_text(Move::right_side, 30, 20, 6, 0.35));
  std::string odd;
  {
    // Mirror of a01: the other arm, sideways (no mirroring in the features: left != right).
    std::string text = clip_text(Move::right_side, 30, 120);
    std::istringstream in(text);
    std::ostringstream out;
    std::string line;
    int k = 0;
    std::vector<std::string> frame;
    while (std::getline(in, line)) {
      frame.push_back(line);
      if (++k % 20 == 0) {
        // swap the left and right joints of the frame and negate x
        const int pairs[][2] = {{0, 1}, {4, 5}, {7, 8}, {9, 10}, {11, 12}, {13, 14}, {15, 16}, {17, 18}};
        for (const auto& p : pairs) std::swap(frame[p[0]], frame[p[1]]);
        for (const std::string& f : frame) {
          std::istringstream fs(f);
          double x, y, z, c;
          fs >> x >> y >> z >> c;
          out << -x << " " << y << " " << z << " " << c << "\n";
        }
        frame.clear();
      }
    }
    odd = out.str();
  }
  dir_.write("odd/a06_s03_e01_skeleton3D.txt", odd);
  const fs::path config = dir_.write("odd.yaml", deployment(db_, (dir_ / "odd").string(), "clips"));
  const fs::path log = dir_ / "odd.jsonl";
  const RunResult r = beckon({"run", config.string(), "--bus-log", log.string()}, dir_, 120);
  ASSERT_EQ(r.exit.code, 0) << r.description;
  const std::vector<Json> gestures = gestures_in(log);
  ASSERT_EQ(gestures.size(), 2u) << r.out << r.err;
  for (const Json& g : gestures) {
    EXPECT_TRUE(json::to_bool(g.at("rejected"))) << json::dump(g);
    EXPECT_EQ(json::to_string(g.at("label")), "");
    EXPECT_NE(json::to_string(g.at("reason")).find("reject_distance"), std::string::npos) << json::dump(g);
  }
}

TEST_F(Gestures, BadClipsAreNamedAndATenMinuteClipIsRejected) {
  // Truncated: the last frame has 7 of 20 joints.
  std::string truncated = clip_text(Move::right_side, 20, 100);
  std::size_t cut = 0;
  for (int i = 0; i < 20 * 10 + 7; ++i) cut = truncated.find('\n', cut) + 1;
  dir_.write("bad/a01_s04_e01_skeleton3D.txt", truncated.substr(0, cut));
  // Ten minutes at 15 frames per second of an arm waving between 60 and 120 degrees: it never
  // comes back to rest.
  std::vector<double> waving(6, 0.0);  // at rest first, so a gesture starts
  for (int i = 0; i < 9000; ++i) waving.push_back(90 + 30 * std::sin(2 * std::numbers::pi * i / 40));
  dir_.write("bad/a01_s04_e02_skeleton3D.txt", frames_text(Move::right_side, waving));
  const fs::path config = dir_.write("bad.yaml", deployment(db_, (dir_ / "bad").string(), "clips"));
  const fs::path log = dir_ / "bad.jsonl";
  const RunResult r = beckon({"run", config.string(), "--bus-log", log.string()}, dir_, 240);
  ASSERT_EQ(r.exit.code, 0) << r.description;
  const std::string text = r.out + r.err;
  EXPECT_NE(text.find("a01_s04_e01_skeleton3D.txt: truncated"), std::string::npos) << text;
  const std::vector<Json> gestures = gestures_in(log);
  ASSERT_EQ(gestures.size(), 1u) << text;
  EXPECT_TRUE(json::to_bool(gestures[0].at("rejected")));
  EXPECT_NE(json::to_string(gestures[0].at("reason")).find("longer than max_duration"), std::string::npos)
      << json::dump(gestures[0]);

  // The same clip under resting-pose segmentation: given up after the timeout, nothing claimed.
  const fs::path rest = dir_.write("bad-rest.yaml", deployment(db_, (dir_ / "bad").string(), "rest"));
  const fs::path rest_log = dir_ / "bad-rest.jsonl";
  const RunResult rr = beckon({"run", rest.string(), "--bus-log", rest_log.string()}, dir_, 240);
  ASSERT_EQ(rr.exit.code, 0) << rr.description;
  EXPECT_NE((rr.out + rr.err).find("no resting pose within the timeout"), std::string::npos) << rr.out << rr.err;
  for (const Json& g : gestures_in(rest_log)) EXPECT_TRUE(json::to_bool(g.at("rejected"))) << json::dump(g);

  // Only broken clips, or no database: the deployment does not start, and says why.
  dir_.write("broken/a01_s04_e01_skeleton3D.txt", truncated.substr(0, cut));
  const RunResult broken = beckon({"run", dir_.write("broken.yaml", deployment(db_, (dir_ / "broken").string(), "clips")).string()}, dir_);
  EXPECT_EQ(broken.exit.code, 1) << broken.description;
  EXPECT_NE((broken.out + broken.err).find("no playable clip"), std::string::npos) << broken.out << broken.err;
  const RunResult no_db = beckon({"run", dir_.write("nodb.yaml", deployment(dir_ / "missing.json", (dir_ / "test").string(), "clips")).string()}, dir_);
  EXPECT_EQ(no_db.exit.code, 1) << no_db.description;
  EXPECT_NE((no_db.out + no_db.err).find("missing.json: cannot read the gesture database"), std::string::npos)
      << no_db.out << no_db.err;
}

TEST_F(Gestures, TrainRefusesBadInputWithExitTwo) {
  const RunResult none = beckon({"gesture", "train", "--format", "msr-action3d", (dir_ / "nowhere").string(), "-o",
                                 (dir_ / "x.json").string()}, dir_);
  EXPECT_EQ(none.exit.code, 2);
  EXPECT_NE(none.err.find("one folder"), std::string::npos) << none.err;
  dir_.write("bad.json", R"({"format":"beckon-gesture-templates","version":7})");
  const RunResult version = beckon({"gesture", "info", (dir_ / "bad.json").string()}, dir_);
  EXPECT_EQ(version.exit.code, 2);
  EXPECT_NE(version.err.find("database version 7"), std::string::npos) << version.err;
}

// beckon record writes what is on the bus; replay.file plays it back; a template recorded this
// way trains a database (recording one's own templates from the live stream).
TEST(Record, RecordedSkeletonsReplayAndTrain) {
  TempDir dir;
  const std::string domain = std::to_string(kDomainRecord);
  const fs::path recording = dir / "me.jsonl";
  Process record(beckon_argv({"record", "humans/bodies/skeleton", "--type", "beckon::msg::Skeleton", "-o",
                              recording.string(), "--duration", "9", "--domain", domain}),
                 dir.path());
  // A live source: skeleton.file in real time on the same domain, one clip of 92 frames (a second
  // at rest on either side, so a late match of the recorder's reader still leaves rest before the
  // gesture), then a second of the last frame held; the recorder listens for 9 s.
  const fs::path clip = dir.write("clip/a01_s01_e01_skeleton3D.txt", clip_text(Move::right_side, 32, 120, 30));
  const fs::path live = dir.write("live.yaml", "beckon: 1\nname: live\ndomain: " + domain +
                                                   "\nlinger: 0.5\ninstances:\n  - name: cam\n    plugin: "
                                                   "skeleton.file\n    params: {input: " + clip.string() +
                                                   ", fps: 30}\n");
  ASSERT_TRUE(wait_for_reader("humans/bodies/skeleton", kDomainRecord, dir)) << record.describe();
  const RunResult source = beckon({"run", live.string()}, dir, 60);
  ASSERT_EQ(source.exit.code, 0) << source.description;
  const auto recorded = record.wait(30);
  ASSERT_TRUE(recorded && recorded->code == 0) << record.describe();
  std::ifstream in(recording);
  std::stringstream text;
  text << in.rdbuf();
  const std::vector<Json> lines = json_lines(text.str());
  ASSERT_GE(lines.size(), 1u + 70u) << text.str().substr(0, 500);  // header + most of 92 + 30 samples
  EXPECT_EQ(string_at(lines[0], "format"), "beckon-recording");
  EXPECT_EQ(string_at(lines[1], "type"), "beckon::msg::Skeleton");

  // Replay under the replay clock onto another topic; every sample comes back, joints intact.
  const fs::path replay = dir.write("replay.yaml",
                                    "beckon: 1\nname: replay\nclock: replay\nlinger: 0.5\ninstances:\n  - name: "
                                    "player\n    plugin: replay.file\n    params: {file: " + recording.string() +
                                    ", remap: {humans/bodies/skeleton: replayed/skeleton}}\n  - name: dtw\n    "
                                    "plugin: gesture.dtw\n    params: {database: " + dir.path().string() +
                                    "/db.json}\n    remap: {skeleton: replayed/skeleton}\n");
  const RunResult train = beckon({"gesture", "train", "--format", "recording", recording.string(), "--label",
                                  "my_wave", "-o", (dir / "db.json").string()}, dir);
  ASSERT_EQ(train.exit.code, 0) << train.description;
  EXPECT_NE(train.out.find("1 templates"), std::string::npos) << train.out;
  // A second recording of the same gesture, appended.
  const RunResult append = beckon({"gesture", "train", "--format", "recording", recording.string(), "--label",
                                   "my_wave", "--whole", "--append", "-o", (dir / "db.json").string()}, dir);
  ASSERT_EQ(append.exit.code, 0) << append.description;
  EXPECT_NE(append.out.find("2 templates"), std::string::npos) << append.out;

  const fs::path bus = dir / "bus.jsonl";
  const RunResult played = beckon({"run", replay.string(), "--bus-log", bus.string()}, dir, 60);
  ASSERT_EQ(played.exit.code, 0) << played.description;
  std::ifstream bin(bus);
  std::stringstream btext;
  btext << bin.rdbuf();
  int replayed = 0;
  std::vector<Json> gestures;
  for (const Json& line : json_lines(btext.str())) {
    if (string_at(line, "topic") == "replayed/skeleton") {
      ++replayed;
      EXPECT_EQ(json::to_array(line.at("data").at("joints")).size(), 20u);
    }
    if (string_at(line, "topic") == "humans/bodies/gesture") gestures.push_back(line.at("data"));
  }
  EXPECT_EQ(replayed, static_cast<int>(lines.size()) - 1);
  ASSERT_EQ(gestures.size(), 1u) << played.out << played.err;
  EXPECT_EQ(json::to_string(gestures[0].at("label")), "my_wave") << json::dump(gestures[0]);
}

// The shared MSR Action3D recordings, when present: train on four subjects, replay the fifth's
// clips through the deployment, and most are recognised.
TEST(GesturesShared, HeldOutSubjectThroughTheDeployment) {
  const fs::path data = kSourceDir / ".." / "shared" / "data" / "skeleton" / "msr-action3d";
  if (!fs::is_directory(data)) GTEST_SKIP() << "no shared data at " << data << " (MSR Action3D)";
  TempDir dir;
  const RunResult train = beckon({"gesture", "train", "--format", "msr-action3d", data.string(), "--subjects",
                                  "1,3,5,7", "-o", (dir / "db.json").string()}, dir, 120);
  ASSERT_EQ(train.exit.code, 0) << train.description;
  std::string labels;
  for (const auto& e : fs::directory_iterator(data)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 8 && name.substr(3, 4) == "_s09" && name.find("skeleton3D") != std::string::npos)
      labels += e.path().string() + "\n";
  }
  // A labels file whose labels come from the names (empty label column).
  const fs::path list = dir.write("s09.tsv", labels);
  const fs::path config = dir.write("s09.yaml", deployment(dir / "db.json", list.string(), "clips",
                                                           ", reject_distance: 0, min_confidence: 0"));
  const fs::path log = dir / "bus.jsonl";
  const RunResult r = beckon({"run", config.string(), "--bus-log", log.string()}, dir, 300);
  ASSERT_EQ(r.exit.code, 0) << r.description;
  int n = 0, correct = 0;
  for (const Json& g : gestures_in(log)) {
    ++n;
    correct += json::to_string(g.at("label")) == json::to_string(g.at("expected"));
  }
  std::printf("subject 9 through skeleton.file -> gesture.dtw: %d of %d right\n", correct, n);
  EXPECT_GE(n, 55);
  EXPECT_GE(correct, n * 7 / 10);
}

}  // namespace
}  // namespace beckon::itest
