// output.espeak in-process: sentences on `say` become WAV files that beckon::audio reads back,
// the latched speaking state goes true then false, blank sentences are ignored, and queued
// sentences are spoken in order. Skips when espeak-ng cannot start (no espeak-ng-data).
#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "beckon/audio/audio.hpp"
#include "beckon/host/runtime.hpp"
#include "test_util.hpp"

namespace beckon::test {
namespace {

namespace audio = beckon::audio;

// espeak_Initialize in this process tells whether the plugin can work here at all. It is the
// same library the plugin loads, so the synchronous mode chosen here matches the plugin's
// default ("file") and the plugin reuses this initialisation.
bool espeak_available() {
  static const bool available = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr, espeakINITIALIZE_DONT_EXIT) > 0;
  return available;
}

double rms(const audio::Pcm16& sound) {
  double sum = 0;
  for (const std::int16_t s : sound.samples) sum += static_cast<double>(s) * s;
  return sound.samples.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(sound.samples.size()));
}

struct StateSeen {
  bool speaking;
  std::string text;
};

class EspeakPlugin : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!espeak_available()) GTEST_SKIP() << "espeak_Initialize failed: espeak-ng-data is not installed";
    try {
      registry_.add_library(fs::path(BECKON_BUILD_PLUGIN_DIR) / "libbeckon_espeak_output.so");
    } catch (const std::exception& e) {
      FAIL() << "cannot load output.espeak: " << e.what();
    }
    wav_dir_ = dir_.path() / "wav";
    const auto file = dir_.write("d.yaml", "beckon: 1\ndomain: " + std::to_string(BECKON_TEST_DOMAIN) +
                                               "\nclock: realtime\ninstances:\n"
                                               "  - name: voice_" + std::to_string(getpid()) + "\n"
                                               "    plugin: output.espeak\n"
                                               "    params: {wav_dir: " + wav_dir_.string() + "}\n"
                                               "    remap: {say: " + say_topic_ + ", speaking: " +
                                               speaking_topic_ + ", audio: " + audio_topic_ + "}\n");
    host::Runtime::Options o;
    o.log_level = BECKON_LOG_ERROR;
    o.publish_health = false;
    rt_ = std::make_unique<host::Runtime>(host::load_deployment(file, registry_), o);
    const host::QosPtr state_qos = host::make_qos(BECKON_QOS_STATE);
    dds_qset_history(state_qos.get(), DDS_HISTORY_KEEP_ALL, 0);
    states_ = std::make_unique<TestReader<beckon_msg_SpeakingState>>(rt_->participant(), speaking_topic_, state_qos.get());
    const host::QosPtr audio_qos = host::make_qos(BECKON_QOS_SENSOR);
    dds_qset_history(audio_qos.get(), DDS_HISTORY_KEEP_ALL, 0);
    chunks_ = std::make_unique<TestReader<beckon_msg_AudioChunk>>(rt_->participant(), audio_topic_, audio_qos.get());
    ASSERT_TRUE(rt_->start());
    const host::QosPtr say_qos = host::make_qos(BECKON_QOS_COMMAND);
    say_ = std::make_unique<TestWriter<std_msgs_msg_dds__String_>>(rt_->participant(), say_topic_, say_qos.get());
    ASSERT_TRUE(say_->ok());
    ASSERT_TRUE(say_->wait_for_readers(1));
  }
  void TearDown() override {
    if (rt_) rt_->stop();
  }

  void say(const std::string& text) {
    Sample<std_msgs_msg_dds__String_> msg;
    assign(msg->data_, text);
    ASSERT_TRUE(say_->write(*msg));
  }
  fs::path wav(int n) const {
    const std::string digits = std::to_string(n);
    return wav_dir_ / ("speech-" + std::string(6 - digits.size(), '0') + digits + ".wav");
  }
  void drain_states() {
    states_->take([&](const beckon_msg_SpeakingState& s) { seen_.push_back({s.speaking, std::string(str(s.text))}); });
  }
  // The state sequence after the initial "quiet" sample.
  bool ends_quiet_after(std::size_t trues) {
    return wait_until([&] {
      drain_states();
      std::size_t t = 0;
      for (const StateSeen& s : seen_) t += s.speaking ? 1 : 0;
      return t >= trues && !seen_.empty() && !seen_.back().speaking;
    });
  }

  host::Registry registry_;
  TempDir dir_;
  fs::path wav_dir_;
  const std::string say_topic_ = unique_topic("say");
  const std::string speaking_topic_ = unique_topic("speaking");
  const std::string audio_topic_ = unique_topic("speech_audio");
  std::unique_ptr<host::Runtime> rt_;
  std::unique_ptr<TestReader<beckon_msg_SpeakingState>> states_;
  std::unique_ptr<TestReader<beckon_msg_AudioChunk>> chunks_;
  std::unique_ptr<TestWriter<std_msgs_msg_dds__String_>> say_;
  std::vector<StateSeen> seen_;
};

