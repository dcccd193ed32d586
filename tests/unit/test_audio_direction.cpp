// audio.direction: SRP-PHAT direction of arrival.
//
// DSP (doa.hpp, no DDS): speech is placed at a known azimuth by delaying it per microphone with
// exact fractional far-field delays, t_i = -(x_i cos θ + y_i sin θ) / c (a Kaiser-windowed sinc,
// independent of the plugin's FFT), independent white noise is added per channel at several
// SNRs, and the angular error of every analysed window is printed as a table and bounded. The
// speech is espeak-ng's (always, so CI has a speech case) and the shared corpora's real
// recordings (robotwords, Speech Commands) when they are present.
//
// Plugin: audio.file plays a 4-channel WAV written here into audio.direction through the real
// bus under the replay clock; bad input (mono, a wrong channel count, a rate change mid-stream,
// a bad geometry) gives no direction, no crash and one clear error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <vector>

#include "beckon/audio/audio.hpp"
#include "beckon/host/runtime.hpp"
#include "doa.hpp"
#include "plugin_test.hpp"

#ifndef BECKON_SHARED_DATA_DIR
#error "BECKON_SHARED_DATA_DIR must be defined"
#endif
#ifndef BECKON_BUILD_PLUGIN_DIR
#error "BECKON_BUILD_PLUGIN_DIR must be defined"
#endif

