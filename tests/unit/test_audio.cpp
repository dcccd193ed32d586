// beckon::audio (WAV and raw reading, conversion, resampling, downmix) on files the tests write
// themselves, the audio.file plugin under the replay clock, and the shared speech corpus.
#include <cmath>
#include <numbers>
#include <set>

#include <sndfile.h>

#include "beckon/audio/audio.hpp"
#include "beckon/host/runtime.hpp"
#include "test_util.hpp"

#ifndef BECKON_SHARED_DATA_DIR
#error "BECKON_SHARED_DATA_DIR must be defined"
#endif

namespace beckon::test {
namespace {

namespace audio = beckon::audio;
using Bytes = std::string;  // TempDir::write takes the file's bytes as a string

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

void put16(Bytes& b, std::uint32_t v) {
  b += static_cast<char>(v & 0xff);
  b += static_cast<char>((v >> 8) & 0xff);
}
void put32(Bytes& b, std::uint32_t v) {
  put16(b, v & 0xffff);
  put16(b, v >> 16);
}

struct WavSpec {
  std::uint16_t format_tag = 1;  // 1 PCM, 3 float, 2 ADPCM, ...
  std::uint16_t channels = 1;
  std::uint32_t rate = 16000;
  std::uint16_t bits = 16;
  bool extensible = false;
  bool junk_chunk = false;  // an unknown chunk before fmt, odd-sized to test the padding
};

// A RIFF/WAVE file around already encoded sample bytes.
Bytes wav_bytes(const WavSpec& s, const Bytes& data) {
  Bytes fmt;
  put16(fmt, s.extensible ? 0xFFFE : s.format_tag);
  put16(fmt, s.channels);
  put32(fmt, s.rate);
  const std::uint16_t block = static_cast<std::uint16_t>(s.channels * (s.bits / 8));
  put32(fmt, s.rate * block);
  put16(fmt, block);
  put16(fmt, s.bits);
  if (s.extensible) {
    put16(fmt, 22);
    put16(fmt, s.bits);
    put32(fmt, s.channels == 2 ? 3 : 4);  // channel mask
    put16(fmt, s.format_tag);              // sub-format GUID: tag, then the fixed tail
    fmt += std::string("\x00\x00\x00\x00\x10\x00\x80\x00\x00\xAA\x00\x38\x9B\x71", 14);
  }
  Bytes body = "WAVE";
  if (s.junk_chunk) {
    body += "LIST";
    put32(body, 3);
    body += std::string("abc\0", 4);  // 3 bytes + pad
  }
  body += "fmt ";
  put32(body, static_cast<std::uint32_t>(fmt.size()));
  body += fmt;
  body += "data";
  put32(body, static_cast<std::uint32_t>(data.size()));
  body += data;
  Bytes file = "RIFF";
  put32(file, static_cast<std::uint32_t>(body.size()));
  return file + body;
}

// Sample i of channel c of the test signal, in -1..1: a different tone per channel.
double test_signal(std::size_t i, std::size_t c, double rate) {
  return 0.5 * std::sin(2 * std::numbers::pi * (440.0 * (c + 1)) * static_cast<double>(i) / rate);
}

// The test signal encoded in the container format of the spec.
Bytes encode(const WavSpec& s, std::size_t frames) {
  Bytes out;
  for (std::size_t i = 0; i < frames; ++i)
    for (std::size_t c = 0; c < s.channels; ++c) {
      const double x = test_signal(i, c, s.rate);
      if (s.format_tag == 3 && s.bits == 32) {
        const float f = static_cast<float>(x);
        std::uint32_t u;
        std::memcpy(&u, &f, 4);
        put32(out, u);
      } else if (s.format_tag == 3) {
        std::uint64_t u;
        std::memcpy(&u, &x, 8);
        put32(out, static_cast<std::uint32_t>(u));
        put32(out, static_cast<std::uint32_t>(u >> 32));
      } else if (s.bits == 8) {
        out += static_cast<char>(static_cast<std::uint8_t>(std::lround(x * 127) + 128));
      } else {
        // Full-scale integer of `bits`, little endian.
        const double scale = std::ldexp(1.0, s.bits - 1) - 1;
        const auto v = static_cast<std::int64_t>(std::llround(x * scale));
        for (int byte = 0; byte < s.bits / 8; ++byte) out += static_cast<char>((v >> (8 * byte)) & 0xff);
      }
    }
  return out;
}

std::string read_error(const std::filesystem::path& file) {
  try {
    audio::read_audio_file(file);
  } catch (const audio::AudioError& e) {
    return e.what();
  }
  return "(no error)";
}

// --- WAV reading -----------------------------------------------------------------------------

TEST(Wav, ReadsEveryIntegerAndFloatFormat) {
  TempDir dir;
  const std::vector<WavSpec> specs = {
      {1, 1, 16000, 8},  {1, 1, 16000, 16}, {1, 2, 44100, 16}, {1, 1, 48000, 24}, {1, 2, 48000, 32},
      {3, 1, 8000, 32},  {3, 2, 16000, 64}, {1, 2, 48000, 16, true}, {3, 4, 16000, 32, true},
      {1, 1, 22050, 24, true}, {1, 3, 8000, 16, false, true}};
  constexpr std::size_t kFrames = 1000;
  for (const WavSpec& s : specs) {
    const std::string label = "tag " + std::to_string(s.format_tag) + ", " + std::to_string(s.bits) + " bit, " +
                              std::to_string(s.channels) + " ch, " + std::to_string(s.rate) + " Hz" +
                              (s.extensible ? ", extensible" : "") + (s.junk_chunk ? ", LIST chunk" : "");
    const auto file = dir.write("t.wav", wav_bytes(s, encode(s, kFrames)));
    audio::Pcm16 pcm;
    ASSERT_NO_THROW(pcm = audio::read_sound(file)) << label;
    EXPECT_EQ(pcm.sample_rate, s.rate) << label;
    EXPECT_EQ(pcm.channels, s.channels) << label;
    ASSERT_EQ(pcm.frames(), kFrames) << label;
    // 8-bit audio keeps 7 bits of the signal; the others are within a couple of int16 steps.
    const double tolerance = s.bits == 8 ? 300 : 2;
    double worst = 0;
    for (std::size_t i = 0; i < kFrames; ++i)
      for (std::size_t c = 0; c < s.channels; ++c)
        worst = std::max(worst, std::fabs(pcm.samples[i * s.channels + c] - test_signal(i, c, s.rate) * 32767));
    EXPECT_LE(worst, tolerance) << label;
  }
}

TEST(Wav, ErrorsNameTheFileAndTheProblem) {
  TempDir dir;
  const WavSpec pcm16{1, 1, 16000, 16};
  const Bytes good = wav_bytes(pcm16, encode(pcm16, 100));
  struct Case {
    std::string name;
    Bytes bytes;
    std::string expected;
  };
  WavSpec adpcm = pcm16;
  adpcm.format_tag = 2;
  adpcm.bits = 4;
  WavSpec zero = pcm16;
  zero.channels = 0;
  WavSpec absurd = pcm16;
  absurd.rate = 40'000'000;
  WavSpec extensible_adpcm = adpcm;
  extensible_adpcm.extensible = true;
  // The messages are libsndfile's where it refuses a file, beckon's where beckon's own checks do
  // (a plausible rate, a whole file).
  const std::vector<Case> cases = {
      {"empty.wav", "", "not a RIFF/WAVE file"},
      {"text.wav", "hello, I am not a sound file at all", "not a RIFF/WAVE file"},
      {"rf64.wav", "RF64\xff\xff\xff\xffWAVE", "RF64"},
      {"short_header.wav", good.substr(0, 30), "No 'data' chunk"},
      {"no_fmt.wav", good.substr(0, 12), "No 'data' chunk"},
      {"short_data.wav", good.substr(0, good.size() - 51), "truncated data"},
      {"adpcm.wav", wav_bytes(adpcm, Bytes(100, '\0')), "Malformed 'fmt ' chunk"},
      {"ext_adpcm.wav", wav_bytes(extensible_adpcm, Bytes(100, '\0')), "error"},
      {"zero_channels.wav", wav_bytes(zero, Bytes(100, '\0')), "Channel count is zero"},
      {"absurd_rate.wav", wav_bytes(absurd, encode(pcm16, 10)), "implausible sample rate 40000000"},
  };
  for (const Case& c : cases) {
    const auto file = dir.write(c.name, c.bytes);
    const std::string error = read_error(file);
    EXPECT_TRUE(contains(error, c.name)) << c.name << ": " << error;
    EXPECT_TRUE(contains(error, c.expected)) << c.name << ": " << error;
  }
  EXPECT_TRUE(contains(read_error(dir.path() / "missing.wav"), "cannot open")) << read_error(dir.path() / "missing.wav");
}

// libsndfile decodes what the hand-written reader refused: compressed WAV encodings and FLAC,
// written here by libsndfile itself, come back as the signal that went in.
TEST(Sound, CompressedEncodingsAndFlacDecode) {
  TempDir dir;
  const audio::Pcm16 tone = [] {
    audio::Pcm16 p{16000, 1, {}};
    for (std::size_t i = 0; i < 4000; ++i) p.samples.push_back(static_cast<std::int16_t>(std::lround(test_signal(i, 0, 16000) * 32767)));
    return p;
  }();
  struct Encoding {
    const char* file;
    int format;
    double tolerance;  // int16 steps
  };
  for (const Encoding& e : {Encoding{"mulaw.wav", SF_FORMAT_WAV | SF_FORMAT_ULAW, 700},
                            Encoding{"ima.wav", SF_FORMAT_WAV | SF_FORMAT_IMA_ADPCM, 1500},
                            Encoding{"tone.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 0},
                            Encoding{"tone.aiff", SF_FORMAT_AIFF | SF_FORMAT_PCM_24, 0}}) {
    const fs::path file = dir.path() / e.file;
    SF_INFO info{};
    info.samplerate = 16000;
    info.channels = 1;
    info.format = e.format;
    SNDFILE* f = sf_open(file.c_str(), SFM_WRITE, &info);
    ASSERT_NE(f, nullptr) << e.file << ": " << sf_strerror(nullptr);
    sf_writef_short(f, tone.samples.data(), static_cast<sf_count_t>(tone.frames()));
    sf_close(f);
    const audio::Pcm16 back = audio::read_audio_file(file);
    EXPECT_EQ(back.sample_rate, 16000u) << e.file;
    ASSERT_GE(back.frames(), tone.frames()) << e.file;  // block codecs pad the last block
    double worst = 0;  // after the first 500 samples, in which ADPCM's step size adapts
    for (std::size_t i = 500; i < tone.frames(); ++i) worst = std::max(worst, std::fabs(back.samples[i] - tone.samples[i] * 1.0));
    EXPECT_LE(worst, e.tolerance) << e.file;
  }
}

TEST(Wav, EveryTruncationAndCorruptionIsACleanError) {
  // Whatever the bytes, the reader either decodes them or throws AudioError: never a crash or
  // a read past the end (the ASan build checks the latter).
  WavSpec spec{1, 2, 48000, 24, true, true};
  const Bytes good = wav_bytes(spec, encode(spec, 50));
  const auto as_bytes = [](const Bytes& b) { return std::as_bytes(std::span(b.data(), b.size())); };
  for (std::size_t n = 0; n < good.size(); ++n)
    EXPECT_THROW(audio::decode_sound(as_bytes(good.substr(0, n)), "cut"), audio::AudioError) << n << " bytes";
  std::uint32_t seed = 12345;
  for (int round = 0; round < 2000; ++round) {
    Bytes bad = good;
    for (int k = 0; k < 3; ++k) {
      seed = seed * 1664525u + 1013904223u;
      bad[(seed >> 8) % 80] = static_cast<char>(seed >> 24);  // the headers live in the first 80 bytes
    }
    try {
      audio::decode_sound(as_bytes(bad), "corrupt");
    } catch (const audio::AudioError&) {
    }
  }
}

TEST(Wav, WritesWhatItReadsBackAndNeverHalfAFile) {
  TempDir dir;
  audio::Pcm16 stereo{44100, 2, {}};
  for (int i = 0; i < 1000; ++i) stereo.samples.push_back(static_cast<std::int16_t>(i * 67 - 32768));
  const fs::path file = dir.path() / "out.wav";
  audio::write_wav(file, stereo);
  const audio::Pcm16 back = audio::read_sound(file);
  EXPECT_EQ(back.sample_rate, 44100u);
  EXPECT_EQ(back.channels, 2);
  EXPECT_EQ(back.samples, stereo.samples);
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_EQ(e.path(), file);  // no .part left
  EXPECT_THROW(audio::write_wav(dir.path() / "bad.wav", {0, 1, {}}), audio::AudioError);
  try {
    audio::write_wav(dir.path() / "no/such/folder.wav", stereo);
    FAIL() << "wrote into a missing folder";
  } catch (const audio::AudioError& e) {
    EXPECT_NE(std::string(e.what()).find("folder.wav"), std::string::npos) << e.what();
  }
}

TEST(Raw, ReadsADeclaredFormatAndRejectsPartialFrames) {
  TempDir dir;
  Bytes bytes;
  for (const std::int16_t v : {0, 1, -1, 32767, -32768, 1234}) put16(bytes, static_cast<std::uint16_t>(v));
  const auto file = dir.write("x.raw", bytes);
  const audio::Pcm16 stereo = audio::read_audio_file(file, {8000, 2});
  EXPECT_EQ(stereo.sample_rate, 8000u);
  EXPECT_EQ(stereo.channels, 2);
  EXPECT_EQ(stereo.frames(), 3u);
  EXPECT_EQ(stereo.samples, (std::vector<std::int16_t>{0, 1, -1, 32767, -32768, 1234}));
  const audio::Pcm16 mono = audio::read_audio_file(dir.write("x.pcm", bytes));  // default 16 kHz mono
  EXPECT_EQ(mono.sample_rate, 16000u);
  EXPECT_EQ(mono.frames(), 6u);
  const auto odd = dir.write("odd.raw", bytes.substr(0, 7));
  try {
    audio::read_raw(odd, {16000, 1});
    ADD_FAILURE() << "half a sample was accepted";
  } catch (const audio::AudioError& e) {
    EXPECT_TRUE(contains(e.what(), "odd.raw")) << e.what();
    EXPECT_TRUE(contains(e.what(), "truncated data")) << e.what();
  }
  EXPECT_THROW(audio::read_raw(file, {16000, 0}), audio::AudioError);
}

// --- resampling and downmix ------------------------------------------------------------------

audio::Pcm16 sine(double hz, double amplitude, std::uint32_t rate, double seconds, std::uint16_t channels = 1) {
  audio::Pcm16 p;
  p.sample_rate = rate;
  p.channels = channels;
  const auto frames = static_cast<std::size_t>(seconds * rate);
  for (std::size_t i = 0; i < frames; ++i)
    for (std::size_t c = 0; c < channels; ++c)
      p.samples.push_back(static_cast<std::int16_t>(
          std::lround(amplitude * std::sin(2 * std::numbers::pi * hz * static_cast<double>(i) / rate))));
  return p;
}

// Amplitude of the component at hz in channel c (a single DFT bin over the middle of the
// signal, away from the edges where the filter sees silence), and the RMS there.
double amplitude_at(const audio::Pcm16& p, double hz, std::size_t c = 0) {
  const std::size_t n = p.frames();
  const std::size_t from = n / 4, to = 3 * n / 4;
  double re = 0, im = 0;
  for (std::size_t i = from; i < to; ++i) {
    const double x = p.samples[i * p.channels + c];
    const double phase = 2 * std::numbers::pi * hz * static_cast<double>(i) / p.sample_rate;
    re += x * std::cos(phase);
    im += x * std::sin(phase);
  }
  return 2 * std::hypot(re, im) / static_cast<double>(to - from);
}
double rms(const audio::Pcm16& p, std::size_t c = 0) {
  const std::size_t n = p.frames();
  double sum = 0;
  for (std::size_t i = n / 4; i < 3 * n / 4; ++i) sum += std::pow(p.samples[i * p.channels + c], 2);
  return std::sqrt(sum / static_cast<double>(3 * n / 4 - n / 4));
}
// Frequency from upward zero crossings over the middle half.
double crossing_frequency(const audio::Pcm16& p) {
  const std::size_t n = p.frames();
  std::size_t first = 0, last = 0, count = 0;
  for (std::size_t i = n / 4; i + 1 < 3 * n / 4; ++i)
    if (p.samples[i] < 0 && p.samples[i + 1] >= 0) {
      if (count == 0) first = i;
      last = i;
      ++count;
    }
  return count < 2 ? 0 : static_cast<double>(count - 1) * p.sample_rate / static_cast<double>(last - first);
}

TEST(Resample, KeepsFrequencyAndAmplitudeOfA1kHzSine) {
  const audio::Pcm16 in = sine(1000, 10000, 48000, 1.0);
  const audio::Pcm16 out = audio::resample(in, 16000);
  EXPECT_EQ(out.sample_rate, 16000u);
  EXPECT_NEAR(static_cast<double>(out.frames()), 16000, 1);
  EXPECT_NEAR(crossing_frequency(out), 1000, 2);
  EXPECT_NEAR(amplitude_at(out, 1000), 10000, 300);  // within 3 %
  EXPECT_NEAR(rms(out), 10000 / std::sqrt(2.0), 300);  // and nothing else in it
}

TEST(Resample, AttenuatesContentAboveTheNewNyquist) {
  // 11 kHz is above 8 kHz: nearest-neighbour or linear interpolation would fold it to 5 kHz.
  const audio::Pcm16 out = audio::resample(sine(11000, 10000, 48000, 1.0), 16000);
  EXPECT_LT(amplitude_at(out, 5000), 10);  // alias below -60 dB
  EXPECT_LT(rms(out), 10);
  // Just inside the passband survives.
  EXPECT_NEAR(amplitude_at(audio::resample(sine(6000, 10000, 48000, 1.0), 16000), 6000), 10000, 300);
}

TEST(Resample, OtherRatiosUpAndDownKeepTheTone) {
  for (const auto& [from, to] : std::vector<std::pair<std::uint32_t, std::uint32_t>>{
           {44100, 16000}, {8000, 16000}, {16000, 48000}, {22050, 16000}, {16000, 44101}}) {
    const audio::Pcm16 out = audio::resample(sine(440, 8000, from, 0.5, 2), to);
    EXPECT_EQ(out.channels, 2);
    EXPECT_NEAR(static_cast<double>(out.frames()), 0.5 * to, 1) << from << " -> " << to;
    EXPECT_NEAR(amplitude_at(out, 440, 0), 8000, 240) << from << " -> " << to;
    EXPECT_NEAR(amplitude_at(out, 440, 1), 8000, 240) << from << " -> " << to;
  }
  const audio::Pcm16 same = sine(440, 8000, 16000, 0.1);
  EXPECT_EQ(audio::resample(same, 16000).samples, same.samples);
}

TEST(Downmix, AveragesTheChannels) {
  audio::Pcm16 stereo;
  stereo.sample_rate = 16000;
  stereo.channels = 2;
  stereo.samples = {100, 300, -32768, -32768, 32767, 32767, 1000, -1000};
  const audio::Pcm16 mono = audio::downmix_to_mono(stereo);
  EXPECT_EQ(mono.channels, 1);
  EXPECT_EQ(mono.sample_rate, 16000u);
  EXPECT_EQ(mono.samples, (std::vector<std::int16_t>{200, -32768, 32767, 0}));
  EXPECT_EQ(audio::downmix_to_mono(mono).samples, mono.samples);
}

// --- the audio.file plugin -------------------------------------------------------------------

class AudioFilePlugin : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      registry_.add_library(fs::path(BECKON_BUILD_PLUGIN_DIR) / "libbeckon_audio_file.so");
    } catch (const std::exception& e) {
      FAIL() << "cannot load audio.file: " << e.what();
    }
  }

