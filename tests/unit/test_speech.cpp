// speech.pocketsphinx: the endpointer on synthetic signals; real pocketsphinx decoding of
// espeak-ng speech (several voices and speeds) through the same stream, grammar and confidence
// the plugin uses; rejection of words outside the grammar and of noise; the shared recordings
// when present; and the plugin on the real bus (audio.file -> speech.pocketsphinx) including
// mute while the robot speaks and audio at the wrong rate.
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <random>
#include <vector>

#include "beckon/audio/audio.hpp"
#include "beckon/grammar/grammar.hpp"
#include "beckon/host/runtime.hpp"
#include "beckon/speech/endpointer.hpp"
#include "beckon/speech/recognizer.hpp"
#include "beckon/speech/stream.hpp"
#include "test_util.hpp"

#ifndef BECKON_SHARED_DATA_DIR
#error "BECKON_SHARED_DATA_DIR must be defined"
#endif

namespace beckon::test {
namespace {

namespace audio = beckon::audio;
namespace speech = beckon::speech;
namespace grammar = beckon::grammar;

constexpr int kRate = 16000;

std::vector<std::int16_t> tone(double seconds, double amplitude, double hz = 440) {
  std::vector<std::int16_t> out(static_cast<std::size_t>(seconds * kRate));
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = static_cast<std::int16_t>(amplitude * 32767 * std::sin(2 * M_PI * hz * static_cast<double>(i) / kRate));
  return out;
}

std::vector<std::int16_t> noise(double seconds, double amplitude, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, amplitude * 32767);
  std::vector<std::int16_t> out(static_cast<std::size_t>(seconds * kRate));
  for (auto& s : out) s = static_cast<std::int16_t>(std::clamp(n(rng), -32767.0, 32767.0));
  return out;
}

void append(std::vector<std::int16_t>& to, const std::vector<std::int16_t>& more) {
  to.insert(to.end(), more.begin(), more.end());
}

// espeak-ng, the program, into a 16 kHz mono signal; nullopt when it is not installed.
std::optional<std::vector<std::int16_t>> espeak(const TempDir& dir, const std::string& text,
                                                const std::string& voice = "en-us", int speed = 160) {
  static int counter = 0;
  const fs::path wav = dir.path() / ("say" + std::to_string(counter++) + ".wav");
  const std::string cmd = "espeak-ng -v " + voice + " -s " + std::to_string(speed) + " -w '" + wav.string() +
                          "' \"" + text + "\" > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return std::nullopt;
  audio::Pcm16 pcm = audio::resample(audio::downmix_to_mono(audio::read_sound(wav)), kRate);
  return pcm.samples;
}

const grammar::Grammar& movement() {
  static const grammar::Grammar g = grammar::Grammar::load(grammar::shipped_grammar_dir() / "movement.gram");
  return g;
}

speech::RecognizerOptions options_for(const grammar::Grammar& g) {
  speech::RecognizerOptions o;
  const fs::path model = speech::default_model_dir();
  o.acoustic_model = model / "en-us";
  o.dictionary = model / "cmudict-en-us.dict";
  o.language_model = model / "en-us.lm.bin";
  o.jsgf = g.to_jsgf();
  o.grammar_words = g.vocabulary();
  return o;
}

bool model_installed() { return fs::is_directory(speech::default_model_dir() / "en-us"); }

// One stretch of audio (with a second of silence before and after, as a microphone gives)
// through the stream; every utterance it produced.
std::vector<speech::StreamResult> decode(speech::Recognizer& r, const grammar::Grammar& g,
                                         const std::vector<std::int16_t>& speech_audio) {
  speech::StreamRecognizer stream(r, {}, [&g](const std::string& p) { return !p.empty() && g.match(p).matched; });
  std::vector<std::int16_t> all(kRate / 2, 0);
  append(all, speech_audio);
  append(all, std::vector<std::int16_t>(kRate, 0));
  std::vector<speech::StreamResult> out;
  const std::span<const std::int16_t> s(all);
  for (std::size_t i = 0; i < s.size(); i += 320)
    for (auto& res : stream.feed(s.subspan(i, std::min<std::size_t>(320, s.size() - i)))) out.push_back(std::move(res));
  if (auto res = stream.end_utterance()) out.push_back(std::move(*res));
  return out;
}

// The slots a sentence means under the movement grammar ("ten metres" = "ten meters").
std::map<std::string, std::string> meaning(const std::string& sentence) {
  std::map<std::string, std::string> out;
  for (const grammar::Slot& s : movement().match(sentence).slots) out[s.name] = s.text();
  return out;
}

class SpeechDecoding : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (model_installed()) recognizer_ = std::make_unique<speech::Recognizer>(options_for(movement()));
  }
  static void TearDownTestSuite() { recognizer_.reset(); }
  void SetUp() override {
    if (!recognizer_) GTEST_SKIP() << "pocketsphinx-en-us is not installed";
  }
  static std::unique_ptr<speech::Recognizer> recognizer_;
  TempDir dir_;
};
std::unique_ptr<speech::Recognizer> SpeechDecoding::recognizer_;