namespace beckon::test {
namespace {

namespace audio = beckon::audio;
using doa::Point;

constexpr double kPi = geometry::kPi;
constexpr double kSpeedOfSound = 343.0;
constexpr std::uint32_t kRate = 16000;
constexpr double kNoNoise = std::numeric_limits<double>::infinity();

double rad(double deg) { return deg * kPi / 180; }
double deg(double r) { return r * 180 / kPi; }
bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The plugin's default: Kinect v1, channels 0..3 along y (left positive).
std::vector<Point> kinect() { return {{0, -0.113}, {0, 0.036}, {0, 0.076}, {0, 0.113}}; }

// The plugin's defaults at 16 kHz: 64 ms windows, 300..4000 Hz, 1 degree, PHAT exponent 0.7.
doa::Settings settings(std::vector<Point> mics = kinect()) {
  doa::Settings s;
  s.mics = std::move(mics);
  s.sample_rate = kRate;
  s.window_frames = 1024;
  return s;
}

// --- signals ---------------------------------------------------------------------------------

// Mono speech at 16 kHz as doubles, peak at -6 dBFS, so every recording is mixed alike.
std::vector<double> normalised_speech(audio::Pcm16 pcm) {
  pcm = audio::downmix_to_mono(pcm);
  if (pcm.sample_rate != kRate) pcm = audio::resample(pcm, kRate);
  std::vector<double> x(pcm.samples.begin(), pcm.samples.end());
  double peak = 0;
  for (const double v : x) peak = std::max(peak, std::fabs(v));
  if (peak > 0)
    for (double& v : x) v *= 0.5 * 32767 / peak;
  return x;
}

double bessel_i0(double x) {
  double sum = 1, term = 1;
  for (int k = 1; k < 50; ++k) {
    term *= (x / (2 * k)) * (x / (2 * k));
    sum += term;
  }
  return sum;
}

// x delayed by d samples, fractional and of either sign: y[n] = x(n - d) by a Kaiser-windowed
// sinc (beta 9, 65 taps: flat to well above 4 kHz, stopband about -90 dB).
std::vector<double> delayed(const std::vector<double>& x, double d) {
  constexpr int kHalf = 32;
  constexpr double kBeta = 9.0;
  const long centre = std::lround(d);
  std::vector<double> h(2 * kHalf + 1);
  for (int t = -kHalf; t <= kHalf; ++t) {
    const double u = static_cast<double>(centre + t) - d;  // tap's distance from the exact delay
    const double r = u / (kHalf + 1);
    const double window = bessel_i0(kBeta * std::sqrt(std::max(0.0, 1 - r * r))) / bessel_i0(kBeta);
    h[t + kHalf] = (u == 0 ? 1.0 : std::sin(kPi * u) / (kPi * u)) * window;
  }
  const auto n = static_cast<long>(x.size());
  std::vector<double> y(x.size(), 0.0);
  for (long i = 0; i < n; ++i) {
    double sum = 0;
    for (int t = -kHalf; t <= kHalf; ++t) {
      const long j = i - (centre + t);
      if (j >= 0 && j < n) sum += x[j] * h[t + kHalf];
    }
    y[i] = sum;
  }
  return y;
}

// The speech as each microphone hears a far-field source at the azimuth.
std::vector<std::vector<double>> at_array(const std::vector<double>& speech,
                                          const std::vector<Point>& mics, double azimuth) {
  std::vector<std::vector<double>> channels;
  for (const Point& m : mics) {
    const double delay_s = -(m.x * std::cos(azimuth) + m.y * std::sin(azimuth)) / kSpeedOfSound;
    channels.push_back(delayed(speech, delay_s * kRate));
  }
  return channels;
}

// Mean power over the 32 ms frames within 20 dB of the loudest: the speech, not its pauses.
double active_power(const std::vector<double>& x) {
  constexpr std::size_t kFrame = 512;
  std::vector<double> powers;
  for (std::size_t i = 0; i + kFrame <= x.size(); i += kFrame) {
    double p = 0;
    for (std::size_t k = i; k < i + kFrame; ++k) p += x[k] * x[k];
    powers.push_back(p / kFrame);
  }
  if (powers.empty()) return 0;
  const double loudest = *std::max_element(powers.begin(), powers.end());
  double sum = 0;
  std::size_t count = 0;
  for (const double p : powers)
    if (p >= loudest / 100) {
      sum += p;
      ++count;
    }
  return sum / static_cast<double>(count);
}

// Interleaved PCM16 of the channels plus independent white Gaussian noise per channel, snr_db
// below the active speech power of channel 0.
std::vector<std::int16_t> mix(const std::vector<std::vector<double>>& channels, double snr_db,
                              unsigned seed) {
  const double sigma =
      std::isinf(snr_db) ? 0 : std::sqrt(active_power(channels[0]) / std::pow(10, snr_db / 10));
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 1);
  std::vector<std::int16_t> out;
  out.reserve(channels.size() * channels[0].size());
  for (std::size_t i = 0; i < channels[0].size(); ++i)
    for (const auto& c : channels) {
      const double v = c[i] + (sigma > 0 ? sigma * noise(rng) : 0);
      out.push_back(static_cast<std::int16_t>(std::clamp(std::lround(v), -32768L, 32767L)));
    }
  return out;
}

std::vector<std::int16_t> mix_all(const std::vector<std::vector<double>>& channels) {
  return mix(channels, kNoNoise, 0);
}

// espeak-ng, the program, into a WAV that beckon::audio reads; nullopt when it is not there.
std::optional<audio::Pcm16> espeak(const std::string& text, const std::string& voice,
                                   const fs::path& dir) {
  static const bool available = std::system("espeak-ng --version > /dev/null 2>&1") == 0;
  if (!available) return std::nullopt;
  static int counter = 0;
  const fs::path wav = dir / ("espeak" + std::to_string(counter++) + ".wav");
  // text and voice are constants of this file, without quotes.
  const std::string command =
      "espeak-ng -v " + voice + " -s 150 -w '" + wav.string() + "' \"" + text + "\"";
  if (std::system(command.c_str()) != 0) return std::nullopt;
  return audio::read_audio_file(wav);
}

// Little-endian PCM16 RIFF/WAVE.
std::string wav_bytes(const std::vector<std::int16_t>& samples, std::uint16_t channels,
                      std::uint32_t rate) {
  std::string b;
  const auto put16 = [&](std::uint32_t v) {
    b += static_cast<char>(v & 0xff);
    b += static_cast<char>((v >> 8) & 0xff);
  };
  const auto put32 = [&](std::uint32_t v) {
    put16(v & 0xffff);
    put16(v >> 16);
  };
  const auto data_bytes = static_cast<std::uint32_t>(samples.size() * 2);
  b += "RIFF";
  put32(36 + data_bytes);
  b += "WAVEfmt ";
  put32(16);
  put16(1);
  put16(channels);
  put32(rate);
  put32(rate * channels * 2);
  put16(channels * 2);
  put16(16);
  b += "data";
  put32(data_bytes);
  for (const std::int16_t s : samples) put16(static_cast<std::uint16_t>(s));
  return b;
}

// --- scoring ---------------------------------------------------------------------------------

double angle_error_deg(double estimate, double truth) {
  return std::fabs(deg(std::remainder(estimate - truth, 2 * kPi)));
}

// Errors of every window that holds speech (clean level within 20 dB of the loudest clean
// window), in degrees; windows under the plugin's default gate (-50 dBFS) are not analysed.
struct Scored {
  std::vector<double> errors;
  std::vector<double> confidences;
};

Scored score(doa::Estimator& estimator, const std::vector<std::int16_t>& noisy,
             const std::vector<std::int16_t>& clean, double truth) {
  const std::size_t channels = estimator.channels();
  const std::size_t window = estimator.settings().window_frames;
  doa::Framer noisy_frames(channels, window, window / 2);
  doa::Framer clean_frames(channels, window, window / 2);
  noisy_frames.push(noisy);
  clean_frames.push(clean);
  std::vector<std::pair<doa::Framer::Window, double>> windows;
  double loudest = -std::numeric_limits<double>::infinity();
  while (auto w = noisy_frames.next()) {
    const double clean_level = doa::level_dbfs(clean_frames.next()->samples, channels);
    loudest = std::max(loudest, clean_level);
    windows.emplace_back(std::move(*w), clean_level);
  }
  Scored s;
  for (const auto& [w, clean_level] : windows) {
    if (clean_level < loudest - 20 || doa::level_dbfs(w.samples, channels) < -50) continue;
    const doa::Estimate e = estimator.estimate(w.samples);
    s.errors.push_back(angle_error_deg(e.azimuth, truth));
    s.confidences.push_back(e.confidence);
  }
  return s;
}

struct Stats {
  std::size_t count = 0;
  double mean = 0;
  double p90 = 0;
  double max = 0;
};

Stats stats(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.count = v.size();
  for (const double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  s.p90 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.9 * static_cast<double>(v.size())))];
  s.max = v.back();
  return s;
}