  std::unique_ptr<host::Runtime> make(const std::string& params_yaml, const std::string& topic,
                                      const std::string& clock = "replay") {
    const auto file = dir_.write("d.yaml", "beckon: 1\ndomain: " + std::to_string(BECKON_TEST_DOMAIN) +
                                               "\nclock: " + clock + "\nlinger: 0\ninstances:\n"
                                               "  - name: mic_" + std::to_string(getpid()) + "\n"
                                               "    plugin: audio.file\n"
                                               "    params: " + params_yaml + "\n"
                                               "    remap: {audio: " + topic + "}\n");
    host::Runtime::Options o;
    o.log_level = BECKON_LOG_ERROR;
    o.publish_health = false;
    return std::make_unique<host::Runtime>(host::load_deployment(file, registry_), o);
  }

  host::Registry registry_;
  TempDir dir_;
};

struct Heard {
  std::uint32_t rate;
  std::uint16_t channels;
  std::size_t samples;
  std::uint64_t sequence;
  bool end;
  std::string utterance;
  std::int64_t stamp;
};

std::vector<Heard> take_all(TestReader<beckon_msg_AudioChunk>& reader) {
  std::vector<Heard> heard;
  reader.take([&](const beckon_msg_AudioChunk& c) {
    heard.push_back({c.sample_rate, c.channels, c.samples._length, c.sequence, c.end_of_stream,
                     std::string(str(c.utterance_id)), stamp_ns(c.header)});
  });
  return heard;
}

