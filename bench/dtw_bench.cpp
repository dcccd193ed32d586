// gesture.dtw's search: one segmented 60-frame gesture against 1000 templates, the exact search
// on a prepared TemplateIndex against the naive scan (full DTW on every template, no bounds, the
// same kernel) in one run; prints both medians, the ratio, and whether the answers are
// identical. Two data sets: 6 values a frame (two hands, xyz) and 18 (hands, wrists, elbows).
// Also: the search without a prepared index, with a new query length every search, and for a
// gesture that is not in the database (then nearly every class is within the relevance window
// of a poor best match; with a reject threshold as max_distance it is not); and one long pair on
// the wavefront pool against the row-by-row fill.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "beckon/gesture/dtw.hpp"

namespace {

using namespace beckon::gesture;

// Per-value random-walk step of a data set's base gestures: 6 dims = two hands; 18 = hands,
// wrists (moving almost like the hands) and elbows (less), xyz each, relative to the torso.
std::vector<float> steps(std::size_t dims) {
  if (dims == 6) return std::vector<float>(6, 0.08f);
  std::vector<float> s;
  for (const float step : {0.08f, 0.07f, 0.04f})
    for (int k = 0; k < 6; ++k) s.push_back(step);
  return s;
}

std::vector<float> base_walk(std::mt19937& rng, std::size_t length, const std::vector<float>& step_of) {
  const std::size_t dims = step_of.size();
  std::vector<float> v(length * dims);
  for (std::size_t k = 0; k < dims; ++k) {
    std::normal_distribution<float> step(0, step_of[k]);
    float x = 0;
    for (std::size_t i = 0; i < length; ++i) v[i * dims + k] = x += step(rng);
  }
  return v;
}

// A performance of a gesture: the base path at another speed, with jitter.
Sequence perform(std::mt19937& rng, const std::vector<float>& base, std::size_t dims, std::size_t length) {
  std::normal_distribution<float> jitter(0, 0.03f);
  const std::size_t base_length = base.size() / dims;
  std::vector<float> v(length * dims);
  for (std::size_t i = 0; i < length; ++i) {
    const double t = static_cast<double>(i) * static_cast<double>(base_length - 1) / static_cast<double>(length - 1);
    const std::size_t a = static_cast<std::size_t>(t), b = std::min(a + 1, base_length - 1);
    const double f = t - static_cast<double>(a);
    for (std::size_t k = 0; k < dims; ++k)
      v[i * dims + k] = static_cast<float>((1 - f) * base[a * dims + k] + f * base[b * dims + k]) + jitter(rng);
  }
  return Sequence(dims, std::move(v));
}

constexpr int kBand = 6;  // Sakoe-Chiba half-width: 10 % of a 60-frame gesture

struct Data {
  std::vector<Template> templates;
  std::vector<Sequence> queries;  // 60 frames, each a performance of one of the gestures
  std::vector<Sequence> varied;   // the same performances at 30..110 frames, a new length each
  std::vector<Sequence> unknown;  // performances of gestures not in the database
  double reject = 0;              // 1.5 x the largest distance of a query to its nearest template
  TemplateIndex index;
};

// 20 gestures, 50 performances each of 40..80 frames; 16 queries of 60 frames.
Data make_data(std::size_t dims) {
  Data out;
  std::mt19937 rng(42);
  std::uniform_int_distribution<std::size_t> length(40, 80);
  std::vector<std::vector<float>> bases;
  for (int c = 0; c < 20; ++c) bases.push_back(base_walk(rng, 60, steps(dims)));
  for (int t = 0; t < 1000; ++t) {
    // Appended, not "g" + to_string(): GCC 12 at -O3 warns falsely (-Wrestrict) on the latter.
    std::string label = "g";
    label += std::to_string(t % 20);
    out.templates.push_back({std::move(label), perform(rng, bases[t % 20], dims, length(rng))});
  }
  for (int q = 0; q < 16; ++q) out.queries.push_back(perform(rng, bases[(q * 7) % 20], dims, 60));
  out.index = TemplateIndex(out.templates);
  for (std::size_t k = 0; k < 81; ++k) out.varied.push_back(perform(rng, out.queries[k % 16].values(), dims, 30 + k));
  for (int q = 0; q < 16; ++q) out.unknown.push_back(perform(rng, base_walk(rng, 60, steps(dims)), dims, 60));
  for (const Sequence& q : out.queries) out.reject = std::max(out.reject, 1.5 * out.index.nearest(q, {{kBand}, true}).distance);
  return out;
}

const Data& data(std::size_t dims) {
  static const Data six = make_data(6), eighteen = make_data(18);
  return dims == 6 ? six : eighteen;
}

enum class Mode { naive, exact, unprepared };

// One search per iteration, cycling through `queries`.
void search(benchmark::State& state, Mode mode, const std::vector<Sequence> Data::*queries, bool reject = false) {
  const Data& d = data(static_cast<std::size_t>(state.range(0)));
  const std::vector<Sequence>& qs = d.*queries;
  std::size_t q = 0, evaluations = 0, runs = 0;
  SearchOptions options{{kBand}, mode != Mode::naive};
  if (reject) options.max_distance = d.reject;
  for (auto _ : state) {
    const SearchResult r = mode == Mode::unprepared ? nearest(qs[q], d.templates, options) : d.index.nearest(qs[q], options);
    benchmark::DoNotOptimize(r.best);
    evaluations += r.dtw_evaluations;
    ++runs;
    q = (q + 1) % qs.size();
  }
  state.counters["dtw_tables"] = static_cast<double>(evaluations) / static_cast<double>(runs);
}
void BM_NaiveScan(benchmark::State& state) { search(state, Mode::naive, &Data::queries); }
void BM_ExactSearch(benchmark::State& state) { search(state, Mode::exact, &Data::queries); }
void BM_ExactSearchUnprepared(benchmark::State& state) { search(state, Mode::unprepared, &Data::queries); }
void BM_ExactSearchVariedLength(benchmark::State& state) { search(state, Mode::exact, &Data::varied); }
void BM_UnknownNaiveScan(benchmark::State& state) { search(state, Mode::naive, &Data::unknown); }
void BM_UnknownExactSearch(benchmark::State& state) { search(state, Mode::exact, &Data::unknown); }
void BM_UnknownExactSearchWithReject(benchmark::State& state) { search(state, Mode::exact, &Data::unknown, true); }
#define BECKON_SEARCH_BENCH(f) \
  BENCHMARK(f)->Arg(6)->Arg(18)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true)