// --- endpointer ------------------------------------------------------------------------------

TEST(Endpointer, FindsABurstAndEndsAfterTheLongPause) {
  speech::Endpointer ep;
  std::vector<std::int16_t> audio = noise(1.0, 0.001);
  append(audio, tone(0.6, 0.3));
  append(audio, noise(1.0, 0.001, 8));
  std::vector<std::pair<speech::EndpointEvent, std::uint64_t>> events;
  for (std::size_t i = 0; i + 160 <= audio.size(); i += 160) {
    const auto e = ep.feed_frame(std::span<const std::int16_t>(audio).subspan(i, 160));
    if (e != speech::EndpointEvent::none) events.emplace_back(e, ep.position());
  }
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events.front().first, speech::EndpointEvent::speech_started);
  EXPECT_NEAR(static_cast<double>(ep.speech_start_sample()), kRate * 1.0, 160 * 2);
  EXPECT_EQ(events.back().first, speech::EndpointEvent::speech_ended);
  EXPECT_NEAR(static_cast<double>(ep.speech_end_sample()), kRate * 1.6, 160 * 2);
  // Decided one long pause (500 ms) after the burst ended.
  EXPECT_NEAR(static_cast<double>(events.back().second), kRate * 2.1, 160 * 3);
}

TEST(Endpointer, AClickIsNotSpeechAndSteadyNoiseNeverIs) {
  speech::Endpointer ep;
  std::vector<std::int16_t> audio = noise(0.5, 0.001);
  append(audio, tone(0.07, 0.5));  // 70 ms knock: shorter than min_speech_ms
  append(audio, noise(1.0, 0.001, 9));
  append(audio, noise(600.0, 0.05, 10));  // ten minutes of loud steady noise (fan, traffic)
  int ended = 0, discarded = 0;
  for (std::size_t i = 0; i + 160 <= audio.size(); i += 160) {
    const auto e = ep.feed_frame(std::span<const std::int16_t>(audio).subspan(i, 160));
    ended += e == speech::EndpointEvent::speech_ended ? 1 : 0;
    discarded += e == speech::EndpointEvent::discarded ? 1 : 0;
  }
  EXPECT_EQ(discarded, 2);  // the knock, and the onset of the noise before the floor learnt it
  EXPECT_LE(ended, 1) << "steady noise must not keep producing utterances";
  EXPECT_GT(ep.noise_floor_db(), -40.0) << "the floor followed the noise";
}

TEST(Endpointer, DigitalSilenceIsNeverSpeech) {
  speech::Endpointer ep;
  const std::vector<std::int16_t> silence(kRate * 5, 0);
  for (std::size_t i = 0; i + 160 <= silence.size(); i += 160)
    EXPECT_EQ(ep.feed_frame(std::span<const std::int16_t>(silence).subspan(i, 160)), speech::EndpointEvent::none);
}

// --- real decoding ---------------------------------------------------------------------------