TEST_F(AudioFilePlugin, StereoAt48kHzIsResampledAndChunkedUnderReplay) {
  const WavSpec stereo{1, 2, 48000, 16};
  const auto wav = dir_.write("speech/one.wav", wav_bytes(stereo, encode(stereo, 48000)));  // 1 s
  const auto short_wav = dir_.write("speech/two.wav", wav_bytes(stereo, encode(stereo, 4800)));  // 0.1 s
  dir_.write("speech/broken.wav", "not audio");
  const std::string topic = unique_topic("audio_replay");
  auto rt = make("{input: speech, chunk_ms: 20, gap: 0.5}", topic);
  const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  TestReader<beckon_msg_AudioChunk> reader(rt->participant(), topic, q.get());
  ASSERT_TRUE(reader.ok());
  ASSERT_TRUE(rt->start());  // the broken file is logged and skipped, not fatal
  rt->spin(3.0);  // virtual seconds: 1 s + gap + 0.1 s + gap fit
  std::vector<Heard> heard;
  ASSERT_TRUE(wait_until([&] {
    for (const Heard& h : take_all(reader)) heard.push_back(h);
    return heard.size() >= 55;
  })) << heard.size() << " chunks";
  // one.wav: 16000 frames at 16 kHz = 50 chunks of 320 frames; two.wav: 1600 frames = 5 chunks.
  ASSERT_EQ(heard.size(), 55u);
  for (std::size_t i = 0; i < heard.size(); ++i) {
    EXPECT_EQ(heard[i].rate, 16000u);
    EXPECT_EQ(heard[i].channels, 2);
    EXPECT_EQ(heard[i].samples, 2u * 320) << "chunk " << i;
    EXPECT_EQ(heard[i].sequence, i);
    EXPECT_EQ(heard[i].end, i == 49 || i == 54) << "chunk " << i;
    EXPECT_EQ(heard[i].utterance, (i < 50 ? wav : short_wav).string());
  }
  // Paced at 20 ms per chunk on the replay clock, the gap between files.
  EXPECT_EQ(heard[1].stamp - heard[0].stamp, 20'000'000);
  EXPECT_EQ(heard[50].stamp - heard[49].stamp, 20'000'000 + 500'000'000);
  rt->stop();
}