const std::vector<double> kSnrs = {20, 10, 5, 0};

std::vector<double> test_azimuths() {
  std::vector<double> a;
  for (int d = -60; d <= 60; d += 10) a.push_back(rad(d));
  return a;
}

// Every recording at every test azimuth and SNR on the Kinect array; per SNR the window errors
// (degrees), printed as a table, also for the windows a consumer keeps at confidence >= 0.3.
struct SpeechResult {
  Stats all;        // every speech window
  Stats confident;  // those with confidence >= 0.3
  double confident_share = 0;
};

std::map<double, SpeechResult> run_speech(const std::string& label,
                                          const std::vector<std::vector<double>>& recordings) {
  constexpr double kConfident = 0.3;
  doa::Estimator estimator(settings());
  std::map<double, std::vector<double>> errors;
  std::map<double, std::vector<double>> confident_errors;
  std::map<double, double> confidence_sum;
  unsigned seed = 1;
  for (const auto& speech : recordings)
    for (const double azimuth : test_azimuths()) {
      const auto channels = at_array(speech, kinect(), azimuth);
      const std::vector<std::int16_t> clean = mix_all(channels);
      for (const double snr : kSnrs) {
        const Scored s = score(estimator, mix(channels, snr, seed++), clean, azimuth);
        for (std::size_t i = 0; i < s.errors.size(); ++i) {
          errors[snr].push_back(s.errors[i]);
          confidence_sum[snr] += s.confidences[i];
          if (s.confidences[i] >= kConfident) confident_errors[snr].push_back(s.errors[i]);
        }
      }
    }
  std::printf(
      "\naudio.direction SRP-PHAT, %s: %zu recording(s) x %zu azimuths (-60..+60 deg, step 10),\n"
      "Kinect v1 array, 16 kHz, 64 ms windows, hop 32 ms, 300-4000 Hz, PHAT exponent 0.7;\n"
      "angular error in degrees of every window holding speech (within 20 dB of the loudest)\n",
      label.c_str(), recordings.size(), test_azimuths().size());
  std::printf(
      "  SNR dB | windows |  mean |   p90 |    max | mean conf | conf>=0.3: share  mean   p90    "
      "max\n");
  std::map<double, SpeechResult> out;
  for (const double snr : kSnrs) {
    const Stats s = stats(errors[snr]);
    const Stats c = stats(confident_errors[snr]);
    std::printf(
        "  %6.0f | %7zu | %5.2f | %5.2f | %6.2f | %9.2f |            %4.0f%% %5.2f %5.2f %6.2f\n",
        snr, s.count, s.mean, s.p90, s.max,
        confidence_sum[snr] / static_cast<double>(std::max<std::size_t>(1, s.count)),
        100.0 * static_cast<double>(c.count) /
            static_cast<double>(std::max<std::size_t>(1, s.count)),
        c.mean, c.p90, c.max);
    out[snr] = {
        s, c,
        static_cast<double>(c.count) / static_cast<double>(std::max<std::size_t>(1, s.count))};
  }
  std::fflush(stdout);
  return out;
}

// The first recording of each of the first `words` words of a corpus's labels.tsv.
std::vector<std::vector<double>> corpus_recordings(const fs::path& corpus, std::size_t words) {
  std::ifstream in(corpus / "labels.tsv");
  std::vector<std::vector<double>> out;
  std::set<std::string> seen;
  std::string line;
  while (out.size() < words && std::getline(in, line)) {
    if (line.empty() || line.front() == '#') continue;
    const std::size_t tab = line.find('\t');
    const std::string word = tab == std::string::npos ? "" : line.substr(tab + 1);
    if (!seen.insert(word).second) continue;
    out.push_back(normalised_speech(audio::read_audio_file(corpus / line.substr(0, tab))));
  }
  return out;
}

// --- FFT, level, framing ---------------------------------------------------------------------

TEST(Fft, MatchesADirectDftAndInvertsForEverySize) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t n = 2; n <= 1024; n *= 2) {
    std::vector<doa::Complex> x(n);
    for (auto& v : x) v = {u(rng), u(rng)};
    std::vector<doa::Complex> y = x;
    const doa::Fft fft(n);
    fft.forward(y);
    double worst = 0;
    for (std::size_t k = 0; k < n; ++k) {
      doa::Complex direct{};
      for (std::size_t i = 0; i < n; ++i)
        direct += x[i] * std::polar(1.0, -2 * kPi * static_cast<double>(k * i % n) /
                                             static_cast<double>(n));
      worst = std::max(worst, std::abs(direct - y[k]));
    }
    EXPECT_LT(worst, 1e-9 * static_cast<double>(n)) << n << " points";
    fft.inverse(y);
    for (std::size_t i = 0; i < n; ++i)
      EXPECT_LT(std::abs(y[i] - x[i]), 1e-12) << n << " points, sample " << i;
  }
  EXPECT_THROW(doa::Fft(0), std::invalid_argument);
  EXPECT_THROW(doa::Fft(12), std::invalid_argument);
  EXPECT_EQ(doa::next_power_of_two(1000), 1024u);
  EXPECT_EQ(doa::next_power_of_two(1024), 1024u);
}