TEST_F(SpeechDecoding, EspeakCommandsInSeveralVoicesAndSpeedsAreUnderstood) {
  const std::vector<std::string> commands = {"go forward ten meters", "stop", "go back two meters",
                                             "turn right ninety degrees"};
  const std::vector<std::pair<std::string, int>> voices = {{"en-us", 140}, {"en-us", 175}, {"en", 160},
                                                           {"en-us+m3", 150}};
  int right = 0, total = 0, wrong_accepted = 0;
  for (const auto& [voice, speed] : voices)
    for (const std::string& command : commands) {
      const auto audio = espeak(dir_, command, voice, speed);
      if (!audio) GTEST_SKIP() << "espeak-ng is not installed";
      ++total;
      const auto results = decode(*recognizer_, movement(), *audio);
      const speech::StreamResult* best = nullptr;
      for (const auto& r : results)
        if (!best || r.recognition.confidence > best->recognition.confidence) best = &r;
      const bool accepted = best && best->recognition.confidence >= 0.5;
      const bool same = best && meaning(best->recognition.text) == meaning(command);
      right += accepted && same ? 1 : 0;
      wrong_accepted += accepted && !same ? 1 : 0;
      std::printf("[%s %d] '%s' -> '%s' (%.3f)\n", voice.c_str(), speed, command.c_str(),
                  best ? best->recognition.text.c_str() : "", best ? best->recognition.confidence : 0.0);
      if (best && accepted) {
        // Word timings lie inside the utterance and in order.
        double last = 0;
        for (const auto& w : best->recognition.words) {
          EXPECT_GE(w.start_s, last - 1e-9);
          EXPECT_GT(w.end_s, w.start_s);
          last = w.end_s;
        }
      }
    }
  // Measured here: 10 of 16 right, 5 wrong commands (espeak's "ten" is often heard as "two",
  // "ninety" as "twenty"): pocketsphinx's en-us model and espeak's voice do not agree well.
  EXPECT_GE(right, total * 6 / 10) << right << " of " << total;
  EXPECT_LE(wrong_accepted, total * 4 / 10);
}

// Slots and the early end, on a voice and speed pocketsphinx hears right once it has heard the
// voice (accuracy over voices is the test above). Live CMN follows the voice: cold, "ten" is heard
// as "two", so the recognizer first hears the other commands as a running deployment would have
// (this test used to rely on running after the one above, in the same process).
TEST_F(SpeechDecoding, GoForwardTenMetersGivesItsSlots) {
  for (const char* before : {"stop", "go back two meters", "turn right ninety degrees"}) {
    const auto heard = espeak(dir_, before, "en-us", 175);
    if (!heard) GTEST_SKIP() << "espeak-ng is not installed";
    decode(*recognizer_, movement(), *heard);
  }
  const auto audio = espeak(dir_, "go forward ten meters", "en-us", 175);
  if (!audio) GTEST_SKIP() << "espeak-ng is not installed";
  const auto results = decode(*recognizer_, movement(), *audio);
  ASSERT_EQ(results.size(), 1u);
  const auto m = meaning(results[0].recognition.text);
  EXPECT_EQ(m, (std::map<std::string, std::string>{
                   {"action", "move"}, {"direction", "forward"}, {"distance", "10"}, {"unit", "meters"}}))
      << results[0].recognition.text;
  EXPECT_GE(results[0].recognition.confidence, 0.5);
  // Ended at the short pause because the sentence was complete: well before the long one.
  EXPECT_TRUE(results[0].early);
  EXPECT_LE(results[0].decided_sample - results[0].speech_end_sample, static_cast<std::uint64_t>(kRate * 0.15));
}

TEST_F(SpeechDecoding, WordsOutsideTheGrammarAreNotCommands) {
  int accepted = 0, total = 0;
  for (const char* text : {"banana", "what a lovely day", "hello there my friend", "the weather is nice"}) {
    const auto audio = espeak(dir_, text);
    if (!audio) GTEST_SKIP() << "espeak-ng is not installed";
    for (const auto& r : decode(*recognizer_, movement(), *audio)) {
      ++total;
      if (r.recognition.confidence >= 0.5 && movement().match(r.recognition.text).matched) {
        ++accepted;
        ADD_FAILURE() << "'" << text << "' became the command '" << r.recognition.text << "'";
      }
    }
  }
  EXPECT_EQ(accepted, 0) << "of " << total;
}

TEST_F(SpeechDecoding, NoiseAndSilenceGiveNoCommand) {
  std::vector<std::int16_t> audio = noise(2.0, 0.002);
  append(audio, noise(0.8, 0.2, 11));  // a burst of loud noise
  append(audio, noise(2.0, 0.002, 12));
  append(audio, std::vector<std::int16_t>(kRate * 3, 0));
  for (const auto& r : decode(*recognizer_, movement(), audio))
    EXPECT_FALSE(r.recognition.confidence >= 0.5 && movement().match(r.recognition.text).matched)
        << "noise became '" << r.recognition.text << "'";
}