TEST_F(AudioFilePlugin, LabelsFileGivesRelativeIdsAndMonoDownmix) {
  const WavSpec stereo{1, 2, 16000, 16};
  dir_.write("corpus/a/x.wav", wav_bytes(stereo, encode(stereo, 1000)));
  dir_.write("corpus/labels.tsv", "# path\twords\na/x.wav\tgo forward\n\n");
  const std::string topic = unique_topic("audio_labels");
  auto rt = make("{input: corpus/labels.tsv, mono: true, rate: 0, realtime: false}", topic);
  const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  TestReader<beckon_msg_AudioChunk> reader(rt->participant(), topic, q.get());
  ASSERT_TRUE(rt->start());
  rt->spin(2.0);
  std::vector<Heard> heard;
  ASSERT_TRUE(wait_until([&] {
    for (const Heard& h : take_all(reader)) heard.push_back(h);
    return heard.size() >= 4;
  }));
  ASSERT_EQ(heard.size(), 4u);  // 1000 frames in chunks of 320: 320, 320, 320, 40
  EXPECT_EQ(heard.back().samples, 40u);
  EXPECT_TRUE(heard.back().end);
  EXPECT_EQ(heard.back().utterance, "a/x.wav");
  EXPECT_EQ(heard.front().channels, 1);
  EXPECT_EQ(heard.front().rate, 16000u);
  rt->stop();
}