TEST_F(EspeakPlugin, SentenceBecomesWavAndSpeakingGoesTrueThenFalse) {
  say("go forward");
  ASSERT_TRUE(wait_until([&] { return fs::exists(wav(1)); })) << "no " << wav(1);
  const audio::Pcm16 sound = audio::read_sound(wav(1));
  const int espeak_rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr, espeakINITIALIZE_DONT_EXIT);
  EXPECT_EQ(sound.sample_rate, static_cast<std::uint32_t>(espeak_rate));
  EXPECT_EQ(sound.channels, 1);
  EXPECT_GT(sound.duration_s(), 0.3);
  EXPECT_LT(sound.duration_s(), 3.0);
  EXPECT_GT(rms(sound), 100.0) << "speech is silent";

  ASSERT_TRUE(ends_quiet_after(1));
  ASSERT_GE(seen_.size(), 3u);
  EXPECT_FALSE(seen_.front().speaking);  // the latched state at activation
  const auto first_true = std::find_if(seen_.begin(), seen_.end(), [](const StateSeen& s) { return s.speaking; });
  ASSERT_NE(first_true, seen_.end());
  EXPECT_EQ(first_true->text, "go forward");

  // A late joiner of the latched topic sees the robot quiet.
  const host::QosPtr q = host::make_qos(BECKON_QOS_STATE);
  TestReader<beckon_msg_SpeakingState> late(rt_->participant(), speaking_topic_, q.get());
  std::optional<bool> last;
  ASSERT_TRUE(wait_until([&] {
    late.take([&](const beckon_msg_SpeakingState& s) { last = s.speaking; });
    return last.has_value();
  }));
  EXPECT_FALSE(*last);

  // The same speech on the audio port.
  std::size_t frames = 0;
  ASSERT_TRUE(wait_until([&] {
    chunks_->take([&](const beckon_msg_AudioChunk& c) {
      EXPECT_TRUE(c.end_of_stream);
      EXPECT_EQ(str(c.utterance_id), "go forward");
      frames += c.samples._length;
    });
    return frames > 0;
  }));
  EXPECT_EQ(frames, sound.samples.size());
}

TEST_F(EspeakPlugin, BlankSentenceSpeaksNothing) {
  say("");
  say("   ");
  rt_->spin(1.0);
  drain_states();
  for (const StateSeen& s : seen_) EXPECT_FALSE(s.speaking);
  EXPECT_FALSE(fs::exists(wav(1)));
  // Still alive: the next sentence is spoken as the first file.
  say("stop");
  EXPECT_TRUE(wait_until([&] { return fs::exists(wav(1)); }));
}

TEST_F(EspeakPlugin, QueuedSentencesAreSpokenInOrder) {
  say("hi");
  say("turn left and then go forward two metres");
  ASSERT_TRUE(wait_until([&] { return fs::exists(wav(2)); }));
  ASSERT_TRUE(ends_quiet_after(2));
  const audio::Pcm16 first = audio::read_sound(wav(1));
  const audio::Pcm16 second = audio::read_sound(wav(2));
  EXPECT_LT(first.duration_s(), second.duration_s()) << "the long sentence must be the second file";
  std::vector<std::string> spoken;
  for (const StateSeen& s : seen_)
    if (s.speaking) spoken.push_back(s.text);
  EXPECT_EQ(spoken, (std::vector<std::string>{"hi", "turn left and then go forward two metres"}));
  EXPECT_FALSE(fs::exists(wav(3)));
}

}  // namespace
}  // namespace beckon::test