TEST(Level, IsDbReFullScaleWithoutDc) {
  std::vector<std::int16_t> square;
  for (int i = 0; i < 1000; ++i) square.push_back(i % 2 ? 32767 : -32767);
  EXPECT_NEAR(doa::level_dbfs(square, 1), 0.0, 0.01);
  std::vector<std::int16_t> sine;  // two channels: a -3 dB sine and a -23 dB one, plus a DC offset
  for (int i = 0; i < 16000; ++i) {
    const double s = std::sin(2 * kPi * 440 * i / 16000.0);
    sine.push_back(static_cast<std::int16_t>(std::lround(32767 * s)));
    sine.push_back(static_cast<std::int16_t>(std::lround(3277 * s + 5000)));
  }
  // Mean power of 0.5 and 0.005: 10 log10(0.2525) = -5.98 dB.
  EXPECT_NEAR(doa::level_dbfs(sine, 2), -5.98, 0.02);
  EXPECT_EQ(doa::level_dbfs(std::vector<std::int16_t>(100, 1234), 1),
            -std::numeric_limits<double>::infinity());
  EXPECT_EQ(doa::level_dbfs({}, 4), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(doa::level_dbfs(square, 0), -std::numeric_limits<double>::infinity());
}

TEST(Framer, CutsChunksOfAnySizeIntoOverlappingWindows) {
  doa::Framer framer(2, 8, 3);
  std::vector<std::int16_t> stream;
  for (int f = 0; f < 40; ++f) {
    stream.push_back(static_cast<std::int16_t>(f));
    stream.push_back(static_cast<std::int16_t>(1000 + f));
  }
  std::vector<doa::Framer::Window> windows;
  std::size_t at = 0;
  for (const std::size_t frames : {1, 5, 2, 13, 7, 12}) {
    framer.push(std::span(stream).subspan(at * 2, frames * 2));
    at += frames;
    while (auto w = framer.next()) windows.push_back(std::move(*w));
  }
  ASSERT_EQ(at, 40u);
  ASSERT_EQ(windows.size(), 11u);  // starts 0, 3, ..., 30: 30 + 8 <= 40
  for (std::size_t i = 0; i < windows.size(); ++i) {
    EXPECT_EQ(windows[i].first_frame, 3 * i);
    ASSERT_EQ(windows[i].samples.size(), 16u);
    EXPECT_EQ(windows[i].samples[0], static_cast<std::int16_t>(3 * i));
    EXPECT_EQ(windows[i].samples[15], static_cast<std::int16_t>(1000 + 3 * i + 7));
  }
  framer.reset();  // nothing buffered crosses it
  framer.push(std::span(stream).subspan(0, 10 * 2));
  auto w = framer.next();
  ASSERT_TRUE(w);
  EXPECT_EQ(w->first_frame, 40u);
  EXPECT_EQ(w->samples[0], 0);
  // A hop longer than the window skips the frames between.
  doa::Framer sparse(1, 2, 5);
  sparse.push(std::span(stream).subspan(0, 12));
  std::vector<std::uint64_t> starts;
  while (auto s = sparse.next()) starts.push_back(s->first_frame);
  EXPECT_EQ(starts, (std::vector<std::uint64_t>{0, 5, 10}));
}

// --- geometry and accuracy -------------------------------------------------------------------

TEST(Doa, BadSettingsAreRefusedWithTheReason) {
  const auto refused = [](doa::Settings s) -> std::string {
    try {
      doa::Estimator e(std::move(s));
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(accepted)";
  };
  EXPECT_TRUE(contains(refused(settings({{0, 0.1}})), "at least 2 microphones"));
  EXPECT_TRUE(contains(refused(settings({{0, 0.1}, {0, 0.1}})), "same position"));
  doa::Settings band = settings();
  band.min_frequency = 9000;
  band.max_frequency = 12000;
  EXPECT_TRUE(contains(refused(band), "no FFT bin")) << refused(band);
  doa::Settings speed = settings();
  speed.speed_of_sound = 0;
  EXPECT_TRUE(contains(refused(speed), "speed of sound"));
  doa::Estimator ok(settings());
  EXPECT_THROW(ok.estimate(std::vector<std::int16_t>(1024 * 3)),
               std::invalid_argument);      // 3 channels, not 4
  EXPECT_NEAR(ok.band_low(), 312.5, 1e-9);  // 300 Hz up to the next bin of a 1024-point FFT
  EXPECT_NEAR(ok.band_high(), 4000.0, 1e-9);
  doa::Settings high = settings();
  high.max_frequency = 20000;  // above Nyquist: cut to the bin below it
  EXPECT_NEAR(doa::Estimator(high).band_high(), 8000.0 - 15.625, 1e-9);
}

TEST(Doa, CoverageFollowsTheGeometry) {
  const doa::Estimator linear(settings());
  EXPECT_FALSE(linear.full_circle());
  EXPECT_NEAR(deg(linear.min_azimuth()), -90, 1e-9);
  EXPECT_NEAR(deg(linear.max_azimuth()), 90, 1e-9);
  EXPECT_EQ(linear.grid().size(), 181u);
  const doa::Estimator along_x(settings({{-0.05, 0}, {0.05, 0}}));  // endfire ahead: the left half
  EXPECT_NEAR(deg(along_x.min_azimuth()), 0, 1e-9);
  EXPECT_NEAR(deg(along_x.max_azimuth()), 180, 1e-9);
  const doa::Estimator square(
      settings({{0.05, 0.05}, {-0.05, 0.05}, {-0.05, -0.05}, {0.05, -0.05}}));
  EXPECT_TRUE(square.full_circle());
  EXPECT_EQ(square.grid().size(), 360u);
}

// Broadband noise as the source, no added noise: the estimator's own error, across the range.
// What is left is the finite window (the edges of a window hold slightly different sound at
// each microphone), growing towards endfire where sin θ flattens.
TEST(Doa, WhiteNoiseSourceIsFoundWithinATenthOfADegree) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 3000);
  std::vector<double> source(16000);
  for (double& v : source) v = n(rng);
  doa::Estimator estimator(settings());
  double worst_inner = 0;  // |θ| <= 60
  double worst_outer = 0;  // 60 < |θ| <= 80
  for (int d = -80; d <= 80; d += 5) {
    const auto pcm = mix_all(at_array(source, kinect(), rad(d)));
    doa::Framer frames(4, 1024, 512);
    frames.push(pcm);
    int analysed = 0;
    while (auto w = frames.next()) {
      if (w->first_frame < 1024 || w->first_frame > 12000) continue;  // away from the edges
      const doa::Estimate e = estimator.estimate(w->samples);
      double& worst = std::abs(d) <= 60 ? worst_inner : worst_outer;
      worst = std::max(worst, angle_error_deg(e.azimuth, rad(d)));
      EXPECT_GT(e.confidence, 0.5) << d << " deg";
      ++analysed;
    }
    EXPECT_GT(analysed, 10);
  }
  std::printf(
      "white-noise source, no noise added: worst error %.3f deg within +-60, %.3f deg to +-80\n",
      worst_inner, worst_outer);
  EXPECT_LT(worst_inner, 0.1);
  EXPECT_LT(worst_outer, 0.3);
}

