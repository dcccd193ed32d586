// gesture.dtw's search: one segmented 60-frame gesture against 1000 templates, exact search
// (LB_Kim + LB_Keogh ordering, early abandoning) against the naive full-DTW scan, in one run;
// prints both medians, the ratio, and whether the answers are identical. Also one long pair on
// the wavefront pool against the row-by-row fill.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "dtw.hpp"

namespace {

using namespace beckon::gesture;

constexpr std::size_t kDims = 6;  // two hands, x y z each, relative to the torso

std::vector<float> base_walk(std::mt19937& rng, std::size_t length) {
  std::normal_distribution<float> step(0, 0.08f);
  std::vector<float> v(length * kDims);
  for (std::size_t k = 0; k < kDims; ++k) {
    float x = 0;
    for (std::size_t i = 0; i < length; ++i) v[i * kDims + k] = x += step(rng);
  }
  return v;
}

// A performance of a gesture: the base path at another speed, with jitter.
Sequence perform(std::mt19937& rng, const std::vector<float>& base, std::size_t length) {
  std::normal_distribution<float> jitter(0, 0.03f);
  const std::size_t base_length = base.size() / kDims;
  std::vector<float> v(length * kDims);
  for (std::size_t i = 0; i < length; ++i) {
    const double t = static_cast<double>(i) * static_cast<double>(base_length - 1) / static_cast<double>(length - 1);
    const std::size_t a = static_cast<std::size_t>(t), b = std::min(a + 1, base_length - 1);
    const double f = t - static_cast<double>(a);
    for (std::size_t k = 0; k < kDims; ++k)
      v[i * kDims + k] = static_cast<float>((1 - f) * base[a * kDims + k] + f * base[b * kDims + k]) + jitter(rng);
  }
  return Sequence(kDims, std::move(v));
}

struct Data {
  std::vector<Template> templates;
  std::vector<Sequence> queries;
};

const Data& data() {
  static const Data d = [] {
    Data out;
    std::mt19937 rng(42);
    std::uniform_int_distribution<std::size_t> length(40, 80);
    std::vector<std::vector<float>> bases;
    for (int c = 0; c < 20; ++c) bases.push_back(base_walk(rng, 60));
    for (int t = 0; t < 1000; ++t) out.templates.push_back({"g" + std::to_string(t % 20), perform(rng, bases[t % 20], length(rng))});
    for (int q = 0; q < 16; ++q) out.queries.push_back(perform(rng, bases[(q * 7) % 20], 60));
    return out;
  }();
  return d;
}

constexpr int kBand = 6;  // Sakoe-Chiba half-width: 10 % of a 60-frame gesture

void search(benchmark::State& state, bool bounds) {
  const Data& d = data();
  std::size_t q = 0, evaluations = 0, runs = 0;
  for (auto _ : state) {
    const SearchResult r = nearest(d.queries[q], d.templates, {{kBand}, bounds});
    benchmark::DoNotOptimize(r.best);
    evaluations += r.dtw_evaluations;
    ++runs;
    q = (q + 1) % d.queries.size();
  }
  state.counters["dtw_tables"] = static_cast<double>(evaluations) / static_cast<double>(runs);
}
void BM_NaiveScan(benchmark::State& state) { search(state, false); }
void BM_ExactSearch(benchmark::State& state) { search(state, true); }
BENCHMARK(BM_NaiveScan)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_ExactSearch)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

const Sequence& long_walk(int which) {
  static const std::vector<Sequence> s = [] {
    std::mt19937 rng(7);
    return std::vector<Sequence>{perform(rng, base_walk(rng, 2000), 2000), perform(rng, base_walk(rng, 2000), 1800)};
  }();
  return s[static_cast<std::size_t>(which)];
}
void BM_LongRows(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(dtw(long_walk(0), long_walk(1)));
}
void BM_LongWavefront(benchmark::State& state) {
  WavefrontPool pool(static_cast<unsigned>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(pool.dtw(long_walk(0), long_walk(1)));
}
BENCHMARK(BM_LongRows)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);
BENCHMARK(BM_LongWavefront)->Arg(2)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);

// Keeps every median, and prints the ratios against the baselines measured in the same run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.aggregate_name == "median") medians_[r.run_name.function_name] = r.GetAdjustedRealTime();
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const Data& d = data();
    bool identical = true;
    for (const Sequence& q : d.queries) {
      const SearchResult a = nearest(q, d.templates, {{kBand}, true}), b = nearest(q, d.templates, {{kBand}, false});
      // The answer: the nearest template and its distance (class distances far outside the
      // relevance window are lower bounds by design, see dtw.hpp).
      identical = identical && a.best == b.best && a.distance == b.distance;
    }
    const double naive = medians_["BM_NaiveScan"], exact = medians_["BM_ExactSearch"];
    std::printf("\n60-frame gesture vs 1000 templates (band %d): exact search %.1f us, naive scan %.1f us: %.1fx faster; "
                "answers identical on %zu queries: %s\n",
                kBand, exact, naive, exact > 0 ? naive / exact : 0.0, d.queries.size(), identical ? "yes" : "NO");
    const double rows = medians_["BM_LongRows"], wave = medians_["BM_LongWavefront"];
    std::printf("2000 x 1800 frames: rows %.1f ms, wavefront (2 threads) %.1f ms: %.2fx\n", rows, wave,
                wave > 0 ? rows / wave : 0.0);
  }

 private:
  std::map<std::string, double> medians_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
}
