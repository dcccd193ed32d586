// gesture.dtw's pieces below the bus: resting-pose segmentation (constructed streams and the
// shared recordings), the Skeleton bridge (NaN and missing joints), the template database file
// (round trip, broken files), and the recogniser's distribution and rejections.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "beckon/gesture/database.hpp"
#include "beckon/gesture/recognizer.hpp"
#include "beckon/gesture/segmenter.hpp"
#include "beckon/skeleton/bridge.hpp"
#include "test_util.hpp"

#ifndef BECKON_SHARED_DATA_DIR
#error "BECKON_SHARED_DATA_DIR must be defined"
#endif

namespace beckon::gesture {
namespace {
using namespace skeleton;

namespace fs = std::filesystem;
constexpr std::int64_t kFrameNs = 1'000'000'000 / 15;  // MSR Action3D's 15 frames per second

// A standing body (sensor frame: x ahead, y left, z up) whose right arm is raised `deg` degrees
// from straight down, sideways.
SkeletonFrame body(double right_deg, double left_deg = 0) {
  SkeletonFrame f{};
  for (auto& j : f) j = {2.5f, 0, 0, 1};
  const auto set = [&](MsrJoint j, float y, float z) { f[j] = {2.5f, y, z, 1}; };
  set(shoulder_center, 0, 1.4f);
  set(head, 0, 1.65f);
  set(spine, 0, 1.2f);
  set(hip_center, 0, 1.0f);
  set(left_hip, 0.1f, 0.98f);
  set(right_hip, -0.1f, 0.98f);
  set(left_shoulder, 0.18f, 1.38f);
  set(right_shoulder, -0.18f, 1.38f);
  const auto arm = [&](MsrJoint s, MsrJoint e, MsrJoint w, MsrJoint h, double deg, float side) {
    const double a = deg * std::numbers::pi / 180;
    const float dy = static_cast<float>(side * std::sin(a)), dz = static_cast<float>(-std::cos(a));
    const JointSample sh = f[s];
    f[e] = {sh.x, sh.y + 0.28f * dy, sh.z + 0.28f * dz, 1};
    f[w] = {sh.x, sh.y + 0.53f * dy, sh.z + 0.53f * dz, 1};
    f[h] = {sh.x, sh.y + 0.61f * dy, sh.z + 0.61f * dz, 1};
  };
  arm(right_shoulder, right_elbow, right_wrist, right_hand, right_deg, -1);
  arm(left_shoulder, left_elbow, left_wrist, left_hand, left_deg, +1);
  return f;
}

struct Fed {
  std::vector<SegmentEvent> events;
  std::vector<Segment> segments;
};

// Feeds `frames` frames of the arm at each angle of the schedule (degrees, frames).
Fed feed(RestSegmenter& s, const std::vector<std::pair<double, int>>& schedule, std::int64_t& t) {
  Fed out;
  for (const auto& [deg, frames] : schedule)
    for (int i = 0; i < frames; ++i) {
      const SegmentEvent e = s.push(body(deg), t);
      t += kFrameNs;
      if (e == SegmentEvent::none) continue;
      out.events.push_back(e);
      if (e == SegmentEvent::finished) out.segments.push_back(s.take());
    }
  return out;
}

TEST(RestingPose, ArmsAlongTheBodyRestAndARaisedArmDoesNot) {
  EXPECT_EQ(is_resting(body(0)), std::optional<bool>(true));
  EXPECT_EQ(is_resting(body(25)), std::optional<bool>(true));  // within the default 30 degrees
  EXPECT_EQ(is_resting(body(35)), std::optional<bool>(false));
  EXPECT_EQ(is_resting(body(0, 90)), std::optional<bool>(false));
  SkeletonFrame lost = body(0);
  lost[right_hand].confidence = 0;
  lost[right_wrist].confidence = 0;
  EXPECT_EQ(is_resting(lost), std::nullopt);  // the right arm cannot be seen
  lost[left_hand] = {NAN, 0, 0, 1};
  lost[left_wrist] = {NAN, 0, 0, 1};
  EXPECT_EQ(is_resting(lost), std::nullopt);
  SkeletonFrame raised = body(90);
  raised[left_hand].confidence = 0;
  raised[left_wrist].confidence = 0;
  EXPECT_EQ(is_resting(raised), std::optional<bool>(false));  // one raised arm is enough
}

TEST(RestSegmenter, OneGestureBetweenTwoRests) {
  RestSegmenter s;
  std::int64_t t = 0;
  const Fed fed = feed(s, {{0, 10}, {60, 5}, {120, 10}, {60, 5}, {0, 10}}, t);
  ASSERT_EQ(fed.events, (std::vector<SegmentEvent>{SegmentEvent::started, SegmentEvent::finished}));
  const Segment& seg = fed.segments[0];
  // 20 moving frames, 3 of pre-roll (0.2 s at 15 Hz) before, and the 4 resting frames it took to
  // be sure of the rest (0.2 s) after.
  EXPECT_EQ(seg.frames.size(), 20u + 4u + 4u);
  EXPECT_EQ(seg.start_ns, 6 * kFrameNs);
  EXPECT_EQ(seg.end_ns, 33 * kFrameNs);
  EXPECT_NEAR(s.last_duration_s(), 20.0 / 15, 1e-6);
}

TEST(RestSegmenter, DurationsOutsideTheLimitsAndATimeoutAreReported) {
  SegmenterOptions o;
  o.min_duration_s = 0.5;
  o.max_duration_s = 3;
  o.timeout_s = 5;
  RestSegmenter s(o);
  std::int64_t t = 0;
  // A twitch of 4 frames, a 4 s movement, then 6 s without rest, then a good one.
  const Fed fed = feed(s, {{0, 10}, {90, 4}, {0, 10}, {90, 60}, {0, 10}, {90, 90}, {0, 10}, {90, 20}, {0, 10}}, t);
  EXPECT_EQ(fed.events, (std::vector<SegmentEvent>{SegmentEvent::started, SegmentEvent::too_short,
                                                   SegmentEvent::started, SegmentEvent::too_long,
                                                   SegmentEvent::started, SegmentEvent::timed_out,
                                                   SegmentEvent::started, SegmentEvent::finished}));
  ASSERT_EQ(fed.segments.size(), 1u);
  EXPECT_NEAR(s.last_duration_s(), 20.0 / 15, 1e-6);
}

TEST(RestSegmenter, UntrackedFramesNeitherStartNorEndAGesture) {
  RestSegmenter s;
  std::int64_t t = 0;
  feed(s, {{0, 10}}, t);
  SkeletonFrame lost = body(0);
  for (auto& j : lost) j.confidence = 0;
  for (int i = 0; i < 20; ++i, t += kFrameNs) EXPECT_EQ(s.push(lost, t), SegmentEvent::none);
  EXPECT_FALSE(s.moving());
  const Fed fed = feed(s, {{90, 10}}, t);
  EXPECT_EQ(fed.events, (std::vector<SegmentEvent>{SegmentEvent::started}));
  for (int i = 0; i < 20; ++i, t += kFrameNs) EXPECT_EQ(s.push(lost, t), SegmentEvent::none);
  EXPECT_TRUE(s.moving());  // still in the gesture: the lost frames said nothing
  // Time going back (a clip replayed again) starts over: waiting for rest.
  t = 0;
  EXPECT_EQ(s.push(body(90), t), SegmentEvent::none);
  EXPECT_FALSE(s.moving());
}

// The shared recordings: arm gestures of one subject played back to back, the last frame held
// for a second between clips (as skeleton.file does). Every clip yields a gesture inside it.
TEST(RestSegmenter, FindsTheGesturesInRecordedClips) {
  const fs::path dir = fs::path(BECKON_SHARED_DATA_DIR) / "skeleton" / "msr-action3d";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no shared data at " << dir;
  RestSegmenter s;
  std::int64_t t = 0;
  int clips = 0, found = 0, outside = 0;
  for (int action : {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}) {
    char name[64];
    std::snprintf(name, sizeof name, "a%02d_s01_e01_skeleton3D.txt", action);
    if (!fs::exists(dir / name)) continue;
    const MsrClip clip = read_msr_clip(dir / name);
    ++clips;
    const std::int64_t clip_start = t;
    std::vector<Segment> segments;
    const auto push = [&](const SkeletonFrame& f) {
      if (s.push(f, t) == SegmentEvent::finished) segments.push_back(s.take());
      t += kFrameNs;
    };
    for (const SkeletonFrame& f : clip.frames) push(f);
    const std::int64_t clip_end = t;
    for (int i = 0; i < 15; ++i) push(clip.frames.back());
    found += segments.empty() ? 0 : 1;
    // A segment starts with 0.2 s (and a frame) of resting frames from before the movement.
    for (const Segment& seg : segments)
      if (seg.start_ns < clip_start - 300'000'000 || seg.start_ns > clip_end) {
        ++outside;
        ADD_FAILURE() << name << ": a segment from " << seg.start_ns * 1e-9 << " s to " << seg.end_ns * 1e-9
                      << " s, the clip runs from " << clip_start * 1e-9 << " to " << clip_end * 1e-9 << " s";
      }
  }
  ASSERT_GT(clips, 0);
  EXPECT_EQ(found, clips);
  EXPECT_EQ(outside, 0);
}

TEST(SkeletonBridge, NanAndMissingJointsBecomeUntrackedAndRos4hriJointsFillIn) {
  Sample<beckon_msg_Skeleton> msg;
  skeleton::assign_joints(*msg, {"left_shoulder", "right_shoulder", "left_wrist", "right_wrist", "left_hip", "right_hip", "nose"},
                          {{2, 0.2, 1.4, 1}, {2, -0.2, 1.4, 1}, {2, 0.3, 0.9, 0.8}, {NAN, 0, 0, 1}, {2, 0.1, 1, 1},
                           {2, -0.1, 1, 1}, {2, 0, 1.6, 0.9}});
  const SkeletonFrame f = frame_of(*msg);
  EXPECT_EQ(f[right_wrist].confidence, 0);  // NaN: untracked, never a number
  EXPECT_EQ(f[right_hand].confidence, 0);
  EXPECT_FLOAT_EQ(f[left_hand].y, 0.3f);  // the wrist stands in for the hand
  EXPECT_FLOAT_EQ(f[hip_center].z, 1.0f);
  EXPECT_FLOAT_EQ(f[shoulder_center].z, 1.4f);
  EXPECT_FLOAT_EQ(f[spine].z, 1.2f);
  EXPECT_FLOAT_EQ(f[head].z, 1.6f);
  EXPECT_EQ(f[left_knee].confidence, 0);
  for (const JointSample& j : f) EXPECT_TRUE(std::isfinite(j.x) && std::isfinite(j.y) && std::isfinite(j.z));
}

// Three classes of constructed gestures, a few performances each.
std::vector<Template> constructed_templates(const FeatureOptions& o, int per_class) {
  std::vector<Template> out;
  for (int k = 0; k < per_class; ++k) {
    const int frames = 20 + 4 * k;
    for (const auto& [label, right, left] : {std::tuple{"right", 1.0, 0.0}, std::tuple{"left", 0.0, 1.0},
                                             std::tuple{"both", 1.0, 1.0}}) {
      std::vector<SkeletonFrame> clip;
      for (int i = 0; i < frames; ++i) {
        const double a = (100 + 5 * k) * std::sin(std::numbers::pi * i / (frames - 1));
        clip.push_back(body(right * a, left * a));
      }
      out.push_back({label, features(clip, o)});
    }
  }
  return out;
}

// Each "person" repeats a gesture almost exactly, and people differ: the threshold for a new
// person must come from the other people's templates, not from a person's own repetitions.
TEST(TemplateDatabase, TheRejectDistanceForNewPeopleComparesAcrossSubjects) {
  const FeatureOptions o;
  std::vector<Template> templates;
  std::vector<int> subjects;
  for (int person = 1; person <= 3; ++person)
    for (int repetition = 0; repetition < 2; ++repetition)
      for (const auto& [label, right, left] : {std::tuple{"right", 1.0, 0.0}, std::tuple{"left", 0.0, 1.0}}) {
        std::vector<SkeletonFrame> clip;
        const int frames = 20 + 6 * person;  // people differ in speed...
        for (int i = 0; i < frames; ++i) {
          const double a = (80 + 20 * person + 0.5 * repetition) * std::sin(std::numbers::pi * i / (frames - 1));
          clip.push_back(body(right * a, left * a));  // ...and size; a repetition barely at all
        }
        templates.push_back({label, features(clip, o)});
        subjects.push_back(person);
      }
  const double own = suggested_reject_distance(templates, {});
  const double others = suggested_reject_distance(templates, subjects, {});
  EXPECT_GT(others, 3 * own) << own << " " << others;
  // Unknown subjects (0) or a single subject: the plain leave-one-out threshold.
  EXPECT_DOUBLE_EQ(suggested_reject_distance(templates, std::vector<int>(templates.size(), 0), {}), own);
  EXPECT_DOUBLE_EQ(suggested_reject_distance(templates, std::vector<int>(templates.size(), 2), {}), own);
}

TEST(TemplateDatabase, SavesAndLoadsBitIdentically) {
  test::TempDir dir;
  TemplateDatabase db;
  db.features.leg_weight = 0.25f;
  db.features.follow_origin = true;
  db.templates = constructed_templates(db.features, 3);
  for (std::size_t i = 0; i < db.templates.size(); ++i) db.info.push_back({"clip" + std::to_string(i), int(i % 2)});
  db.reject_distance = suggested_reject_distance(db.templates, {});
  EXPECT_GT(db.reject_distance, 0);
  db.created_by = "unit test";
  const fs::path file = dir.path() / "db.json";
  save_database(db, file);
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_EQ(e.path(), file);  // no temporary left
  const TemplateDatabase back = load_database(file);
  ASSERT_EQ(back.templates.size(), db.templates.size());
  for (std::size_t i = 0; i < db.templates.size(); ++i) {
    EXPECT_EQ(back.templates[i].label, db.templates[i].label);
    EXPECT_EQ(back.templates[i].sequence.values(), db.templates[i].sequence.values());  // exact floats
    EXPECT_EQ(back.info[i].source, db.info[i].source);
  }
  EXPECT_EQ(back.reject_distance, db.reject_distance);
  EXPECT_EQ(back.features.leg_weight, 0.25f);
  EXPECT_TRUE(back.features.follow_origin);
  EXPECT_EQ(back.created_by, "unit test");
}

TEST(TemplateDatabase, BrokenFilesAreRefusedNamingTheFileAndTheProblem) {
  test::TempDir dir;
  TemplateDatabase db;
  db.templates = constructed_templates(db.features, 1);
  save_database(db, dir.path() / "good.json");
  std::ifstream in(dir.path() / "good.json");
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {good.substr(0, good.size() / 2), "not a gesture database (JSON"},
      {R"({"format":"something-else","version":1})", "\"format\" must be"},
      {replaced("\"version\":1", "\"version\":2"), "database version 2"},
      {replaced("\"frames\":", "\"frames\":1"), "template 0: has"},
      {replaced("\"reject_distance\":0.0", "\"reject_distance\":-1"), "reject_distance must be"},
      {replaced("\"set\":\"arms\"", "\"set\":\"toes\""), "feature set must be"},
      {R"({"format":"beckon-gesture-templates","version":1,"features":{"set":"arms","origin":"spine","follow_origin":false,"leg_weight":0.5,"min_confidence":0,"velocity_weight":0,"center":true},"reject_distance":0,"templates":[]})",
       "holds no templates"},
  };
  int k = 0;
  for (const auto& [text, message] : cases) {
    const fs::path file = dir.write("bad" + std::to_string(++k) + ".json", text);
    try {
      load_database(file);
      ADD_FAILURE() << "no error for " << message;
    } catch (const DatabaseError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(load_database(dir.path() / "missing.json"), DatabaseError);
}

TEST(Recognizer, DistributionCoversEveryClassAndTheNearestWins) {
  TemplateDatabase db;
  db.templates = constructed_templates(db.features, 3);
  const Recognizer r(db, {});
  std::vector<SkeletonFrame> query;
  for (int i = 0; i < 26; ++i) query.push_back(body(0, 108 * std::sin(std::numbers::pi * i / 25)));
  const Recognition got = r.recognize(query);
  EXPECT_FALSE(got.rejected) << got.reason;
  EXPECT_EQ(got.label, "left");
  ASSERT_EQ(got.distribution.size(), 3u);
  double total = 0;
  for (std::size_t i = 0; i < got.distribution.size(); ++i) {
    total += got.distribution[i].probability;
    if (i > 0) {
      EXPECT_LE(got.distribution[i].probability, got.distribution[i - 1].probability);
    }
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_EQ(got.distribution[0].label, "left");
  EXPECT_DOUBLE_EQ(got.confidence, got.distribution[0].probability);
  // The nearest template really is of that class and at that distance (brute force).
  double best = kInfinity;
  std::string best_label;
  const Sequence q = features(query, db.features);
  for (const Template& t : db.templates)
    if (const double d = dtw(q, t.sequence); d < best) best = d, best_label = t.label;
  EXPECT_EQ(best_label, "left");
  EXPECT_DOUBLE_EQ(got.distance, best);
}

TEST(Recognizer, FarAmbiguousAndUnusableSegmentsAreRejectedWithTheReason) {
  TemplateDatabase db;
  db.templates = constructed_templates(db.features, 3);
  db.reject_distance = 1e-6;  // nothing is that close
  std::vector<SkeletonFrame> query;
  for (int i = 0; i < 26; ++i) query.push_back(body(108 * std::sin(std::numbers::pi * i / 25)));
  const Recognition far = Recognizer(db, {}).recognize(query);
  EXPECT_TRUE(far.rejected);
  EXPECT_EQ(far.label, "");  // the search stopped looking beyond the rejection distance
  EXPECT_NE(far.reason.find("no template within reject_distance"), std::string::npos) << far.reason;
  // Just below the nearest distance: it is found, exactly, and rejected by distance.
  const Sequence q = features(query, db.features);
  double best = kInfinity;
  for (const Template& t : db.templates) best = std::min(best, dtw(q, t.sequence));
  db.reject_distance = best * 0.9;
  const Recognition near = Recognizer(db, {}).recognize(query);
  EXPECT_TRUE(near.rejected);
  EXPECT_EQ(near.label, "right");  // still says what was nearest, for logs
  EXPECT_DOUBLE_EQ(near.distance, best);
  EXPECT_NE(near.reason.find("beyond reject_distance"), std::string::npos) << near.reason;

  // Two classes with the same templates: an even split, below min_confidence 0.6.
  TemplateDatabase twins;
  for (const Template& t : constructed_templates(twins.features, 1))
    if (t.label == "right") {
      twins.templates.push_back({"right", t.sequence});
      twins.templates.push_back({"also_right", t.sequence});
    }
  RecognizerOptions o;
  o.min_confidence = 0.6;
  const Recognition split = Recognizer(twins, o).recognize(query);
  EXPECT_TRUE(split.rejected);
  EXPECT_NEAR(split.confidence, 0.5, 1e-9);
  EXPECT_NE(split.reason.find("ambiguous"), std::string::npos) << split.reason;

  const Recognizer any(db, {});
  const Recognition empty = any.recognize(std::vector<SkeletonFrame>{});
  EXPECT_TRUE(empty.rejected);
  EXPECT_NE(empty.reason.find("unusable segment"), std::string::npos) << empty.reason;
  std::vector<SkeletonFrame> untracked(30, SkeletonFrame{});  // every joint confidence 0
  EXPECT_TRUE(any.recognize(untracked).rejected);
  // A ten-minute segment is refused by the plugin's max_duration before it gets here; here it
  // is merely slow, and still exact: 9000 frames against 9 templates.
  std::vector<SkeletonFrame> long_clip;
  for (int i = 0; i < 9000; ++i) long_clip.push_back(body(90 + 30 * std::sin(i * 0.15)));
  const Recognition slow = Recognizer(db, RecognizerOptions{.reject_distance = 0}).recognize(long_clip);
  EXPECT_FALSE(slow.label.empty());
  EXPECT_TRUE(std::isfinite(slow.distance));
}

}  // namespace
}  // namespace beckon::gesture