TEST(Doa, LinearArrayFoldsTheBackOntoTheFront) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 3000);
  std::vector<double> source(4096);
  for (double& v : source) v = n(rng);
  doa::Estimator estimator(settings());
  const auto pcm = mix_all(at_array(source, kinect(), rad(150)));  // behind, to the left
  const std::span<const std::int16_t> window(pcm.data() + 1024 * 4, 1024 * 4);
  EXPECT_NEAR(deg(estimator.estimate(window).azimuth), 30, 0.2);  // its mirror in front
}

TEST(Doa, PlanarArrayTellsFrontFromBack) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 3000);
  std::vector<double> source(4096);
  for (double& v : source) v = n(rng);
  const std::vector<Point> square = {{0.05, 0.05}, {-0.05, 0.05}, {-0.05, -0.05}, {0.05, -0.05}};
  doa::Estimator estimator(settings(square));
  for (const double d : {0.0, 45.0, 135.0, 180.0, -120.0, -30.0}) {
    const auto pcm = mix_all(at_array(source, square, rad(d)));
    const std::span<const std::int16_t> window(pcm.data() + 1024 * 4, 1024 * 4);
    EXPECT_LT(angle_error_deg(estimator.estimate(window).azimuth, rad(d)), 0.5) << d << " deg";
  }
}

TEST(Doa, ConfidenceSeparatesASpeakerFromNoise) {
  TempDir dir;
  const auto speech = espeak("Robot, turn left and go forward two meters.", "en-us", dir.path());
  if (!speech) GTEST_SKIP() << "espeak-ng is not installed";
  doa::Estimator estimator(settings());
  const auto channels = at_array(normalised_speech(*speech), kinect(), rad(20));
  const Scored s = score(estimator, mix(channels, 20, 11), mix_all(channels), rad(20));
  double speech_conf = 0;
  for (const double c : s.confidences) speech_conf += c;
  speech_conf /= static_cast<double>(s.confidences.size());
  // Noise alone, independent per channel: no source anywhere.
  std::mt19937 rng(12);
  std::normal_distribution<double> n(0, 1000);
  std::vector<std::int16_t> noise(32000 * 4);
  for (std::int16_t& v : noise) v = static_cast<std::int16_t>(std::lround(n(rng)));
  double noise_conf = 0;
  int windows = 0;
  doa::Framer frames(4, 1024, 512);
  frames.push(noise);
  while (auto w = frames.next()) {
    noise_conf += estimator.estimate(w->samples).confidence;
    ++windows;
  }
  noise_conf /= windows;
  std::printf("mean confidence: speech at 20 dB SNR %.2f, noise only %.2f\n", speech_conf,
              noise_conf);
  EXPECT_GT(speech_conf, 0.4);
  EXPECT_LT(noise_conf, 0.2);
  EXPECT_GT(speech_conf, 3 * noise_conf);
}