TEST_F(SpeechDecoding, PushToTalkDecodesEverythingUntilTheRelease) {
  const auto audio = espeak(dir_, "go back two meters", "en-us", 175);
  if (!audio) GTEST_SKIP() << "espeak-ng is not installed";
  speech::StreamOptions ptt;
  ptt.push_to_talk = true;
  speech::StreamRecognizer stream(*recognizer_, ptt);
  std::vector<std::int16_t> held(kRate / 4, 0);  // button pressed a little before speaking
  append(held, *audio);
  append(held, std::vector<std::int16_t>(kRate / 4, 0));
  for (std::size_t i = 0; i < held.size(); i += 320)
    EXPECT_TRUE(stream.feed(std::span<const std::int16_t>(held).subspan(i, std::min<std::size_t>(320, held.size() - i)))
                    .empty()) << "push-to-talk must not end by itself";
  const auto r = stream.end_utterance();  // the release
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(meaning(r->recognition.text), meaning("go back two meters")) << r->recognition.text;
  EXPECT_EQ(r->speech_end_sample - r->speech_start_sample, held.size());
  EXPECT_FALSE(stream.end_utterance().has_value());  // released twice: nothing more
}

TEST_F(SpeechDecoding, NbestAlternativesAreOtherGrammarSentences) {
  const auto audio = espeak(dir_, "go back two meters", "en-us", 175);
  if (!audio) GTEST_SKIP() << "espeak-ng is not installed";
  const auto results = decode(*recognizer_, movement(), *audio);
  ASSERT_EQ(results.size(), 1u);
  const speech::Recognition& r = results[0].recognition;
  ASSERT_FALSE(r.alternatives.empty());
  EXPECT_LE(r.alternatives.size(), 4u);  // nbest 5 = the best and four more
  for (const std::string& alt : r.alternatives) {
    EXPECT_NE(alt, r.text);
    EXPECT_TRUE(movement().match(alt).matched) << alt;
  }
}

TEST(SpeechKeywords, AKeyphraseIsSpottedInsideASentence) {
  if (!model_installed()) GTEST_SKIP() << "pocketsphinx-en-us is not installed";
  TempDir dir;
  const auto audio = espeak(dir, "robot please stop now", "en-us", 160);
  if (!audio) GTEST_SKIP() << "espeak-ng is not installed";
  speech::RecognizerOptions o = options_for(movement());
  o.jsgf.clear();
  o.keyphrases = {"stop", "go back"};
  speech::Recognizer r(o);
  std::string heard;
  for (const auto& res : decode(r, movement(), *audio)) heard += res.recognition.text + "|";
  EXPECT_NE(heard.find("stop"), std::string::npos) << heard;
  EXPECT_EQ(heard.find("go back"), std::string::npos) << heard;
}

TEST_F(SpeechDecoding, ConfidenceFollowsTheCalibration) {
  const speech::Calibration c{0.2, -1.0};
  EXPECT_NEAR(c(5.0), 0.5, 1e-12);
  EXPECT_LT(c(0.0), 0.5);
  EXPECT_GT(c(30.0), 0.99);
}

TEST(SpeechRecognizer, AWordMissingFromTheDictionaryIsAClearError) {
  if (!model_installed()) GTEST_SKIP() << "pocketsphinx-en-us is not installed";
  const auto g = grammar::Grammar::parse("#JSGF V1.0;\ngrammar g;\npublic <a> = go zorblaxqt;\n");
  try {
    speech::Recognizer r(options_for(g));
    FAIL() << "no error";
  } catch (const speech::SpeechError& e) {
    EXPECT_NE(std::string(e.what()).find("zorblaxqt"), std::string::npos) << e.what();
  }
  auto o = options_for(g);
  o.pronunciations = {{"zorblaxqt", "Z AO R B L AE K S"}};
  EXPECT_NO_THROW(speech::Recognizer r(o));  // the pronunciations parameter fixes it
}

TEST(SpeechRecognizer, AMissingModelIsAClearError) {
  auto o = options_for(movement());
  o.acoustic_model = "/nonexistent/model";
  try {
    speech::Recognizer r(o);
    FAIL() << "no error";
  } catch (const speech::SpeechError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/model"), std::string::npos) << e.what();
  }
}

