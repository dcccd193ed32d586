// Per-frame cost of seed 004's hand-pose recognition (issue 13 target: p95 <= 30 ms for a 640x480
// cloud and one hand; seed 004: 320 ms mean on an i5): crop + cluster + VFH + k-NN, as
// gesture.handpose runs it, next to the same pipeline written the straightforward PCL way, in
// the same run: a k-d tree over the whole cloud for the 24 cm radius search, clustering and
// normals over every cropped point, brute-force k-NN. Frames: synthetic Kinect v1 clouds
// (lib/handsynth) of people the database has not seen, 1.15 to 3 m away.
//
//   build/bench/handpose_bench [--frames N] [--repeat R]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "beckon/cli/cli.hpp"
#include "beckon/handpose/training.hpp"
#include "beckon/handsynth/handsynth.hpp"

namespace {

namespace hp = beckon::handpose;
namespace hs = beckon::handsynth;

struct Frame {
  hs::Frame frame;
  std::string label;
};

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

hp::Database train(const hp::ExtractionOptions& extraction, int people, int per_pose) {
  hp::Database db;
  db.extraction = extraction;
  std::mt19937_64 rng(1);
  for (int p = 0; p < people; ++p) {
    const hs::Person person = hs::random_person(5000 + static_cast<std::uint64_t>(p));
    for (const hs::Pose pose : {hs::Pose::closed, hs::Pose::one, hs::Pose::victory, hs::Pose::five})
      for (int k = 0; k < per_pose; ++k) {
        const hs::Frame f =
            hs::render(hs::random_scene(person, pose, beckon::pointing::Side::right, rng), rng);
        const auto hand = hp::extract_hand(f.cloud, {f.hand_joint, f.wrist, f.elbow}, extraction);
        if (hand.found())
          db.models.push_back(
              {hs::to_string(pose), std::to_string(p), hp::describe(hand.points, extraction)});
      }
  }
  return db;
}

struct Timing {
  std::vector<double> ms;
  int correct = 0, n = 0;
};

Timing run(const hp::Classifier& classifier, const std::vector<Frame>& frames, hp::CropMethod crop,
           int repeat) {
  Timing t;
  for (int r = 0; r < repeat; ++r)
    for (const Frame& f : frames) {
      const auto started = std::chrono::steady_clock::now();
      const hp::Recognition out = hp::recognise(
          classifier, f.frame.cloud, {f.frame.hand_joint, f.frame.wrist, f.frame.elbow}, crop);
      t.ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
              .count());
      ++t.n;
      t.correct += out.vote.label == f.label;
    }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  int frames_n = 40, repeat = 3, people = 4, per_pose = 12;
  beckon::cli::Command app(
      "handpose_bench", "[--frames N] [--repeat R]",
      "Per-frame hand-pose recognition next to the straightforward PCL pipeline.");
  app.add_option("--frames", frames_n, "test frames (people the database has not seen)")
      ->check(CLI::Range(4, 10000));
  app.add_option("--repeat", repeat, "passes over the frames")->check(CLI::Range(1, 100));
  app.add_option("--people", people, "people in the database")->check(CLI::Range(1, 100));
  if (const auto done = beckon::cli::parse(app, argc, argv)) return *done;

  std::vector<Frame> frames;
  std::mt19937_64 rng(2);
  const std::vector<hs::Pose> poses{hs::Pose::closed, hs::Pose::one, hs::Pose::victory,
                                    hs::Pose::five};
  for (int i = 0; i < frames_n; ++i) {
    const hs::Person person = hs::random_person(9000 + static_cast<std::uint64_t>(i % 5));
    const hs::Pose pose = poses[static_cast<std::size_t>(i) % poses.size()];
    frames.push_back(
        {hs::render(hs::random_scene(person, pose, beckon::pointing::Side::right, rng), rng),
         hs::to_string(pose)});
  }
  // beckon's pipeline: the crop by one pass, a 5 mm voxel grid before clustering, the forearm cut
  // at the wrist, ESF.
  hp::ExtractionOptions fast;
  fast.voxel_m = 0.005;
  fast.wrist_cut = true;
  fast.descriptor = hp::DescriptorKind::esf;
  // The straightforward one: the seed's steps as PCL's tutorials write them, no thinning.
  const hp::ExtractionOptions plain;
  const hp::Classifier fast_knn(train(fast, people, per_pose),
                                {.k = 10, .index = hp::Index::brute_force});
  const hp::Classifier plain_knn(train(plain, people, per_pose),
                                 {.k = 10, .index = hp::Index::brute_force});

  const Timing base = run(plain_knn, frames, hp::CropMethod::kdtree, repeat);
  const Timing ours = run(fast_knn, frames, hp::CropMethod::scan, repeat);
  std::printf(
      "hand-pose recognition per 640x480 frame, one hand (%d frames x %d passes, %zu / %zu "
      "models)\n",
      frames_n, repeat, plain_knn.database().models.size(), fast_knn.database().models.size());
  std::printf(
      "  %-44s p50 %7.2f ms  p95 %7.2f ms  mean %7.2f ms\n",
      "baseline: seed 004 (k-d tree crop, VFH)", percentile(base.ms, 0.5),
      percentile(base.ms, 0.95),
      std::accumulate(base.ms.begin(), base.ms.end(), 0.0) / static_cast<double>(base.ms.size()));
  std::printf(
      "  %-44s p50 %7.2f ms  p95 %7.2f ms  mean %7.2f ms\n",
      "beckon: scan crop, 5 mm voxels, wrist cut, ESF", percentile(ours.ms, 0.5),
      percentile(ours.ms, 0.95),
      std::accumulate(ours.ms.begin(), ours.ms.end(), 0.0) / static_cast<double>(ours.ms.size()));
  std::printf("  ratio baseline / beckon: p50 %.1fx, p95 %.1fx; target p95 <= 30 ms: %s\n",
              percentile(base.ms, 0.5) / percentile(ours.ms, 0.5),
              percentile(base.ms, 0.95) / percentile(ours.ms, 0.95),
              percentile(ours.ms, 0.95) <= 30 ? "met" : "NOT met");
  std::printf("  (accuracy on these frames, for reference: baseline %d/%d, beckon %d/%d)\n",
              base.correct, base.n, ours.correct, ours.n);
  return 0;
}
