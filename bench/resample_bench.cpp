// Resampling for audio sources (audio.file, the evaluators, scenarios): libsoxr, which
// beckon::audio uses, next to the windowed-sinc resampler beckon had written itself before
// (kept here, and only here, as the baseline). Speed per second of audio, and quality on tones:
// a 1 kHz tone's amplitude and a 6 kHz tone's (passband), and what an 11 kHz tone leaves at its
// 5 kHz alias (stopband), all for 48 kHz -> 16 kHz, the common case of a 48 kHz microphone feeding
// a 16 kHz recogniser. `build/bench/resample_bench`; docs/results.md has a run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <vector>

#include "beckon/audio/audio.hpp"

namespace {
namespace audio = beckon::audio;

std::int16_t clamp16(double x) { return static_cast<std::int16_t>(std::clamp(std::lround(x), -32768L, 32767L)); }

// The hand-written resampler beckon::audio had before libsoxr (the baseline).
// --- resampling ----------------------------------------------------------------------------

constexpr int kZeroCrossings = 32;      // per side: the filter's length in lobes of its sinc
constexpr double kRolloff = 0.92;       // passband edge as a fraction of the lower Nyquist
constexpr double kKaiserBeta = 9.0;     // ~90 dB stopband
constexpr std::uint64_t kMaxPhases = 4096;  // exact polyphase tables up to this many phases

double bessel_i0(double x) {
  double sum = 1, term = 1;
  for (int k = 1; k < 50; ++k) {
    term *= (x / (2 * k)) * (x / (2 * k));
    sum += term;
    if (term < sum * 1e-16) break;
  }
  return sum;
}

// A low-pass filter with cutoff `cutoff` (cycles per input sample, < 0.5) evaluated `d` input
// samples from its centre; zero beyond half_width.
struct Kernel {
  double cutoff;
  double half_width;
  double i0_beta = bessel_i0(kKaiserBeta);

  double operator()(double d) const {
    if (std::fabs(d) >= half_width) return 0.0;
    const double x = 2 * cutoff * d;
    const double sinc = x == 0 ? 1.0 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x);
    const double r = d / half_width;
    const double window = bessel_i0(kKaiserBeta * std::sqrt(std::max(0.0, 1 - r * r))) / i0_beta;
    return 2 * cutoff * sinc * window;
  }
};


audio::Pcm16 sinc_resample(const audio::Pcm16& in, std::uint32_t target_rate) {
  if (target_rate < audio::kMinSampleRate || target_rate > audio::kMaxSampleRate)
    throw audio::AudioError("resample: target rate " + std::to_string(target_rate) + " Hz is out of range");
  if (in.sample_rate == target_rate || in.frames() == 0) {
    audio::Pcm16 copy = in;
    copy.sample_rate = target_rate;
    return copy;
  }
  if (in.sample_rate == 0 || in.channels == 0) throw audio::AudioError("resample: input has no sample rate or channels");
  // Output frame n sits at input position n * down / up (exact, in integers).
  const std::uint64_t g = std::gcd(in.sample_rate, target_rate);
  const std::uint64_t up = target_rate / g;
  const std::uint64_t down = in.sample_rate / g;
  const double cutoff = 0.5 * kRolloff * std::min(1.0, static_cast<double>(target_rate) / in.sample_rate);
  const Kernel kernel{cutoff, kZeroCrossings / (2 * cutoff)};
  const int half = static_cast<int>(std::ceil(kernel.half_width));
  const int taps = 2 * half;  // input samples i-half+1 .. i+half around position i + phase/up

  // Coefficients for one phase, normalised to unit DC gain so silence stays silent and a
  // constant stays constant whatever the window did.
  const auto phase_taps = [&](double frac, std::vector<double>& out) {
    out.resize(static_cast<std::size_t>(taps));
    double sum = 0;
    for (int j = 0; j < taps; ++j) sum += out[static_cast<std::size_t>(j)] = kernel(frac - (j - half + 1));
    if (sum != 0)
      for (double& c : out) c /= sum;
  };
  std::vector<std::vector<double>> table;
  if (up <= kMaxPhases) {
    table.resize(up);
    for (std::uint64_t p = 0; p < up; ++p) phase_taps(static_cast<double>(p) / static_cast<double>(up), table[p]);
  }

  const std::uint64_t frames_in = in.frames();
  const std::uint64_t frames_out = (frames_in * up + down - 1) / down;
  const std::size_t ch = in.channels;
  audio::Pcm16 out;
  out.sample_rate = target_rate;
  out.channels = in.channels;
  out.samples.resize(frames_out * ch);
  std::vector<double> scratch;
  std::vector<double> acc(ch);
  for (std::uint64_t n = 0; n < frames_out; ++n) {
    const std::uint64_t pos = n * down;
    const auto base = static_cast<std::int64_t>(pos / up);
    const std::uint64_t phase = pos % up;
    const std::vector<double>* coeffs = nullptr;
    if (!table.empty()) {
      coeffs = &table[phase];
    } else {
      phase_taps(static_cast<double>(phase) / static_cast<double>(up), scratch);
      coeffs = &scratch;
    }
    std::fill(acc.begin(), acc.end(), 0.0);
    // Frames before the start and after the end count as silence.
    const std::int64_t first = base - half + 1;
    const int j0 = static_cast<int>(std::max<std::int64_t>(0, -first));
    const int j1 = static_cast<int>(std::min<std::int64_t>(taps, static_cast<std::int64_t>(frames_in) - first));
    for (int j = j0; j < j1; ++j) {
      const double c = (*coeffs)[static_cast<std::size_t>(j)];
      const std::int16_t* frame = &in.samples[static_cast<std::size_t>(first + j) * ch];
      for (std::size_t k = 0; k < ch; ++k) acc[k] += c * frame[k];
    }
    for (std::size_t k = 0; k < ch; ++k) out.samples[n * ch + k] = clamp16(acc[k]);
  }
  return out;
}


