// Deictic grounding with 1000 objects in the world (issue 14 target: end of utterance ->
// grounded intent <= 20 ms p95). fusion.grounding works out each skeleton frame's
// P(target | pose) as the frame arrives (PointingHistory::add, culled by bounding sphere), so at
// the end of an utterance only the interest sum and the grounding remain. Printed next to a
// baseline measured in the same run: the same figures computed all at the end, without the cull
// shortcut (target_probabilities over every object for every frame of the utterance).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "beckon/deixis/grounding.hpp"
#include "beckon/deixis/history.hpp"

namespace {

namespace dx = beckon::deixis;

constexpr int kObjects = 1000;
constexpr double kRate = 30;        // skeleton frames per second
constexpr double kUtterance = 2.0;  // s of words ("go to the red box on the left")

dx::World make_world(int n) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> place(-10, 10), half(0.05, 0.5);
  const char* classes[] = {"box", "chair", "door", "table", "ball"};
  const char* colours[] = {"red", "blue", "green", "yellow", "white"};
  dx::World w;
  for (int i = 0; i < n; ++i) {
    const double h = half(rng);
    w.objects.push_back({"object_" + std::to_string(i),
                         classes[i % 5],
                         {{"colour", colours[(i / 5) % 5]}},
                         {place(rng), place(rng), h},
                         {h, h, h}});
  }
  return w;
}

// The frames of one utterance: the arm points at `target` with a little tremor.
std::vector<dx::Ray> utterance_rays(const dx::Vec3& target) {
  std::mt19937 rng(3);
  std::normal_distribution<double> tremor(0, 0.02);
  std::vector<dx::Ray> rays;
  const dx::Vec3 hand{0.5, -0.2, 1.3};
  for (int i = 0; i < static_cast<int>(kUtterance * kRate); ++i) {
    dx::Vec3 d{target.x - hand.x + tremor(rng), target.y - hand.y + tremor(rng),
               target.z - hand.z + tremor(rng)};
    const double n = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    rays.push_back({hand, {d.x / n, d.y / n, d.z / n}});
  }
  return rays;
}

struct Setup {
  dx::World world = make_world(kObjects);
  std::vector<dx::Ray> rays = utterance_rays(world.objects[25].position);  // a red box
  dx::Options options;
  // "go to that red box": the target's own class and colour.
  dx::Referent words =
      dx::referent_from_slots({{"object", "box"}, {"colour", "red"}}, dx::default_attribute_keys());
  dx::PointingHistory history;
  Setup() {
    for (std::size_t i = 0; i < rays.size(); ++i)
      history.add(static_cast<double>(i) / kRate, rays[i], dx::Vec3{0, 0, 1.6}, world, options, 0);
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

// What the plugin does when the intent arrives.
dx::Grounding at_end_incremental(const Setup& s) {
  const auto w = s.history.between(0, kUtterance);
  return dx::ground(s.words, s.world, w.interest, w.floor, w.viewpoint, {});
}

// Everything at the end, every object's exact angle in every frame.
dx::Grounding at_end_baseline(const Setup& s) {
  dx::Interest interest;
  std::vector<std::string> ids;
  for (const auto& o : s.world.objects) ids.push_back(o.id);
  for (std::size_t i = 0; i < s.rays.size(); ++i)
    interest.add(static_cast<double>(i) / kRate, ids,
                 dx::target_probabilities(s.rays[i], s.world.objects, s.options));
  return dx::ground(s.words, s.world, interest.all(), std::nullopt, dx::Vec3{0, 0, 1.6}, {});
}

void BM_FrameAdd(benchmark::State& state) {
  const Setup& s = setup();
  dx::PointingHistory history;
  double t = 0;
  for (auto _ : state) {
    history.add(t, s.rays[static_cast<std::size_t>(t * kRate) % s.rays.size()], dx::Vec3{0, 0, 1.6},
                s.world, s.options, 0);
    t += 1 / kRate;
  }
}
BENCHMARK(BM_FrameAdd)->Unit(benchmark::kMicrosecond);

void BM_EndOfUtterance(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(at_end_incremental(setup()));
}
BENCHMARK(BM_EndOfUtterance)->Unit(benchmark::kMicrosecond);

void BM_EndOfUtteranceBaseline(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(at_end_baseline(setup()));
}
BENCHMARK(BM_EndOfUtteranceBaseline)->Unit(benchmark::kMillisecond);

// p50 and p95 of n runs, ms.
template <class F>
std::pair<double, double> percentiles(F f, int n) {
  std::vector<double> ms;
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(f());
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms[ms.size() * 95 / 100]};
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  const Setup& s = setup();
  const dx::Grounding a = at_end_incremental(s), b = at_end_baseline(s);
  std::printf("\nreason: %s; candidates %zu\n", a.reason.c_str(), a.candidates.size());
  std::printf("%d objects, a %.0f s utterance at %.0f Hz: grounded '%s' (%s), baseline '%s' (%s)\n",
              kObjects, kUtterance, kRate, a.target.c_str(), dx::to_string(a.outcome),
              b.target.c_str(), dx::to_string(b.outcome));
  const auto [p50, p95] = percentiles([&] { return at_end_incremental(s); }, 200);
  const auto [b50, b95] = percentiles([&] { return at_end_baseline(s); }, 20);
  std::vector<double> frame;
  dx::PointingHistory h;
  for (int i = 0; i < 300; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    h.add(i / kRate, s.rays[static_cast<std::size_t>(i) % s.rays.size()], dx::Vec3{0, 0, 1.6},
          s.world, s.options, 0);
    frame.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(frame.begin(), frame.end());
  // The intent can arrive just after the utterance's last frame: that frame's work is on the path
  // too.
  const double f95 = frame[frame.size() * 95 / 100];
  std::printf(
      "end of utterance -> grounded: p50 %.3f ms, p95 %.3f ms (+ the last frame, p95 %.3f ms) = "
      "%.3f ms; "
      "target 20 ms\n",
      p50, p95, f95, p95 + f95);
  std::printf(
      "baseline (all at the end, no cull shortcut): p50 %.1f ms, p95 %.1f ms; %.0fx slower\n", b50,
      b95, b95 / (p95 + f95));
  return 0;
}
