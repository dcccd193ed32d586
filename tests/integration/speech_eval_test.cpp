// `beckon eval speech` as users run it: espeak-ng recordings with a labels file, plus the bad
// input a corpus can hold (corrupt, truncated, unsupported, missing, wrong rate, silence, ten
// minutes of noise): one JSON object, the PNG, each bad file named, no command from noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

// A PCM16 mono WAV: header fields from the arguments, so a test can also write a wrong one.
std::string wav_bytes(const std::vector<std::int16_t>& samples, std::uint32_t rate, std::uint16_t format = 1) {
  std::string b = "RIFF";
  auto put32 = [&](std::uint32_t v) { for (int i = 0; i < 4; ++i) b += static_cast<char>((v >> (8 * i)) & 0xff); };
  auto put16 = [&](std::uint16_t v) { for (int i = 0; i < 2; ++i) b += static_cast<char>((v >> (8 * i)) & 0xff); };
  put32(static_cast<std::uint32_t>(36 + samples.size() * 2));
  b += "WAVEfmt ";
  put32(16);
  put16(format);
  put16(1);
  put32(rate);
  put32(rate * 2);
  put16(2);
  put16(16);
  b += "data";
  put32(static_cast<std::uint32_t>(samples.size() * 2));
  for (const std::int16_t s : samples) put16(static_cast<std::uint16_t>(s));
  return b;
}

bool have_espeak() { return std::system("espeak-ng --version > /dev/null 2>&1") == 0; }
bool have_model() { return fs::is_directory("/usr/share/pocketsphinx/model/en-us/en-us"); }

TEST(EvalSpeech, ScoresRecordingsAndNamesEveryBadFile) {
  if (!have_espeak() || !have_model()) GTEST_SKIP() << "espeak-ng or pocketsphinx-en-us is not installed";
  TempDir dir;
  const fs::path rec = dir / "rec";
  fs::create_directories(rec);
  // Commands in espeak's own 22 050 Hz (the evaluator resamples).
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"back.wav", "go back two meters"}, {"stop.wav", "stop"}, {"stop8k.wav", "stop"}}) {
    const std::string cmd = "espeak-ng -v en-us -s 175 -w '" + (rec / name).string() + "' \"" + text + "\"";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
  }
  {
    // A wrong-rate recording (8 kHz): resampling is the evaluator's job. Nearest-neighbour
    // decimation of espeak's 22 050 Hz is enough to make one.
    std::ifstream in(rec / "stop8k.wav", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<std::int16_t> samples;
    for (std::size_t i = 44; i + 1 < bytes.size(); i += 2)
      samples.push_back(static_cast<std::int16_t>(static_cast<unsigned char>(bytes[i]) |
                                                  (static_cast<unsigned char>(bytes[i + 1]) << 8)));
    std::vector<std::int16_t> slow;
    for (double t = 0; t < static_cast<double>(samples.size()); t += 22050.0 / 8000.0)
      slow.push_back(samples[static_cast<std::size_t>(t)]);
    std::ofstream(rec / "stop8k.wav", std::ios::binary) << wav_bytes(slow, 8000);
  }
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss(0, 0.05 * 32767);
  std::vector<std::int16_t> noise(16000 * 600);  // ten minutes of loud steady noise
  for (auto& s : noise) s = static_cast<std::int16_t>(std::clamp(gauss(rng), -32767.0, 32767.0));
  std::ofstream(rec / "noise.wav", std::ios::binary) << wav_bytes(noise, 16000);
  std::ofstream(rec / "silence.wav", std::ios::binary) << wav_bytes(std::vector<std::int16_t>(16000 * 3, 0), 16000);
  std::ofstream(rec / "corrupt.wav", std::ios::binary) << "RIFF\x10\x00\x00\x00WAVEnot a format chunk at all";
  const std::string whole = wav_bytes(std::vector<std::int16_t>(16000, 100), 16000);
  std::ofstream(rec / "truncated.wav", std::ios::binary) << whole.substr(0, 30);
  std::ofstream(rec / "adpcm.wav", std::ios::binary) << wav_bytes(std::vector<std::int16_t>(16000, 0), 16000, 2);
  const fs::path labels = dir.write("rec/labels.tsv",
                                    "back.wav\tgo back two meters\n"
                                    "stop.wav\tstop\n"
                                    "stop8k.wav\tstop\n"
                                    "noise.wav\t\n"
                                    "silence.wav\t\n"
                                    "corrupt.wav\tstop\n"
                                    "truncated.wav\tstop\n"
                                    "adpcm.wav\tstop\n"
                                    "missing.wav\tstop\n");
  const fs::path png = dir / "confusion.png";
  const RunResult r = beckon({"eval", "speech", "--grammar", (kSourceDir / "lib/grammar/grammars/movement.gram").string(),
                              "--labels", labels.string(), "--json", "--plot", png.string()},
                             dir, 240);
  ASSERT_EQ(r.exit.code, 0) << r.description << "\n" << r.err;
  const std::vector<std::string> out = lines(r.out);
  ASSERT_EQ(out.size(), 1u) << r.out;  // exactly one JSON object
  const Json j = json::parse(out[0]);
  for (const char* key : {"n", "correct", "accuracy", "false_accepts", "false_rejects", "rtf", "latency_ms_p50",
                          "latency_ms_p95"})
    EXPECT_NE(json::find(j, key), nullptr) << key;
  EXPECT_EQ(json::to_int(j.at("n")), 5);
  EXPECT_EQ(json::to_array(j.at("unreadable")).size(), 4u);
  for (const char* bad : {"corrupt.wav", "truncated.wav", "adpcm.wav", "missing.wav"})
    EXPECT_NE(r.err.find(bad), std::string::npos) << bad << " not named in:\n" << r.err;
  EXPECT_EQ(json::to_int(j.at("false_accepts")), 0) << out[0];  // noise and silence gave no command
  EXPECT_GE(json::to_int(j.at("correct")), 4) << out[0];          // both rejections and most commands
  EXPECT_GE(json::to_double(j.at("accuracy")), 0.0);
  EXPECT_LE(json::to_double(j.at("accuracy")), 1.0);
  EXPECT_LT(json::to_double(j.at("rtf")), 1.0);
  std::ifstream picture(png, std::ios::binary);
  std::string magic(8, '\0');
  picture.read(magic.data(), 8);
  EXPECT_EQ(magic, "\x89PNG\r\n\x1a\n");
}