// Mean error of every speech window within limits (per kSnrs); the confident windows within 2 deg
// on average at every SNR, and most windows confident at 20 dB.
void check_speech(const std::map<double, SpeechResult>& results,
                  const std::vector<double>& limits) {
  for (std::size_t i = 0; i < kSnrs.size(); ++i) {
    const SpeechResult& r = results.at(kSnrs[i]);
    EXPECT_GT(r.all.count, 500u);
    EXPECT_LE(r.all.mean, limits[i]) << kSnrs[i] << " dB SNR";
    EXPECT_LE(r.confident.mean, 2.0) << kSnrs[i] << " dB SNR";
  }
  EXPECT_GE(results.at(20).confident_share, 0.6);
}

// espeak-ng speech (synthetic, but speech): always available, so CI always has this case.
TEST(DoaSpeech, EspeakSpeechAcrossAzimuthsAndSnrs) {
  TempDir dir;
  std::vector<std::vector<double>> recordings;
  for (const auto& [text, voice] : std::vector<std::pair<std::string, std::string>>{
           {"Robot, turn left and go forward two meters.", "en-us"},
           {"Please stop. Come back to the kitchen.", "en-gb+f3"}}) {
    const auto speech = espeak(text, voice, dir.path());
    if (!speech) GTEST_SKIP() << "espeak-ng is not installed (or failed for voice " << voice << ")";
    recordings.push_back(normalised_speech(*speech));
  }
  // Measured (libstdc++, these seeds): mean 0.82 / 3.92 / 6.79 / 11.44 deg at 20 / 10 / 5 / 0 dB;
  // windows at confidence >= 0.3 below 1 deg at every SNR.
  check_speech(run_speech("espeak-ng speech", recordings), {3.0, 5.5, 9.0, 15.0});
}

// Real recordings: the team's shared corpora, when present next to the repository.
void shared_corpus_case(const std::string& name, const std::string& label,
                        const std::vector<double>& limits) {
  const fs::path corpus = fs::path(BECKON_SHARED_DATA_DIR) / "speech" / name;
  if (!fs::exists(corpus / "labels.tsv"))
    GTEST_SKIP() << "shared corpus not found at " << corpus.string() << " (optional)";
  const auto recordings = corpus_recordings(corpus, 6);
  ASSERT_FALSE(recordings.empty());
  check_speech(run_speech(label, recordings), limits);
}

// Measured: mean 0.86 / 5.08 / 9.97 / 17.31 deg at 20 / 10 / 5 / 0 dB.
TEST(DoaSpeech, RobotwordsRecordingsAcrossAzimuthsAndSnrs) {
  shared_corpus_case("robotwords", "robotwords (real recordings, first of 6 words)",
                     {3.0, 7.0, 13.0, 22.0});
}

// Measured: mean 1.76 / 7.93 / 13.62 / 20.37 deg at 20 / 10 / 5 / 0 dB (1 s clips, much of them
// quiet, so more weak windows).
TEST(DoaSpeech, SpeechCommandsRecordingsAcrossAzimuthsAndSnrs) {
  shared_corpus_case("gsc", "Speech Commands (real recordings, first of 6 words)",
                     {3.0, 10.0, 17.0, 25.0});
}

// --- the plugin through the bus --------------------------------------------------------------