// --- shared recordings -----------------------------------------------------------------------

TEST_F(SpeechDecoding, SharedGoForwardRecording) {
  const fs::path file = fs::path(BECKON_SHARED_DATA_DIR) / "speech/pocketsphinx/goforward.raw";
  if (!fs::exists(file)) GTEST_SKIP() << "shared recording " << file << " is absent";
  const audio::Pcm16 pcm = audio::read_raw(file, {16000, 1});
  const auto results = decode(*recognizer_, movement(), pcm.samples);
  ASSERT_FALSE(results.empty());
  const auto m = meaning(results.back().recognition.text);
  EXPECT_EQ(results.back().recognition.text, "go forward ten meters");
  EXPECT_EQ(m.at("action"), "move");
  EXPECT_EQ(m.at("direction"), "forward");
  EXPECT_EQ(m.at("distance"), "10");
  EXPECT_EQ(m.at("unit"), "meters");
}

// A fresh recogniser's cepstral mean is the model's, not the microphone's: while it is cold each
// utterance is decoded twice, and the answer is the second pass — exactly what a recogniser
// that had already heard the same audio once gives.
TEST(SpeechRecognizer, ColdStartDecodesAnUtteranceAgainWithTheMovedMean) {
  if (!model_installed()) GTEST_SKIP() << "pocketsphinx-en-us is not installed";
  TempDir dir;
  const auto words = espeak(dir, "turn left", "en-us", 140);
  if (!words) GTEST_SKIP() << "espeak-ng is not installed";
  speech::RecognizerOptions twice = options_for(movement());
  ASSERT_GT(twice.cold_redecode_s, 0);  // the default
  speech::RecognizerOptions once = twice;
  once.cold_redecode_s = 0;
  speech::Recognizer cold(twice), warmed(once);
  const auto first = decode(cold, movement(), *words);
  decode(warmed, movement(), *words);  // heard once: the mean has moved
  const auto second = decode(warmed, movement(), *words);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(first[0].recognition.text, second[0].recognition.text);
  EXPECT_DOUBLE_EQ(first[0].recognition.margin, second[0].recognition.margin);
  // Word times are the second pass's, still counted from the utterance's start.
  ASSERT_FALSE(first[0].recognition.words.empty());
  EXPECT_NEAR(first[0].recognition.words.front().start_s, second[0].recognition.words.front().start_s, 1e-9);
}

// --- the plugin on the bus -------------------------------------------------------------------