TEST(EvalSpeech, BadArgumentsExitTwoWithTheReason) {
  TempDir dir;
  const fs::path grammar = kSourceDir / "lib/grammar/grammars/movement.gram";
  const RunResult no_labels = beckon({"eval", "speech", "--grammar", grammar.string(), "--labels",
                                      (dir / "nope.tsv").string()}, dir);
  EXPECT_EQ(no_labels.exit.code, 2);
  EXPECT_NE(no_labels.err.find("nope.tsv"), std::string::npos) << no_labels.err;
  const fs::path bad = dir.write("bad.gram", "#JSGF V1.0;\ngrammar bad;\npublic <a> = go (left;\n");
  const fs::path labels = dir.write("l.tsv", "x.wav\tgo\n");
  const RunResult bad_grammar = beckon({"eval", "speech", "--grammar", bad.string(), "--labels", labels.string()}, dir);
  EXPECT_EQ(bad_grammar.exit.code, 2);
  EXPECT_NE(bad_grammar.err.find("bad.gram:3:"), std::string::npos) << bad_grammar.err;
  const RunResult unknown = beckon({"eval", "smells"}, dir);
  EXPECT_EQ(unknown.exit.code, 2);
  EXPECT_NE(unknown.err.find("smells"), std::string::npos);
}

}  // namespace
}  // namespace beckon::itest