BECKON_SEARCH_BENCH(BM_NaiveScan);
BECKON_SEARCH_BENCH(BM_ExactSearch);
BECKON_SEARCH_BENCH(BM_ExactSearchUnprepared);
BECKON_SEARCH_BENCH(BM_ExactSearchVariedLength);
BECKON_SEARCH_BENCH(BM_UnknownNaiveScan);
BECKON_SEARCH_BENCH(BM_UnknownExactSearch);
BECKON_SEARCH_BENCH(BM_UnknownExactSearchWithReject);

const Sequence& long_walk(int which) {
  static const std::vector<Sequence> s = [] {
    std::mt19937 rng(7);
    return std::vector<Sequence>{perform(rng, base_walk(rng, 2000, steps(6)), 6, 2000), perform(rng, base_walk(rng, 2000, steps(6)), 6, 1800)};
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

// Keeps every median (real and CPU time: other processes share the machine), and prints the
// ratios against the baselines measured in the same run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.aggregate_name == "median") {
        std::string key = r.run_name.function_name;
        if (!r.run_name.args.empty()) key += "/" + r.run_name.args;
        real_[key] = r.GetAdjustedRealTime();
        cpu_[key] = r.GetAdjustedCPUTime();
      }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n");
    for (const std::size_t dims : {std::size_t{6}, std::size_t{18}}) {
      const Data& d = data(dims);
      bool identical = true;
      std::size_t count = 0;
      for (const auto* set : {&d.queries, &d.varied, &d.unknown})
        for (const Sequence& q : *set)
          for (const double max_distance : {kInfinity, d.reject}) {
            SearchOptions fast{{kBand}, true}, full{{kBand}, false};
            fast.max_distance = full.max_distance = max_distance;
            const SearchResult a = d.index.nearest(q, fast), b = d.index.nearest(q, full), c = nearest(q, d.templates, fast);
            // The answer: the nearest template and its distance (class distances far outside
            // the relevance window are lower bounds by design, see dtw.hpp).
            identical = identical && a.best == b.best && a.distance == b.distance && c.best == b.best && c.distance == b.distance;
            ++count;
          }
      std::string arg = "/";
      arg += std::to_string(dims);
      const auto line = [&](const char* what, std::map<std::string, double>& m) {
        const double naive = m["BM_NaiveScan" + arg], exact = m["BM_ExactSearch" + arg];
        const double unprepared = m["BM_ExactSearchUnprepared" + arg], varied = m["BM_ExactSearchVariedLength" + arg];
        std::printf("%zu dims, 60-frame gesture vs 1000 templates (band %d), %s medians: exact search %.1f us, "
                    "naive scan %.1f us: %.1fx faster (without a prepared index %.1f us; a new query length "
                    "every search %.1f us)\n",
                    dims, kBand, what, exact, naive, exact > 0 ? naive / exact : 0.0, unprepared, varied);
        std::printf("%zu dims, a gesture not in the database, %s medians: exact search %.1f us, naive scan %.1f us, "
                    "exact with max_distance %.3f %.1f us\n",
                    dims, what, m["BM_UnknownExactSearch" + arg], m["BM_UnknownNaiveScan" + arg], d.reject,
                    m["BM_UnknownExactSearchWithReject" + arg]);
      };
      line("real", real_);
      line("CPU", cpu_);
      std::printf("%zu dims: answers identical to the naive scan's on %zu searches: %s\n", dims, count, identical ? "yes" : "NO");
    }
    const double rows = real_["BM_LongRows"], wave = real_["BM_LongWavefront/2"];
    std::printf("2000 x 1800 frames: rows %.1f ms, wavefront (2 threads) %.1f ms: %.2fx\n", rows, wave,
                wave > 0 ? rows / wave : 0.0);
  }

 private:
  std::map<std::string, double> real_, cpu_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
}