audio::Pcm16 sine(double hz, double amplitude, std::uint32_t rate, double seconds) {
  audio::Pcm16 p{rate, 1, {}};
  const auto frames = static_cast<std::size_t>(seconds * rate);
  for (std::size_t i = 0; i < frames; ++i)
    p.samples.push_back(clamp16(amplitude * std::sin(2 * std::numbers::pi * hz * static_cast<double>(i) / rate)));
  return p;
}

// Amplitude of the component at hz (one DFT bin over the middle half).
double amplitude_at(const audio::Pcm16& p, double hz) {
  const std::size_t n = p.frames(), from = n / 4, to = 3 * n / 4;
  double re = 0, im = 0;
  for (std::size_t i = from; i < to; ++i) {
    const double phase = 2 * std::numbers::pi * hz * static_cast<double>(i) / p.sample_rate;
    re += p.samples[i] * std::cos(phase);
    im += p.samples[i] * std::sin(phase);
  }
  return 2 * std::hypot(re, im) / static_cast<double>(to - from);
}

double db(double ratio) { return 20 * std::log10(std::max(ratio, 1e-12)); }

template <class Resample>
void run(benchmark::State& state, Resample resample, std::uint32_t from, std::uint32_t to) {
  const audio::Pcm16 speech_like = sine(440, 8000, from, 10.0);  // 10 s of audio
  for (auto _ : state) benchmark::DoNotOptimize(resample(speech_like, to));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 10);  // seconds of audio
  const double amplitude = 10000;
  state.counters["1kHz_error_pct"] = 100 * std::fabs(amplitude_at(resample(sine(1000, amplitude, from, 1.0), to), 1000) / amplitude - 1);
  state.counters["6kHz_error_pct"] = 100 * std::fabs(amplitude_at(resample(sine(6000, amplitude, from, 1.0), to), 6000) / amplitude - 1);
  state.counters["alias_dB"] = db(amplitude_at(resample(sine(11000, amplitude, from, 1.0), to), 5000) / amplitude);
}

void BM_Soxr_48k_to_16k(benchmark::State& s) { run(s, audio::resample, 48000, 16000); }
void BM_HandWrittenSinc_48k_to_16k(benchmark::State& s) { run(s, sinc_resample, 48000, 16000); }
void BM_Soxr_44k1_to_16k(benchmark::State& s) { run(s, audio::resample, 44100, 16000); }
void BM_HandWrittenSinc_44k1_to_16k(benchmark::State& s) { run(s, sinc_resample, 44100, 16000); }
void BM_Soxr_22k05_to_16k(benchmark::State& s) { run(s, audio::resample, 22050, 16000); }
void BM_HandWrittenSinc_22k05_to_16k(benchmark::State& s) { run(s, sinc_resample, 22050, 16000); }

BENCHMARK(BM_Soxr_48k_to_16k)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HandWrittenSinc_48k_to_16k)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Soxr_44k1_to_16k)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HandWrittenSinc_44k1_to_16k)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Soxr_22k05_to_16k)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HandWrittenSinc_22k05_to_16k)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