class SpeechPlugin : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!model_installed()) GTEST_SKIP() << "pocketsphinx-en-us is not installed";
    for (const char* lib : {"libbeckon_audio_file.so", "libbeckon_speech_pocketsphinx.so"})
      registry_.add_library(fs::path(BECKON_BUILD_PLUGIN_DIR) / lib);
  }

  // A replay deployment of `instances` (YAML list items), the audio topic (and `extra_topics`)
  // reliable and deep so not one chunk is lost.
  std::unique_ptr<host::Runtime> runtime(const std::string& instances, const std::vector<std::string>& extra_topics = {}) {
    std::string yaml = "beckon: 1\ndomain: " + std::to_string(BECKON_TEST_DOMAIN) +
                       "\nclock: replay\nlinger: 0\nqos:\n";
    for (const std::string& topic : extra_topics) yaml += "  " + topic + ": {reliability: reliable, depth: 1000}\n";
    yaml += "  " + audio_topic_ + ": {reliability: reliable, depth: 1000}\ninstances:\n" + instances;
    host::Runtime::Options o;
    o.log_level = BECKON_LOG_ERROR;
    o.publish_health = false;
    return std::make_unique<host::Runtime>(host::load_deployment(dir_.write("d.yaml", yaml), registry_), o);
  }

  // audio.file -> speech.pocketsphinx, with a reader of the utterances.
  std::unique_ptr<host::Runtime> make(const std::string& file_params, const std::string& speech_params = "{}") {
    auto rt = runtime("  - name: mic\n    plugin: audio.file\n    params: " + file_params + "\n    remap: {audio: " +
                      audio_topic_ + "}\n" + "  - name: " + instance_ + "\n    plugin: speech.pocketsphinx\n    params: " +
                      speech_params + "\n    remap: {audio: " + audio_topic_ + ", utterance: " + utterance_topic_ +
                      ", speaking: " + speaking_topic_ + "}\n");
    utterances_ = std::make_unique<TestReader<beckon_msg_Utterance>>(rt->participant(), utterance_topic_, command_qos().get());
    EXPECT_TRUE(utterances_->ok());
    return rt;
  }

  static host::QosPtr command_qos() {
    host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND);
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
    return q;
  }

  void run(host::Runtime& rt, double seconds) {
    rt.spin(seconds);
    for (int i = 0; i < 20; ++i) {
      rt.spin(0.001);
      utterances_->take([&](const beckon_msg_Utterance& u) {
        std::map<std::string, std::string> slots;
        for (const auto& [k, v] : slots_of(u.slots)) slots[k] = v;
        std::string words;
        for (std::uint32_t w = 0; w < u.words._length; ++w) words += std::string(str(u.words._buffer[w].text)) + " ";
        seen_words_.push_back(words);
        seen_.push_back({std::string(str(u.text)), u.confidence, std::string(str(u.modality)), slots,
                         u.words._length, u.speech_end_ns > u.speech_start_ns, std::string(str(u.utterance_id))});
      });
    }
  }

  fs::path wav_of(const std::string& text, const std::string& name) {
    const auto audio = espeak(dir_, text, "en-us", 175);
    if (!audio) return {};
    audio::Pcm16 pcm{kRate, 1, *audio};
    std::vector<std::int16_t> padded(kRate / 2, 0);
    append(padded, pcm.samples);
    append(padded, std::vector<std::int16_t>(kRate, 0));
    pcm.samples = padded;
    return write_wav(name, pcm);
  }

  fs::path write_wav(const std::string& name, const audio::Pcm16& pcm) {
    std::string bytes = "RIFF0000WAVEfmt ";
    auto put32 = [&](std::uint32_t v) { for (int i = 0; i < 4; ++i) bytes += static_cast<char>((v >> (8 * i)) & 0xff); };
    auto put16 = [&](std::uint16_t v) { for (int i = 0; i < 2; ++i) bytes += static_cast<char>((v >> (8 * i)) & 0xff); };
    put32(16); put16(1); put16(pcm.channels); put32(pcm.sample_rate); put32(pcm.sample_rate * 2 * pcm.channels);
    put16(static_cast<std::uint16_t>(2 * pcm.channels)); put16(16);
    bytes += "data";
    put32(static_cast<std::uint32_t>(pcm.samples.size() * 2));
    for (const std::int16_t s : pcm.samples) put16(static_cast<std::uint16_t>(s));
    return dir_.write(name, bytes);
  }

  struct Seen {
    std::string text;
    double confidence;
    std::string modality;
    std::map<std::string, std::string> slots;
    std::uint32_t words;
    bool timed;
    std::string utterance_id;
  };

  host::Registry registry_;
  TempDir dir_;
  const std::string instance_ = "speech_" + std::to_string(getpid());
  const std::string audio_topic_ = unique_topic("audio");
  const std::string utterance_topic_ = unique_topic("utterance");
  const std::string speaking_topic_ = unique_topic("speaking");
  std::unique_ptr<TestReader<beckon_msg_Utterance>> utterances_;
  std::vector<Seen> seen_;
  std::vector<std::string> seen_words_;
};

TEST_F(SpeechPlugin, SpokenCommandBecomesAnUtteranceWithSlotsAndTimings) {
  // A sentence every espeak voice above is heard right in.
  const fs::path wav = wav_of("go back two meters", "go.wav");
  if (wav.empty()) GTEST_SKIP() << "espeak-ng is not installed";
  auto rt = make("{input: " + wav.string() + ", realtime: true}");
  ASSERT_TRUE(rt->start());
  run(*rt, 6.0);
  ASSERT_EQ(seen_.size(), 1u);
  EXPECT_EQ(seen_[0].modality, "speech");
  EXPECT_GE(seen_[0].confidence, 0.5);
  EXPECT_EQ(seen_[0].slots.at("distance"), "2");
  EXPECT_EQ(seen_[0].slots.at("direction"), "backward");
  EXPECT_EQ(seen_[0].words, 4u) << seen_words_[0];
  EXPECT_TRUE(seen_[0].timed);
  EXPECT_EQ(seen_[0].utterance_id, wav.string());
  rt->stop();
}