namespace beckon::itest {
namespace {

// configs/speech-files.yaml as a user runs it, on a spoken command made with espeak-ng: the
// words reach the simulated robot, which drives exactly that far.
TEST(SpeechDeployment, ASpokenCommandDrivesTheRobot) {
  if (!have_espeak() || !have_model()) GTEST_SKIP() << "espeak-ng or pocketsphinx-en-us is not installed";
  TempDir dir;
  const fs::path wav = dir / "command.wav";
  ASSERT_EQ(std::system(("espeak-ng -v en-us -s 175 -w '" + wav.string() + "' \"go forward two meters\"").c_str()), 0);
  SpawnOptions options;
  options.env = {"SPEECH_INPUT=" + wav.string()};
  const RunResult r = beckon({"run", (kSourceDir / "configs/speech-files.yaml").string(), "--clock", "replay"}, dir,
                             120, options);
  EXPECT_EQ(r.exit.code, 0) << r.description;
  const std::string log = r.out + r.err;
  EXPECT_NE(log.find("heard 'go forward two met"), std::string::npos) << log;  // meters or metres
  EXPECT_NE(log.find("intent forward distance=2"), std::string::npos) << log;
  EXPECT_NE(log.find("stopped at pose x=2.000"), std::string::npos) << log;
}

// configs/turtlebot-sim.yaml with a spoken command alone (no skeleton clip): speech ->
// intent.grammar -> fusion.integrator (one modality: executed when its window closes) ->
// backend.turtlebot -> ROS 2 rt/cmd_vel -> backend.diffdrive_sim -> rt/odom back to the backend,
// which stops the robot two metres on.
TEST(TurtleBotSim, ASpokenCommandAloneIsExecutedAfterTheWindow) {
  if (!have_espeak() || !have_model()) GTEST_SKIP() << "espeak-ng or pocketsphinx-en-us is not installed";
  TempDir dir;
  const fs::path wav = dir / "command.wav";
  ASSERT_EQ(std::system(("espeak-ng -v en-us -s 175 -w '" + wav.string() + "' \"go forward two meters\"").c_str()), 0);
  // The camera sees a person standing at rest, arms down (MSR Action3D text, Kinect coordinates:
  // x left, y up, z away): two seconds, no gesture.
  std::string standing;
  for (int frame = 0; frame < 30; ++frame)
    for (const auto& [x, y] : std::vector<std::pair<double, double>>{
             {-0.18, 0.38}, {0.18, 0.38}, {0, 0.4}, {0, 0.2}, {-0.1, -0.02}, {0.1, -0.02}, {0, 0}, {-0.18, 0.1},
             {0.18, 0.1}, {-0.18, -0.15}, {0.18, -0.15}, {-0.18, -0.23}, {0.18, -0.23}, {-0.1, -0.45}, {0.1, -0.45},
             {-0.1, -0.85}, {0.1, -0.85}, {-0.1, -0.9}, {0.1, -0.9}, {0, 0.65}})
      standing += std::to_string(x) + " " + std::to_string(y) + " 2.5 1\n";
  const fs::path clip = dir.write("a01_s01_e01_skeleton3D.txt", standing);
  SpawnOptions options;
  options.env = {"SPEECH_INPUT=" + wav.string(), "GESTURE_INPUT=" + clip.string()};
  const RunResult r = beckon({"run", (kSourceDir / "configs/turtlebot-sim.yaml").string(), "--clock", "replay"}, dir,
                             150, options);
  EXPECT_EQ(r.exit.code, 0) << r.description;
  const std::string log = r.out + r.err;
  EXPECT_NE(log.find("intent forward distance=2"), std::string::npos) << log;
  EXPECT_NE(log.find("fusion: command forward"), std::string::npos) << log;
  EXPECT_EQ(log.find("gestures: gesture"), std::string::npos) << log;  // standing still is no gesture
  EXPECT_NE(log.find("done forward 2.000 m"), std::string::npos) << log;
}

// Seed 000's Table I as scenarios (configs/scenarios/table1.yaml): espeak-ng speech, synthetic
// gestures and pointings, through the whole TurtleBot simulation under the replay clock.
TEST(Scenarios, TableOneCasesAllPass) {
  if (!have_espeak() || !have_model()) GTEST_SKIP() << "espeak-ng or pocketsphinx-en-us is not installed";
  TempDir dir;
  SpawnOptions options;
  options.env = {"BECKON_SCENARIO_DOMAIN=" + std::to_string(domain::kScenarios)};  // and the next one
  const RunResult r = beckon({"eval", "scenario", (kSourceDir / "configs/scenarios/table1.yaml").string(), "--json",
                              "--jobs", "2"},
                             dir, 250, options);
  EXPECT_EQ(r.exit.code, 0) << r.description << r.out << r.err;
  const Json report = json::parse(r.out);
  EXPECT_EQ(json::to_int(report.at("n")), 7) << r.out;
  EXPECT_EQ(json::to_int(report.at("correct")), 7) << r.out;
  EXPECT_DOUBLE_EQ(json::to_double(report.at("accuracy")), 1.0);
  for (const Json& c : json::to_array(report.at("cases")))
    EXPECT_TRUE(json::to_bool(c.at("pass"))) << json::dump(c);
  for (const char* group : {"agreeing", "conflicting", "complementary", "single"})
    EXPECT_EQ(json::to_int(report.at("groups").at(group).at("correct")), json::to_int(report.at("groups").at(group).at("n")))
        << group;
}

// A wrong expectation fails its case (exit 1) and says why; a broken file is bad input (exit 2).
TEST(Scenarios, AWrongExpectationFailsAndABrokenFileIsNamed) {
  if (!have_espeak() || !have_model()) GTEST_SKIP() << "espeak-ng or pocketsphinx-en-us is not installed";
  TempDir dir;
  const std::string deployment = (kSourceDir / "configs/turtlebot-sim.yaml").string();
  dir.write("wrong.yaml", "beckon-scenario: 1\ndeployment: " + deployment +
                              "\ncases:\n  - name: right-is-not-left\n    events: [{at: 0.5, say: turn right}]\n"
                              "    expect: [{action: left}]\n    pose: {yaw: 90}\n");
  SpawnOptions options;
  options.env = {"BECKON_SCENARIO_DOMAIN=" + std::to_string(domain::kScenarioWrong)};
  const RunResult r = beckon({"eval", "scenario", (dir / "wrong.yaml").string()}, dir, 120, options);
  EXPECT_EQ(r.exit.code, 1) << r.description << r.out << r.err;
  EXPECT_NE(r.out.find("FAIL  wrong/right-is-not-left: right"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("command 1: expected left, got right"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("final yaw 90.0 expected"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("n 1, correct 0, accuracy 0 %"), std::string::npos) << r.out;

  dir.write("broken.yaml", "beckon-scenario: 1\ndeployment: " + deployment +
                               "\ncases:\n  - name: a\n    events: [{at: soon, say: go}]\n    expect: []\n");
  const RunResult bad = beckon({"eval", "scenario", (dir / "broken.yaml").string()}, dir, 60, options);
  EXPECT_EQ(bad.exit.code, 2) << bad.description;
  EXPECT_NE(bad.err.find("broken.yaml:5:"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("at must be a number"), std::string::npos) << bad.err;
}

// The README demo without ../shared: the whole session passes and its path picture is written.
TEST(Scenarios, TheRepositoryMadeDemoSessionPassesAndDrawsItsPath) {
  if (!have_espeak() || !have_model()) GTEST_SKIP() << "espeak-ng or pocketsphinx-en-us is not installed";
  TempDir dir;
  SpawnOptions options;
  options.env = {"BECKON_SCENARIO_DOMAIN=" + std::to_string(domain::kScenarioDemo)};
  const RunResult r = beckon({"eval", "scenario", (kSourceDir / "configs/scenarios/demo.yaml").string(), "--show",
                              "--plot", (dir / "plots").string()},
                             dir, 200, options);
  EXPECT_EQ(r.exit.code, 0) << r.description << r.out << r.err;
  EXPECT_NE(r.out.find("PASS  demo/session"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fusion: command go angle=-40"), std::string::npos) << r.out;  // --show: the deployment's story
  EXPECT_NE(r.out.find("base: stop at pose"), std::string::npos) << r.out;
  const fs::path png = dir / "plots/demo/session.png";
  ASSERT_TRUE(fs::exists(png)) << r.out;
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(fs::file_size(png), 10'000u);
}

// The generated real-data set for one subject (leave that subject out): every group is there and
// the run is scored. The floor guards against regressions; the full figure is in docs/results.md.
TEST(Scenarios, GeneratedFromTheSharedRecordingsForOneSubject) {
  if (!have_model()) GTEST_SKIP() << "pocketsphinx-en-us is not installed";
  const fs::path shared = kSourceDir / "../shared/data";
  if (!fs::is_directory(shared / "speech/robotwords") || !fs::is_directory(shared / "skeleton/msr-action3d"))
    GTEST_SKIP() << "the shared recordings (" << shared << ") are absent";
  TempDir dir;
  const RunResult g = beckon({"scenario", "generate", "--speech", (shared / "speech").string(), "--skeleton",
                              (shared / "skeleton/msr-action3d").string(), "-o", (dir / "gen").string(),
                              "--test-subjects", "9"},
                             dir, 120);
  ASSERT_EQ(g.exit.code, 0) << g.description << g.err;
  ASSERT_TRUE(fs::exists(dir / "gen/s09/generated.yaml")) << g.out;
  SpawnOptions options;
  options.env = {"BECKON_SCENARIO_DOMAIN=" + std::to_string(domain::kScenarioGenerated)};  // and the next one
  const RunResult r = beckon({"eval", "scenario", (dir / "gen/s09/generated.yaml").string(), "--json", "--jobs", "2"},
                             dir, 600, options);
  EXPECT_TRUE(r.exit.code == 0 || r.exit.code == 1) << r.description << r.err;  // 1: a case failed
  const Json report = json::parse(r.out);
  EXPECT_GE(json::to_int(report.at("n")), 40);
  for (const char* group : {"agreeing", "conflicting", "complementary", "distractor"})
    EXPECT_GT(json::to_int(report.at("groups").at(group).at("n")), 0) << group;
  EXPECT_GE(json::to_double(report.at("accuracy")), 0.85) << r.out;
}

}  // namespace
}  // namespace beckon::itest