TEST_F(AudioFilePlugin, RawFilesUseTheDeclaredFormatAndLoopRepeats) {
  Bytes raw;
  for (int i = 0; i < 800 * 2; ++i) put16(raw, static_cast<std::uint16_t>(i));  // 0.1 s of 8 kHz stereo
  const auto file = dir_.write("x.raw", raw);
  const std::string topic = unique_topic("audio_raw");
  auto rt = make("{files: [" + file.string() + "], raw_rate: 8000, raw_channels: 2, rate: 0, loop: true, gap: 0.1}",
                 topic);
  const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  TestReader<beckon_msg_AudioChunk> reader(rt->participant(), topic, q.get());
  ASSERT_TRUE(rt->start());
  rt->spin(1.0);  // each pass: 5 chunks of 20 ms, then 0.1 s of gap
  std::vector<Heard> heard;
  ASSERT_TRUE(wait_until([&] {
    for (const Heard& h : take_all(reader)) heard.push_back(h);
    return heard.size() >= 25;
  }));
  std::size_t ends = 0;
  for (const Heard& h : heard) {
    EXPECT_EQ(h.rate, 8000u);
    EXPECT_EQ(h.channels, 2);
    EXPECT_EQ(h.samples, 2u * 160);
    EXPECT_EQ(h.utterance, file.string());
    ends += h.end ? 1 : 0;
  }
  EXPECT_GE(ends, 5u);  // looped, and each pass ends its stream
  rt->stop();
}

