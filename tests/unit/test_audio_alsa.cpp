// audio.alsa in-process, with real ALSA capture that needs no sound card: alsa-lib's null PCM
// (silence, which the plugin paces at the nominal rate) and two devices built on it in a private
// ALSA configuration (ALSA_CONFIG_PATH, this process only): a fixed two-channel device and a plug
// device fixed at 8 kHz, to see refused channel counts and rates. Devices that do not exist must
// fail configure with the device named.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "beckon/host/runtime.hpp"
#include "plugin_test.hpp"

namespace beckon::test {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

// alsa-lib's own configuration (its compiled-in ALSA_CONFIG_DIR on Debian and most distributions).
const fs::path kSystemAlsaConf = "/usr/share/alsa/alsa.conf";

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

struct Heard {
  std::uint32_t rate;
  std::uint16_t channels;
  std::size_t samples;
  std::uint64_t sequence;
  bool end;
  std::string source;
  std::string utterance;
  std::int64_t stamp;
};

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

class AlsaPlugin : public PluginTest {
 protected:
  // Set before this process first touches alsa-lib (it reads the variable when it loads its
  // configuration). The file includes the system's, so every usual device name still works.
  static void SetUpTestSuite() {
    config_dir_ = std::make_unique<TempDir>();
    const fs::path conf =
        config_dir_->write("asound.conf", "<" + kSystemAlsaConf.string() +
                                              ">\n"
                                              "pcm.beckon_test_two {\n"
                                              "  type multi\n"
                                              "  slaves.a { pcm { type null } channels 2 }\n"
                                              "  bindings.0 { slave a channel 0 }\n"
                                              "  bindings.1 { slave a channel 1 }\n"
                                              "}\n"
                                              "pcm.beckon_test_8k {\n"
                                              "  type plug\n"
                                              "  slave { pcm { type null } rate 8000 }\n"
                                              "}\n");
    setenv("ALSA_CONFIG_PATH", conf.c_str(), 1);
  }
  static void TearDownTestSuite() {
    unsetenv("ALSA_CONFIG_PATH");
    config_dir_.reset();
  }

  void SetUp() override {
    if (!fs::exists(kSystemAlsaConf))
      GTEST_SKIP() << kSystemAlsaConf << " is missing: alsa-lib knows no devices here";
    load_bundled("audio_alsa");
  }
  void TearDown() override {
    if (rt_) rt_->stop();
  }

  // A realtime deployment of one audio.alsa instance; its chunks reach reader_ without loss
  // (reliable and deep on both sides, so sequence numbers can be checked one by one).
  void make(const std::string& params_yaml) {
    rt_ = runtime(instance(instance_, "audio.alsa", params_yaml, {{"audio", topic_}}), "realtime", lossless({topic_}));
    reader_ = lossless_reader<beckon_msg_AudioChunk>(*rt_, topic_, BECKON_QOS_SENSOR);
  }

  // Everything received so far is appended to heard_.
  void drain() {
    reader_->take([&](const beckon_msg_AudioChunk& c) {
      heard_.push_back({c.sample_rate, c.channels, c.samples._length, c.sequence, c.end_of_stream,
                        std::string(str(c.source)), std::string(str(c.utterance_id)),
                        stamp_ns(c.header)});
    });
  }
  bool wait_for_chunks(std::size_t n) {
    return wait_until([&] {
      drain();
      return heard_.size() >= n;
    });
  }

  // configure error of a deployment that must not start
  std::string start_error(const std::string& params_yaml) {
    make(params_yaml);
    const std::string error = PluginTest::start_error(*rt_);
    rt_.reset();
    return error;
  }

