// MSR Action3D clips and gesture features: reading (and refusing broken files with file:line),
// features invariant to where and how tall the person is, and recognition on the shared
// recordings when they are present.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "beckon/gesture/dtw.hpp"
#include "beckon/gesture/features.hpp"
#include "beckon/skeleton/msr_action3d.hpp"
#include "test_util.hpp"

#ifndef BECKON_SHARED_DATA_DIR
#error "BECKON_SHARED_DATA_DIR must be defined"
#endif

namespace beckon::gesture {
namespace {
using namespace skeleton;

std::string clip_text(int frames, float shift = 0, float scale = 1) {
  std::string out;
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < joint_count; ++j) {
      // A body with shoulders 0.4 m apart whose right hand circles.
      float x = 0.01f * static_cast<float>(j), y = 0.5f, z = 2.5f;
      if (j == left_shoulder) x = -0.2f;
      if (j == right_shoulder) x = 0.2f;
      if (j == right_hand) x = 0.3f + 0.2f * std::cos(0.2f * static_cast<float>(f)), y = 0.2f + 0.2f * std::sin(0.2f * static_cast<float>(f));
      out += std::to_string(shift + scale * x) + " " + std::to_string(shift + scale * y) + " " + std::to_string(shift + scale * z) + " 1\n";
    }
  return out;
}

TEST(MsrAction3D, ReadsFramesAndLabelsFromTheName) {
  beckon::test::TempDir dir;
  const auto file = dir.write("a03_s07_e02_skeleton3D.txt", clip_text(12));
  const MsrClip clip = read_msr_clip(file);
  EXPECT_EQ(clip.action, 3);
  EXPECT_EQ(clip.subject, 7);
  EXPECT_EQ(clip.instance, 2);
  ASSERT_EQ(clip.frames.size(), 12u);
  // Kinect x (left) becomes the sensor frame's y; Kinect z (depth) its x; Kinect y its z.
  EXPECT_FLOAT_EQ(clip.frames[0][left_shoulder].y, -0.2f);
}

TEST(MsrAction3D, BrokenFilesAreRefusedWithTheirPosition) {
  beckon::test::TempDir dir;
  std::string truncated = clip_text(3);
  truncated.resize(truncated.size() - 40);  // cut inside the last frame
  truncated = truncated.substr(0, truncated.rfind('\n') + 1);
  const auto cases = std::vector<std::pair<std::string, std::string>>{
      {truncated, "truncated"}, {"1 2 3 1\n1 2 x 1\n", ":2: expected"}, {"1 2 nan 1\n", ":1: "}, {"", "no frames"}};
  int k = 0;
  for (const auto& [text, message] : cases) {
    const auto file = dir.write("a01_s01_e0" + std::to_string(++k) + "_skeleton3D.txt", text);
    try {
      read_msr_clip(file);
      ADD_FAILURE() << "no error for " << message;
    } catch (const SkeletonFileError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(read_msr_clip(dir.write("notes.txt", "1 2 3 1\n")), SkeletonFileError);
}

TEST(GestureFeatures, SameGestureAnywhereAndAnySizeGivesTheSameFeatures) {
  beckon::test::TempDir dir;
  const MsrClip here = read_msr_clip(dir.write("a01_s01_e01_skeleton3D.txt", clip_text(30)));
  const MsrClip there = read_msr_clip(dir.write("a01_s01_e02_skeleton3D.txt", clip_text(30, 0.7f, 1.3f)));
  const Sequence a = features(here.frames), b = features(there.frames);
  ASSERT_EQ(a.values().size(), b.values().size());
  for (std::size_t i = 0; i < a.values().size(); ++i) EXPECT_NEAR(a.values()[i], b.values()[i], 1e-3) << i;
  EXPECT_NEAR(dtw(a, b), 0.0, 1e-3);
}

TEST(GestureFeatures, UntrackedJointsKeepTheirLastGoodPosition) {
  std::vector<SkeletonFrame> frames(3);
  for (auto& f : frames)
    for (auto& j : f) j = {0, 0, 2, 1};
  frames[0][left_shoulder].x = -0.2f;
  frames[0][right_shoulder].x = 0.2f;
  frames[1] = frames[0];
  frames[2] = frames[0];
  frames[0][right_hand] = {0.4f, 0, 2, 1};
  frames[1][right_hand] = {99, 99, 99, 0};  // not tracked: a wild guess by the sensor
  frames[2][right_hand] = {0.4f, 0, 2, 1};
  FeatureOptions o;
  o.center = false;
  o.set = FeatureSet::hands;
  const Sequence s = features(frames, o);
  EXPECT_FLOAT_EQ(s.frame(1)[3], s.frame(0)[3]);  // right hand x held
  EXPECT_THROW(features({}), SkeletonFileError);
}

TEST(GestureFeatures, GapsAreInterpolatedAndUntrackedFramesDropped) {
  std::vector<SkeletonFrame> frames(5);
  for (auto& f : frames)
    for (auto& j : f) j = {2, 0, 0, 1};
  for (auto& f : frames) f[left_shoulder].y = 0.2f, f[right_shoulder].y = -0.2f;
  frames[0][right_hand] = {2, -0.4f, 0, 1};
  frames[1][right_hand] = {9, 9, 9, 0};   // confidence 0: not tracked, the position is meaningless
  frames[2][right_hand] = {0, 0, 0, 1};   // the Kinect's zeros for an untracked joint
  frames[3][right_hand] = {2, -0.4f, 0.6f, 1};
  for (auto& j : frames[4]) j = {0, 0, 0, 0};  // the body was lost for a frame: dropped
  FeatureOptions o;
  o.center = false;
  o.set = FeatureSet::hands;
  o.leg_weight = 0;
  const Sequence s = features(frames, o);
  ASSERT_EQ(s.length(), 4u);
  ASSERT_EQ(s.dims(), 6u);
  // Right hand z (value 5) over shoulder width 0.4: 0 ... 1.5, the gap filled on the line.
  EXPECT_NEAR(s.frame(1)[5], 0.5f, 1e-5);
  EXPECT_NEAR(s.frame(2)[5], 1.0f, 1e-5);
  EXPECT_NEAR(s.frame(3)[5], 1.5f, 1e-5);
  // Below min_confidence counts as missing too.
  frames[1][right_hand] = {2, -0.4f, 1.5f, 0.3f};
  EXPECT_NEAR(features(frames, o).frame(1)[5], 3.75f, 1e-5);
  o.min_confidence = 0.5f;
  EXPECT_NEAR(features(frames, o).frame(1)[5], 0.5f, 1e-5);
  std::vector<SkeletonFrame> lost(3);
  EXPECT_THROW(features(lost), SkeletonFileError);
}

TEST(GestureFeatures, TrunkMotionStaysUnlessTheOriginIsFollowed) {
  // Arms and legs fixed to a body that bobs up and down (jogging-like): a clip-fixed origin
  // keeps the motion, following the spine frame by frame removes it.
  std::vector<SkeletonFrame> frames(10);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    for (auto& j : frames[i]) j = {2, 0, 0.1f * static_cast<float>(i % 2), 1};
    frames[i][left_shoulder].y = 0.2f, frames[i][right_shoulder].y = -0.2f;
  }
  FeatureOptions o;
  EXPECT_EQ(features(frames, o).dims(), 30u);  // arms + knees and ankles
  EXPECT_NEAR(std::abs(features(frames, o).frame(0)[2]), 0.125f, 1e-5);
  o.follow_origin = true;
  EXPECT_NEAR(features(frames, o).frame(0)[2], 0.0f, 1e-6);
  // Legs carry leg_weight: the right ankle's z (value 29) moves half as much as a hand's.
  o.follow_origin = false;
  const Sequence s = features(frames, o);
  EXPECT_NEAR(std::abs(s.frame(0)[29]), 0.5f * std::abs(s.frame(0)[2]), 1e-5);
}

TEST(GestureFeatures, LeftAndRightAreNotMirrored) {
  beckon::test::TempDir dir;
  const MsrClip right = read_msr_clip(dir.write("a01_s01_e01_skeleton3D.txt", clip_text(30)));
  MsrClip left = right;
  for (auto& f : left.frames) std::swap(f[left_hand], f[right_hand]);
  EXPECT_GT(dtw(features(right.frames), features(left.frames)), 0.1);
}

TEST(GestureRecognition, SharedClipsLeaveOneSubjectOut) {
  const std::filesystem::path dir = std::filesystem::path(BECKON_SHARED_DATA_DIR) / "skeleton/msr-action3d";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "shared recordings " << dir << " are absent";
  std::vector<std::pair<MsrClip, Sequence>> clips;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const auto name = parse_msr_name(entry.path());
    if (!name || name->action > 8) continue;  // eight actions keep the test short
    try {
      MsrClip c = read_msr_clip(entry.path());
      Sequence s = features(c.frames);
      clips.emplace_back(std::move(c), std::move(s));
    } catch (const SkeletonFileError&) {
    }
  }
  ASSERT_GT(clips.size(), 80u);
  int right = 0, total = 0;
  for (const int held_out : {1, 5}) {
    std::vector<Template> db;
    for (const auto& [c, s] : clips)
      if (c.subject != held_out) db.push_back({std::to_string(c.action), s});
    for (const auto& [c, s] : clips)
      if (c.subject == held_out) {
        ++total;
        right += db[nearest(s, db).best].label == std::to_string(c.action) ? 1 : 0;
      }
  }
  // Measured: 40 of 48, 83 % (eight of twenty actions, two held-out subjects; chance is 12.5 %).
  EXPECT_GE(right, total * 70 / 100) << right << " of " << total;
}

}  // namespace
}  // namespace beckon::gesture