TEST_F(AudioFilePlugin, RealtimeChunksArePacedAtTheirDuration) {
  const WavSpec mono{1, 1, 16000, 16};
  dir_.write("short.wav", wav_bytes(mono, encode(mono, 3200)));  // 0.2 s: 10 chunks
  const std::string topic = unique_topic("audio_realtime");
  auto rt = make("{input: short.wav}", topic, "realtime");
  const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  TestReader<beckon_msg_AudioChunk> reader(rt->participant(), topic, q.get());
  const auto started = std::chrono::steady_clock::now();
  ASSERT_TRUE(rt->start());
  std::vector<Heard> heard;
  ASSERT_TRUE(wait_until([&] {
    for (const Heard& h : take_all(reader)) heard.push_back(h);
    return heard.size() >= 10;
  }));
  const auto elapsed = std::chrono::steady_clock::now() - started;
  ASSERT_EQ(heard.size(), 10u);
  EXPECT_TRUE(heard.back().end);
  // Nine chunk periods from the first chunk to the last: 180 ms, not a burst. As ratios to that
  // duration: never faster; the upper bound is generous for a loaded machine.
  const double spread_ms = static_cast<double>(heard.back().stamp - heard.front().stamp) / 1e6;
  EXPECT_GE(spread_ms / 180.0, 0.94) << spread_ms << " ms";
  EXPECT_LE(spread_ms / 180.0, 5.5) << spread_ms << " ms";
  const std::chrono::duration<double, std::milli> elapsed_ms = elapsed;
  EXPECT_GE(elapsed_ms.count() / 180.0, 0.94) << elapsed_ms.count() << " ms";
  rt->stop();
}