  static inline std::unique_ptr<TempDir> config_dir_;
  const std::string instance_ = "mic_" + std::to_string(getpid());
  const std::string topic_ = unique_topic("audio");
  std::unique_ptr<host::Runtime> rt_;
  std::unique_ptr<TestReader<beckon_msg_AudioChunk>> reader_;
  std::vector<Heard> heard_;
};

TEST_F(AlsaPlugin, DeviceThatDoesNotExistFailsConfigureNamingIt) {
  for (const std::string device : {"hw:99", "no_such_pcm"}) {
    const std::string error = start_error("{device: '" + device + "'}");
    EXPECT_TRUE(contains(error, "configure failed")) << error;
    EXPECT_TRUE(contains(error, "audio.alsa")) << error;
    EXPECT_TRUE(contains(error, "cannot open capture device '" + device + "'")) << error;
  }
}

TEST_F(AlsaPlugin, RefusedChannelsAndRateFailConfigureSayingWhatTheDeviceOffers) {
  std::string error = start_error("{device: beckon_test_two, channels: 4}");
  EXPECT_TRUE(contains(error, "'beckon_test_two' cannot record 4 channel(s)")) << error;
  EXPECT_TRUE(contains(error, "it offers 2 channel(s) only")) << error;

  error = start_error("{device: beckon_test_8k, rate: 16000, resample: false}");
  EXPECT_TRUE(
      contains(error, "'beckon_test_8k' cannot record 1 channel(s) of 16-bit PCM at 16000 Hz"))
      << error;
  EXPECT_TRUE(contains(error, "it records at 8000 Hz only")) << error;
  EXPECT_TRUE(contains(error, "resample: true")) << error;
}

TEST_F(AlsaPlugin, NullDeviceCapturesPacedChunksAndDeactivateEndsTheStream) {
  make("{device: 'null', rate: 16000, channels: 1, chunk_ms: 20}");
  const auto started = SteadyClock::now();
  ASSERT_TRUE(rt_->start());
  ASSERT_TRUE(wait_for_chunks(30)) << heard_.size() << " chunks";
  const auto elapsed = SteadyClock::now() - started;
  // Paced like a microphone: 30 chunks of 20 ms take about 0.6 s (at most one 100 ms buffer
  // comes at once, before pacing starts), not a burst. A ratio to the sound's duration.
  const std::chrono::duration<double> captured = elapsed;
  EXPECT_GE(captured.count() / (30 * 0.020), 0.66) << captured.count() << " s for 30 chunks";

  const std::int64_t now = wall_ns();
  for (std::size_t i = 0; i < heard_.size(); ++i) {
    const Heard& h = heard_[i];
    EXPECT_EQ(h.rate, 16000u);
    EXPECT_EQ(h.channels, 1);
    EXPECT_EQ(h.samples, 320u) << "chunk " << i;
    EXPECT_EQ(h.sequence, i);
    EXPECT_FALSE(h.end) << "chunk " << i;
    EXPECT_EQ(h.source, instance_);
    EXPECT_EQ(h.utterance, "null");
    EXPECT_LT(std::llabs(h.stamp - now), 5'000'000'000LL) << "stamp is not host (wall) time";
    if (i > 0) {
      EXPECT_GT(h.stamp, heard_[i - 1].stamp) << "chunk " << i;
    }
  }
  // Once paced, stamps advance by the chunk duration (they count samples, so this is a ratio of
  // stamps to the sound's duration, not of wall time).
  const double spread_ms = static_cast<double>(heard_[29].stamp - heard_[10].stamp) / 1e6;
  EXPECT_NEAR(spread_ms / (19 * 20.0), 1.0, 0.16) << spread_ms << " ms for 19 chunks";

  // Deactivate joins the capture thread; the stream's last chunk says it ended.
  ASSERT_EQ(rt_->transition(instance_, host::Transition::deactivate), host::Outcome::success);
  std::this_thread::sleep_for(milliseconds(100));
  drain();
  ASSERT_FALSE(heard_.empty());
  EXPECT_TRUE(heard_.back().end) << "no end_of_stream chunk at deactivate";
  for (std::size_t i = 0; i + 1 < heard_.size(); ++i) EXPECT_FALSE(heard_[i].end) << "chunk " << i;
  const std::size_t at_stop = heard_.size();
  std::this_thread::sleep_for(milliseconds(200));
  drain();
  EXPECT_EQ(heard_.size(), at_stop) << "chunks after deactivate";

  // Activated again, capture resumes; the sequence counts on since configure.
  ASSERT_EQ(rt_->transition(instance_, host::Transition::activate), host::Outcome::success);
  ASSERT_TRUE(wait_for_chunks(at_stop + 5));
  for (std::size_t i = 0; i < heard_.size(); ++i) EXPECT_EQ(heard_[i].sequence, i);
  EXPECT_FALSE(heard_[at_stop].end);
}

// Deactivate does not wait for the chunk under way: with one-second chunks it returns in a small
// fraction of one (a ratio to the chunk's duration, so a loaded machine does not fail it).
TEST_F(AlsaPlugin, DeactivateDoesNotWaitForTheChunkUnderWay) {
  make("{device: 'null', rate: 16000, channels: 1, chunk_ms: 1000}");
  ASSERT_TRUE(rt_->start());
  ASSERT_TRUE(wait_for_chunks(1));  // the first came out of the buffer; the next is a second away
  const auto before = SteadyClock::now();
  ASSERT_EQ(rt_->transition(instance_, host::Transition::deactivate), host::Outcome::success);
  const std::chrono::duration<double> took = SteadyClock::now() - before;
  EXPECT_LT(took.count() / 1.0, 0.25) << took.count() << " s to deactivate";
  std::this_thread::sleep_for(milliseconds(100));
  drain();
  ASSERT_FALSE(heard_.empty());
  EXPECT_TRUE(heard_.back().end) << "no end_of_stream chunk at deactivate";
}

TEST_F(AlsaPlugin, FourChannelsAreCarriedInterleaved) {
  make("{device: 'null', rate: 48000, channels: 4, chunk_ms: 10}");
  ASSERT_TRUE(rt_->start());
  ASSERT_TRUE(wait_for_chunks(5));
  for (const Heard& h : heard_) {
    EXPECT_EQ(h.rate, 48000u);
    EXPECT_EQ(h.channels, 4);
    EXPECT_EQ(h.samples, 480u * 4);
  }
}

// A device that is not the null PCM itself but delivers as fast as it is read (a multi device
// over null) is paced as well; the plug device resamples when allowed to.
TEST_F(AlsaPlugin, SoftwareDevicesArePacedAndPlugDevicesResample) {
  make("{device: beckon_test_two, channels: 2, chunk_ms: 20}");
  ASSERT_TRUE(rt_->start());
  std::this_thread::sleep_for(milliseconds(300));
  drain();
  // 300 ms: 15 chunks, plus at most a 100 ms buffer (5) before pacing starts, plus slack.
  EXPECT_GE(heard_.size(), 5u);
  EXPECT_LE(heard_.size(), 30u) << "not paced";
  for (const Heard& h : heard_) {
    EXPECT_EQ(h.channels, 2);
    EXPECT_EQ(h.samples, 320u * 2);
    EXPECT_EQ(h.utterance, "beckon_test_two");
  }
  rt_->stop();
  rt_.reset();
  heard_.clear();

  make("{device: beckon_test_8k, rate: 16000, resample: true}");
  ASSERT_TRUE(rt_->start());
  ASSERT_TRUE(wait_for_chunks(3));
  EXPECT_EQ(heard_.front().rate, 16000u);
  EXPECT_EQ(heard_.front().samples, 320u);
}

}  // namespace
}  // namespace beckon::test
