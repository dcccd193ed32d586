// Per-frame cost of the gesture front end (issue 4 target: <= 50 us per frame): one Skeleton
// sample turned into joints (gesture.dtw's bridge and gesture.pointing's body), the resting-pose
// segmenter, the pointing tracker, and the features of a finished segment spread over its
// frames. Input: a skeleton stream of constructed 60-frame arm gestures between rests. The
// figures are printed next to the 50 us budget and to a baseline measured in the same run
// (copying the Skeleton sample's joints into a frame, the least any consumer must do).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "beckon/skeleton/joints.hpp"
#include "beckon/gesture/features.hpp"
#include "beckon/pointing/pointing.hpp"
#include "beckon/gesture/segmenter.hpp"
#include "beckon/pointing/body.hpp"
#include "beckon/skeleton/bridge.hpp"

namespace {

using namespace beckon::gesture;
using namespace beckon::skeleton;
namespace pt = beckon::pointing;

constexpr std::int64_t kFrameNs = 33'333'333;  // 30 Hz, a live Kinect

// Skeleton samples: rest 20 frames, a 60-frame gesture of the right arm, repeated.
std::vector<beckon::Sample<beckon_msg_Skeleton>> make_stream(int gestures) {
  std::vector<beckon::Sample<beckon_msg_Skeleton>> out;
  std::int64_t t = 0;
  const auto add = [&](double deg) {
    const double a = deg * std::numbers::pi / 180;
    std::vector<beckon::skeleton::JointValue> v;
    for (const std::string_view name : beckon::skeleton::kKinectJoints) {
      beckon::skeleton::JointValue j{2.5, 0, 1.0, 1};
      if (name == "right_shoulder") j = {2.5, -0.18, 1.38, 1};
      if (name == "left_shoulder") j = {2.5, 0.18, 1.38, 1};
      if (name == "neck") j = {2.5, 0, 1.4, 1};
      if (name == "head") j = {2.5, 0, 1.65, 1};
      if (name == "left_hand" || name == "left_wrist" || name == "left_elbow") j = {2.5, 0.2, 0.9, 1};
      if (name == "right_elbow") j = {2.5 - 0.28 * std::sin(a), -0.18, 1.38 - 0.28 * std::cos(a), 1};
      if (name == "right_wrist") j = {2.5 - 0.53 * std::sin(a), -0.18, 1.38 - 0.53 * std::cos(a), 1};
      if (name == "right_hand") j = {2.5 - 0.61 * std::sin(a), -0.18, 1.38 - 0.61 * std::cos(a), 1};
      v.push_back(j);
    }
    beckon::Sample<beckon_msg_Skeleton> s;
    beckon::set_stamp(s->header, t, "kinect");
    beckon::assign(s->body_id, "body1");
    beckon::skeleton::assign_joints(*s, {beckon::skeleton::kKinectJoints.begin(), beckon::skeleton::kKinectJoints.end()}, v);
    out.push_back(std::move(s));
    t += kFrameNs;
  };
  for (int g = 0; g < gestures; ++g) {
    for (int i = 0; i < 20; ++i) add(0);
    for (int i = 0; i < 60; ++i) add(100 * std::sin(std::numbers::pi * i / 59));
  }
  for (int i = 0; i < 20; ++i) add(0);
  return out;
}

const std::vector<beckon::Sample<beckon_msg_Skeleton>>& stream() {
  static const auto s = make_stream(10);
  return s;
}

// Baseline: the joints copied out of the sample, nothing computed.
void BM_CopyJoints(benchmark::State& state) {
  const auto& s = stream();
  std::size_t i = 0;
  for (auto _ : state) {
    SkeletonFrame f{};
    const beckon_msg_Skeleton& m = *s[i];
    for (std::uint32_t k = 0; k < m.joints._length && k < f.size(); ++k)
      f[k] = {float(m.joints._buffer[k].position.x_), float(m.joints._buffer[k].position.y_),
              float(m.joints._buffer[k].position.z_), float(m.joints._buffer[k].confidence)};
    benchmark::DoNotOptimize(f);
    i = (i + 1) % s.size();
  }
}

// Everything gesture.dtw and gesture.pointing do for one frame; the segment's features are
// computed on the frame that ends it (as the plugin does), so the mean includes them.
void BM_FramePipeline(benchmark::State& state) {
  const auto& s = stream();
  RestSegmenter segmenter;
  pt::Tracker tracker;
  const FeatureOptions features_options;
  std::size_t i = 0, segments = 0;
  std::int64_t t_offset = 0;
  for (auto _ : state) {
    const beckon_msg_Skeleton& m = *s[i];
    const SkeletonFrame frame = frame_of(m);
    const std::int64_t t = beckon::stamp_ns(m.header) + t_offset;
    if (segmenter.push(frame, t) == SegmentEvent::finished) {
      const Segment seg = segmenter.take();
      benchmark::DoNotOptimize(features(seg.frames, features_options));
      ++segments;
    }
    pt::Body body = pt::body_of(m);
    body.time_ns = t;
    benchmark::DoNotOptimize(tracker.update(body));
    if (++i == s.size()) {  // play the stream again, later in time
      i = 0;
      t_offset += static_cast<std::int64_t>(s.size()) * kFrameNs;
    }
  }
  state.counters["segments"] = static_cast<double>(segments);
}

// The worst frame: the one that ends a 60-frame gesture computes its features.
void BM_SegmentFeatures(benchmark::State& state) {
  std::vector<SkeletonFrame> frames;
  for (std::size_t i = 20; i < 100; ++i) frames.push_back(frame_of(*stream()[i]));
  for (auto _ : state) benchmark::DoNotOptimize(features(frames, {}));
}

BENCHMARK(BM_CopyJoints);
BENCHMARK(BM_FramePipeline);
BENCHMARK(BM_SegmentFeatures);

// Prints the per-frame figure against the budget and the baseline once the runs are done.
class BudgetReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) ns_[r.benchmark_name()] = r.GetAdjustedRealTime();
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const double frame = ns_["BM_FramePipeline"], copy = ns_["BM_CopyJoints"], seg = ns_["BM_SegmentFeatures"];
    std::printf("\nper frame (bridge + segmentation + pointing + features amortised): %.2f us = %.3f of the 50 us "
                "budget, %.0f x the joint copy baseline (%.3f us)\n",
                frame / 1000, frame / 50000, frame / copy, copy / 1000);
    std::printf("worst frame (the one ending an 80-frame segment adds its features): %.2f us = %.3f of the budget\n",
                (frame + seg) / 1000, (frame + seg) / 50000);
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  BudgetReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