TEST_F(AudioFilePlugin, EveryFileBadFailsConfigureNamingThem) {
  dir_.write("bad1.wav", "junk");
  dir_.write("bad2.wav", "more junk");
  auto rt = make("{files: [" + (dir_.path() / "bad1.wav").string() + ", " + (dir_.path() / "bad2.wav").string() + "]}",
                 unique_topic("audio_bad"));
  EXPECT_FALSE(rt->start());
  const auto s = rt->status().front();
  EXPECT_TRUE(contains(s.error, "bad1.wav") && contains(s.error, "bad2.wav")) << s.error;
  rt->stop();
}

// --- the shared corpus -----------------------------------------------------------------------

TEST(SharedCorpus, EveryRobotwordsFileReads) {
  const fs::path corpus = fs::path(BECKON_SHARED_DATA_DIR) / "speech" / "robotwords";
  const fs::path labels = corpus / "labels.tsv";
  if (!fs::exists(labels)) GTEST_SKIP() << "shared corpus not found at " << corpus.string() << " (optional)";
  std::ifstream in(labels);
  std::string line;
  int files = 0;
  std::set<std::uint32_t> rates;
  while (std::getline(in, line)) {
    if (line.empty() || line.front() == '#') continue;
    const fs::path file = corpus / line.substr(0, line.find('\t'));
    try {
      const audio::Pcm16 pcm = audio::read_audio_file(file);
      EXPECT_GT(pcm.frames(), 0u) << file;
      rates.insert(pcm.sample_rate);
      if (pcm.sample_rate != 16000) {
        EXPECT_EQ(audio::resample(pcm, 16000).sample_rate, 16000u);
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
    }
    ++files;
  }
  EXPECT_GT(files, 0);
  std::string seen;
  for (const auto r : rates) seen += std::to_string(r) + " ";
  RecordProperty("sample_rates", seen);
}

}  // namespace
}  // namespace beckon::test