TEST_F(SpeechPlugin, AudioIsIgnoredWhileTheRobotSpeaks) {
  const fs::path wav = wav_of("go forward ten meters", "go.wav");
  if (wav.empty()) GTEST_SKIP() << "espeak-ng is not installed";
  auto rt = make("{input: " + wav.string() + ", realtime: true}");
  // The robot's speaking state, latched as output.espeak publishes it.
  TestWriter<beckon_msg_SpeakingState> speaking(rt->participant(), speaking_topic_,
                                                host::make_qos(BECKON_QOS_STATE).get());
  ASSERT_TRUE(speaking.ok());
  Sample<beckon_msg_SpeakingState> state;
  state->speaking = true;
  assign(state->text, "I am talking");
  ASSERT_TRUE(speaking.write(*state));
  ASSERT_TRUE(rt->start());
  run(*rt, 6.0);
  EXPECT_TRUE(seen_.empty()) << "heard '" << (seen_.empty() ? "" : seen_[0].text) << "' while speaking";
  rt->stop();
}

TEST_F(SpeechPlugin, AudioAtTheWrongRateIsRefusedNotDecoded) {
  const fs::path wav = wav_of("go forward ten meters", "go.wav");
  if (wav.empty()) GTEST_SKIP() << "espeak-ng is not installed";
  auto rt = make("{input: " + wav.string() + ", rate: 8000}");
  ASSERT_TRUE(rt->start());
  run(*rt, 6.0);
  EXPECT_TRUE(seen_.empty());
  for (const auto& s : rt->status()) EXPECT_EQ(s.state, host::State::active) << s.name << ": " << s.error;
  rt->stop();
}

TEST_F(SpeechPlugin, ABrokenGrammarFailsConfigureWithItsPosition) {
  const fs::path bad = dir_.write("bad.gram", "#JSGF V1.0;\ngrammar bad;\npublic <a> = go <missing>;\n");
  const fs::path wav = write_wav("silence.wav", audio::Pcm16{kRate, 1, std::vector<std::int16_t>(kRate, 0)});
  auto rt = make("{input: " + wav.string() + "}", "{grammar: " + bad.string() + "}");
  EXPECT_FALSE(rt->start());
  bool named = false;
  for (const auto& s : rt->status())
    if (s.name == instance_) named = s.error.find("bad.gram:3:") != std::string::npos;
  EXPECT_TRUE(named);
}

// Far-field speech at `azimuth` (rad, left positive) on the Kinect v1 array along y: channel i
// is the speech delayed by -y_i sin(azimuth) / c, by a Kaiser-windowed sinc (fractional delays).
std::vector<std::int16_t> kinect_four_channels(const std::vector<std::int16_t>& mono, double azimuth) {
  const double y[4] = {-0.113, 0.036, 0.076, 0.113};
  constexpr int half = 32;
  const auto bessel0 = [](double x) {
    double sum = 1, term = 1;
    for (int k = 1; k < 30; ++k) {
      term *= (x / (2 * k)) * (x / (2 * k));
      sum += term;
    }
    return sum;
  };
  std::vector<std::int16_t> out(mono.size() * 4, 0);
  for (int c = 0; c < 4; ++c) {
    const double delay = -y[c] * std::sin(azimuth) / 343.0 * kRate;  // samples
    for (std::size_t n = 0; n < mono.size(); ++n) {
      double acc = 0;
      for (int k = -half; k <= half; ++k) {
        const long src = static_cast<long>(n) - k;
        if (src < 0 || src >= static_cast<long>(mono.size())) continue;
        const double t = k - delay;
        const double sinc = std::abs(t) < 1e-9 ? 1.0 : std::sin(M_PI * t) / (M_PI * t);
        const double r = t / (half + 1);
        const double window = std::abs(r) >= 1 ? 0 : bessel0(8.0 * std::sqrt(1 - r * r)) / bessel0(8.0);
        acc += mono[static_cast<std::size_t>(src)] * sinc * window;
      }
      out[n * 4 + static_cast<std::size_t>(c)] = static_cast<std::int16_t>(std::clamp(acc, -32767.0, 32767.0));
    }
  }
  return out;
}