std::size_t occurrences(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

struct SeenDirection {
  double azimuth;
  double confidence;
  double level_db;
  std::string source;
  std::string frame;
  std::int64_t stamp;
};

class AudioDirectionPlugin : public PluginTest {
 protected:
  void SetUp() override {
    load_bundled("audio_file");
    load_bundled("audio_direction");
  }

  // audio.file (when file_params is not empty) -> audio.direction, both on process-unique
  // topics made reliable and deep, so not one chunk is lost under the replay clock.
  std::unique_ptr<host::Runtime> make(const std::string& file_params,
                                      const std::string& direction_params) {
    std::string instances;
    if (!file_params.empty())
      instances += instance("mic_" + std::to_string(getpid()), "audio.file", file_params, {{"audio", audio_topic_}});
    instances += instance(instance_, "audio.direction", direction_params,
                          {{"audio", audio_topic_}, {"direction", direction_topic_}});
    auto rt = runtime(instances, "replay", lossless({audio_topic_, direction_topic_}));
    directions_ = lossless_reader<beckon_msg_SoundDirection>(*rt, direction_topic_, BECKON_QOS_SENSOR);
    return rt;
  }

  // Spins virtual time and collects what was published.
  void run(host::Runtime& rt, double seconds) {
    rt.spin(seconds);
    for (int i = 0; i < 20; ++i) {  // DDS delivery of the last samples
      rt.spin(0.001);
      drain();
    }
  }

  void drain() {
    directions_->take([&](const beckon_msg_SoundDirection& d) {
      seen_.push_back({d.azimuth, d.confidence, d.level_db, std::string(str(d.source)),
                       std::string(str(d.header.frame_id_)), stamp_ns(d.header)});
    });
  }

  host::InstanceStatus status_of(host::Runtime& rt) const {
    for (const auto& s : rt.status())
      if (s.name == instance_) return s;
    ADD_FAILURE() << "no instance " << instance_;
    return {};
  }

  // Speech at the azimuth on the Kinect array, 40 dB SNR (the pauses stay under the -50 dBFS gate),
  // as a WAV of that many channels (channels < 4: the first ones).
  fs::path speech_wav(double azimuth_deg, std::uint16_t channels = 4,
                      const std::string& name = "speech.wav") {
    const auto speech = espeak("Robot, turn left and go forward two meters.", "en-us", dir_.path());
    if (!speech) return {};
    auto at_mics = at_array(normalised_speech(*speech), kinect(), rad(azimuth_deg));
    at_mics.resize(channels);
    return dir_.write(name, wav_bytes(mix(at_mics, 40, 21), channels, kRate));
  }

  const std::string instance_ = "direction_" + std::to_string(getpid());
  const std::string audio_topic_ = unique_topic("audio");
  const std::string direction_topic_ = unique_topic("sound_direction");
  std::unique_ptr<TestReader<beckon_msg_SoundDirection>> directions_;
  std::vector<SeenDirection> seen_;
};

double weighted_azimuth_deg(const std::vector<SeenDirection>& seen) {
  double sum = 0, weight = 0;
  for (const SeenDirection& d : seen) {
    sum += d.confidence * d.azimuth;
    weight += d.confidence;
  }
  return weight > 0 ? deg(sum / weight) : std::nan("");
}

TEST_F(AudioDirectionPlugin, FourChannelSpeechGivesItsAzimuthOnTheBus) {
  const fs::path wav = speech_wav(30);
  if (wav.empty()) GTEST_SKIP() << "espeak-ng is not installed";
  auto rt = make("{input: " + wav.string() + ", mono: false, rate: 16000, chunk_ms: 20}", "{}");
  ASSERT_TRUE(rt->start()) << status_of(*rt).error;
  run(*rt, 5.0);  // the sentence is about 3.7 s
  ASSERT_GT(seen_.size(), 40u);
  std::size_t close = 0;
  for (const SeenDirection& d : seen_) {
    close += std::fabs(deg(d.azimuth) - 30) <= 5 ? 1 : 0;
    EXPECT_GE(d.level_db, -50.0);
    EXPECT_GE(d.confidence, 0.0);
    EXPECT_LE(d.confidence, 1.0);
    EXPECT_EQ(d.source, instance_);
    EXPECT_EQ(d.frame, "mic_array");
    // Windows start at multiples of the 32 ms hop from the file's first frame.
    EXPECT_EQ((d.stamp - seen_.front().stamp) % 32'000'000, 0) << d.stamp;
  }
  const double mean = weighted_azimuth_deg(seen_);
  std::printf("bus: %zu directions, %zu within 5 deg of +30, confidence-weighted mean %.2f deg\n",
              seen_.size(), close, mean);
  EXPECT_NEAR(mean, 30.0, 2.0);
  EXPECT_GE(static_cast<double>(close), 0.9 * static_cast<double>(seen_.size()));
  EXPECT_TRUE(status_of(*rt).error.empty());
  rt->stop();
}

TEST_F(AudioDirectionPlugin, MirroredPositionsMirrorTheAzimuth) {
  const fs::path wav = speech_wav(30);
  if (wav.empty()) GTEST_SKIP() << "espeak-ng is not installed";
  auto rt = make("{input: " + wav.string() + ", mono: false}",
                 "{mic_positions: [0.113, -0.036, -0.076, -0.113]}");
  ASSERT_TRUE(rt->start()) << status_of(*rt).error;
  run(*rt, 5.0);
  ASSERT_GT(seen_.size(), 40u);
  EXPECT_NEAR(weighted_azimuth_deg(seen_), -30.0, 2.0);
  rt->stop();
}

TEST_F(AudioDirectionPlugin, MonoAudioGivesNothingAndOneClearError) {
  const fs::path wav = speech_wav(30);
  if (wav.empty()) GTEST_SKIP() << "espeak-ng is not installed";
  CaptureStderr err;
  auto rt = make("{input: " + wav.string() + ", mono: true}", "{}");  // the usual mistake
  ASSERT_TRUE(rt->start()) << status_of(*rt).error;
  run(*rt, 5.0);
  EXPECT_TRUE(seen_.empty());
  const std::string log = err.text();
  EXPECT_EQ(occurrences(log, "audio.direction: audio from 'mic_"), 1u) << log;
  EXPECT_TRUE(contains(log, "has 1 channel;")) << log;
  EXPECT_TRUE(contains(log, "4 in mic_positions")) << log;
  EXPECT_TRUE(contains(log, "mono: true")) << log;
  const host::InstanceStatus s = status_of(*rt);
  EXPECT_EQ(s.state, host::State::active);
  EXPECT_TRUE(s.error.empty()) << s.error;
  rt->stop();
}

TEST_F(AudioDirectionPlugin, WrongChannelCountGivesNothingAndOneClearError) {
  const fs::path wav = speech_wav(30, 2, "stereo.wav");
  if (wav.empty()) GTEST_SKIP() << "espeak-ng is not installed";
  CaptureStderr err;
  auto rt = make("{input: " + wav.string() + ", mono: false}", "{}");
  ASSERT_TRUE(rt->start()) << status_of(*rt).error;
  run(*rt, 5.0);
  EXPECT_TRUE(seen_.empty());
  const std::string log = err.text();
  EXPECT_EQ(occurrences(log, "has 2 channels but mic_positions lists 4 microphones"), 1u) << log;
  EXPECT_TRUE(contains(log, "audio.direction:")) << log;
  EXPECT_EQ(status_of(*rt).state, host::State::active);
  rt->stop();
}

// Chunks written here: a stream whose rate changes part-way is ignored from the change to its end;
// the next stream may have another rate. Empty and zero chunks are ignored.
TEST_F(AudioDirectionPlugin, RateChangeMidStreamStopsThatStreamOnly) {
  TempDir tmp;
  const auto speech = espeak("Robot, turn left and go forward two meters.", "en-us", tmp.path());
  if (!speech) GTEST_SKIP() << "espeak-ng is not installed";
  const std::vector<std::int16_t> pcm =
      mix(at_array(normalised_speech(*speech), kinect(), rad(-40)), 40, 31);
  CaptureStderr err;
  auto rt = make("", "{}");
  ASSERT_TRUE(rt->start()) << status_of(*rt).error;
  const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  TestWriter<beckon_msg_AudioChunk> writer(rt->participant(), audio_topic_, q.get());
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer.wait_for_readers(1));
  std::uint64_t sequence = 0;
  std::int64_t stamp = 1'000'000'000;
  // 20 ms chunks of the pcm from `frame`, at a declared rate.
  const auto send = [&](std::size_t frame, std::size_t chunks, std::uint32_t rate,
                        const std::string& utterance, bool end) {
    for (std::size_t i = 0; i < chunks; ++i) {
      Sample<beckon_msg_AudioChunk> c;
      set_stamp(c->header, stamp, "");
      stamp += 20'000'000;
      c->sample_rate = rate;
      c->channels = 4;
      const std::size_t count = 320 * 4;
      c->samples._buffer = static_cast<std::int16_t*>(dds_alloc(sizeof(std::int16_t) * count));
      c->samples._maximum = c->samples._length = static_cast<std::uint32_t>(count);
      c->samples._release = true;
      std::copy_n(pcm.begin() + static_cast<std::ptrdiff_t>((frame + i * 320) * 4), count,
                  c->samples._buffer);
      c->sequence = sequence++;
      assign(c->source, "unit-test");
      assign(c->utterance_id, utterance);
      c->end_of_stream = end && i + 1 == chunks;
      ASSERT_TRUE(writer.write(*c));
      rt->spin(0.001);
    }
  };
  const std::size_t speech_start = 8000;          // 0.5 s in: inside the sentence
  send(speech_start, 50, 16000, "first", false);  // 1 s: 30 windows of 64 ms at a 32 ms hop
  run(*rt, 0.1);
  const std::size_t before_change = seen_.size();
  EXPECT_GT(before_change, 20u);
  send(speech_start + 16000, 40, 8000, "first", false);  // the rate changes: nothing more
  send(speech_start + 28800, 20, 16000, "first", true);  // back, but still the same stream
  run(*rt, 0.1);
  EXPECT_EQ(seen_.size(), before_change);
  {  // empty and zero chunks: nothing, no crash
    Sample<beckon_msg_AudioChunk> empty;
    assign(empty->source, "unit-test");
    ASSERT_TRUE(writer.write(*empty));
    run(*rt, 0.05);
  }
  send(speech_start, 50, 16000, "second", true);  // a new stream: heard again
  run(*rt, 0.1);
  EXPECT_GT(seen_.size(), before_change + 20);
  for (const SeenDirection& d : seen_) EXPECT_NEAR(deg(d.azimuth), -40, 5);
  const std::string log = err.text();
  EXPECT_EQ(occurrences(log, "the sample rate changed mid-stream from 16000 to 8000 Hz"), 1u)
      << log;
  EXPECT_TRUE(contains(log, "audio.direction:")) << log;
  EXPECT_EQ(status_of(*rt).state, host::State::active);
  EXPECT_TRUE(status_of(*rt).error.empty());
  rt->stop();
}

TEST_F(AudioDirectionPlugin, BadGeometryFailsConfigure) {
  auto rt = make("", "{mic_positions: [0.1]}");
  EXPECT_FALSE(rt->start());
  const host::InstanceStatus s = status_of(*rt);
  EXPECT_NE(s.state, host::State::active);
  EXPECT_TRUE(contains(s.error, "mic_positions: need at least 2 microphones, got 1")) << s.error;
  rt->stop();
  auto rt2 = make("", "{mic_positions: [0.1, [0.2, 0.3], x]}");
  EXPECT_FALSE(rt2->start());
  EXPECT_TRUE(contains(status_of(*rt2).error, "item 2 is neither a number nor an [x, y] pair"))
      << status_of(*rt2).error;
  rt2->stop();
}

}  // namespace
}  // namespace beckon::test