TEST_F(SpeechPlugin, TheSpeakersDirectionIsAttachedToTheUtterance) {
  registry_.add_library(fs::path(BECKON_BUILD_PLUGIN_DIR) / "libbeckon_audio_direction.so");
  const auto audio = espeak(dir_, "go back two meters", "en-us", 175);
  if (!audio) GTEST_SKIP() << "espeak-ng is not installed";
  std::vector<std::int16_t> padded(kRate / 2, 0);
  append(padded, *audio);
  append(padded, std::vector<std::int16_t>(kRate, 0));
  const fs::path wav = write_wav("array.wav", audio::Pcm16{kRate, 4, kinect_four_channels(padded, 30 * M_PI / 180)});
  const std::string direction_topic = unique_topic("sound_direction");
  auto rt = runtime("  - name: mic\n    plugin: audio.file\n    params: {input: " + wav.string() + ", mono: false}\n"
                    "    remap: {audio: " + audio_topic_ + "}\n"
                    "  - name: where\n    plugin: audio.direction\n    remap: {audio: " + audio_topic_ +
                        ", direction: " + direction_topic + "}\n"
                    "  - name: " + instance_ + "\n    plugin: speech.pocketsphinx\n    params: {channel: 0}\n"
                    "    remap: {audio: " + audio_topic_ + ", direction: " + direction_topic + ", utterance: " +
                        utterance_topic_ + ", speaking: " + speaking_topic_ + "}\n",
                    {direction_topic});
  TestReader<beckon_msg_Utterance> utterances(rt->participant(), utterance_topic_, command_qos().get());
  ASSERT_TRUE(rt->start());
  rt->spin(6.0);
  std::vector<std::pair<bool, double>> seen;
  for (int i = 0; i < 20; ++i) {
    rt->spin(0.001);
    utterances.take([&](const beckon_msg_Utterance& u) { seen.emplace_back(u.has_direction, u.direction); });
  }
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_TRUE(seen[0].first);
  EXPECT_NEAR(seen[0].second * 180 / M_PI, 30.0, 5.0);
  rt->stop();
}

TEST_F(SpeechPlugin, SpokenSentencesBecomeIntentsOrAnAgainPlease) {
  registry_.add_library(fs::path(BECKON_BUILD_PLUGIN_DIR) / "libbeckon_intent_grammar.so");
  const fs::path command = wav_of("go back two meters", "command.wav");
  if (command.empty()) GTEST_SKIP() << "espeak-ng is not installed";
  const fs::path chatter = wav_of("what a lovely day", "chatter.wav");
  const std::string intent_topic = unique_topic("intent"), say_topic = unique_topic("say");
  auto rt = runtime("  - name: mic\n    plugin: audio.file\n    params: {files: [" + command.string() + ", " +
                    chatter.string() + "], gap: 0.5}\n    remap: {audio: " + audio_topic_ + "}\n"
                    "  - name: " + instance_ + "\n    plugin: speech.pocketsphinx\n"
                    "    remap: {audio: " + audio_topic_ + ", utterance: " + utterance_topic_ + ", speaking: " +
                        speaking_topic_ + "}\n"
                    "  - name: understand\n    plugin: intent.grammar\n"
                    "    remap: {utterance: " + utterance_topic_ + ", intent: " + intent_topic + ", say: " + say_topic +
                        "}\n");
  TestReader<beckon_msg_Intent> intents(rt->participant(), intent_topic, command_qos().get());
  TestReader<std_msgs_msg_dds__String_> says(rt->participant(), say_topic, command_qos().get());
  ASSERT_TRUE(rt->start());
  rt->spin(10.0);
  std::vector<std::string> actions, said;
  std::map<std::string, std::string> slots;
  for (int i = 0; i < 20; ++i) {
    rt->spin(0.001);
    intents.take([&](const beckon_msg_Intent& in) {
      actions.emplace_back(str(in.action));
      for (const auto& [k, v] : slots_of(in.slots)) slots[k] = v;
      EXPECT_EQ(strings_of(in.modalities), std::vector<std::string>{"speech"});
    });
    says.take([&](const std_msgs_msg_dds__String_& m) { said.emplace_back(str(m.data_)); });
  }
  EXPECT_EQ(actions, std::vector<std::string>{"move"});  // the chatter commands nothing
  EXPECT_EQ(slots["direction"], "backward");
  EXPECT_EQ(slots["distance"], "2");
  EXPECT_EQ(said, std::vector<std::string>{"Again, please."});
  rt->stop();
}

}  // namespace
}  // namespace beckon::test
