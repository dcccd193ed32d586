// lib/handpose on constructed clouds: the crop, the clusters, the nearest cluster, the VFH, the
// k-NN vote and its rejection, the database and dataset files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "beckon/handpose/classifier.hpp"
#include "beckon/handpose/dataset.hpp"
#include "beckon/handpose/extract.hpp"

namespace hp = beckon::handpose;
using beckon::geometry::OrganisedCloud;
using beckon::geometry::Point3f;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A frame of NaN (nothing seen) with room to draw into.
OrganisedCloud empty_frame(std::uint32_t w = 64, std::uint32_t h = 48) {
  return {w, h, std::vector<Point3f>(std::size_t(w) * h, Point3f{kNaN, kNaN, kNaN})};
}

// A square patch of points facing the sensor (x = depth) at `depth`, centred on (y, z), spacing s.
void draw_patch(OrganisedCloud& c, std::size_t& next, float depth, float y, float z, int n,
                float s) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      ASSERT_LT(next, c.points.size());
      c.points[next++] = {depth, y + (i - n / 2) * s, z + (j - n / 2) * s};
    }
}

// Points on a sphere's front half (towards the sensor at the origin).
void draw_ball(OrganisedCloud& c, std::size_t& next, Point3f centre, float r, int n) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float th = float(M_PI) * (0.5f + float(i) / float(n - 1));  // facing -x
      const float ph = float(M_PI) * (float(j) / float(n - 1) - 0.5f);
      ASSERT_LT(next, c.points.size());
      c.points[next++] = {centre.x + r * std::cos(th) * std::cos(ph),
                          centre.y + r * std::sin(th) * std::cos(ph), centre.z + r * std::sin(ph)};
    }
}

hp::Descriptor bump(std::size_t bin, float height = 100) {
  hp::Descriptor d(hp::kVfhBins, 0.0f);
  d[bin] = height;
  d[bin + 1] = height / 2;
  return d;
}

}  // namespace

TEST(HandposeCrop, KdTreeAndScanFindTheSamePointsAndNeverNaN) {
  OrganisedCloud c = empty_frame();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (std::size_t i = 0; i < c.points.size(); ++i)
    if (i % 5) c.points[i] = {1.5f + u(rng), u(rng), u(rng)};  // every fifth stays NaN
  const Point3f joint{1.5f, 0.1f, -0.1f};
  const auto by_scan = hp::crop(c, joint, 0.24, hp::CropMethod::scan);
  const auto by_tree = hp::crop(c, joint, 0.24, hp::CropMethod::kdtree);
  ASSERT_GT(by_scan.size(), 50u);
  EXPECT_EQ(by_scan, by_tree);
  for (const Point3f& p : by_scan) {
    EXPECT_TRUE(beckon::geometry::finite(p));
    EXPECT_LE(std::hypot(p.x - joint.x, p.y - joint.y, p.z - joint.z), 0.24 + 1e-6);
  }
}

TEST(HandposeCrop, ANonFiniteJointOrAWrongSizeIsHandled) {
  OrganisedCloud c = empty_frame();
  c.points[0] = {1, 0, 0};
  EXPECT_TRUE(hp::crop(c, {kNaN, 0, 0}, 0.24).empty());
  c.points.pop_back();
  EXPECT_THROW(hp::crop(c, {1, 0, 0}, 0.24), std::invalid_argument);
}

TEST(HandposeCluster, ToleranceSplitsAndSizeLimitsFilter) {
  OrganisedCloud c = empty_frame();
  std::size_t next = 0;
  draw_patch(c, next, 1.0f, 0.0f, 0.0f, 12, 0.01f);   // 144 points, 1 cm apart
  draw_patch(c, next, 1.0f, 0.25f, 0.0f, 15, 0.01f);  // 225 points, 14 cm gap from the first
  draw_patch(c, next, 1.0f, -0.3f, 0.0f, 5, 0.01f);   // 25 points: below 100
  std::vector<Point3f> pts(c.points.begin(), c.points.begin() + static_cast<long>(next));
  const auto clusters = hp::euclidean_clusters(pts, 0.03, 100, 30000);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].size(), 225u);  // largest first
  EXPECT_EQ(clusters[1].size(), 144u);
  EXPECT_EQ(hp::euclidean_clusters(pts, 0.03, 100, 200).size(), 1u);  // the 225 is too big
  // At a 15 cm tolerance everything joins (gaps are 14 cm and 13 cm).
  EXPECT_EQ(hp::euclidean_clusters(pts, 0.15, 100, 30000).size(), 1u);
}

TEST(HandposeExtract, TheClusterNearestTheJointWinsOverALargerOneBehind) {
  OrganisedCloud c = empty_frame(128, 96);
  std::size_t next = 0;
  draw_patch(c, next, 1.60f, 0.0f, 0.0f, 40, 0.008f);    // a chest: 1600 points, 20 cm behind
  draw_ball(c, next, {1.40f, 0.05f, 0.05f}, 0.04f, 20);  // the hand: 400 points
  const auto hand = hp::extract_hand(c, {1.41f, 0.05f, 0.05f});
  ASSERT_TRUE(hand.found()) << hand.reason;
  EXPECT_EQ(hand.clusters, 2u);
  EXPECT_EQ(hand.points.size(), 400u);
  for (const Point3f& p : hand.points) EXPECT_LT(p.x, 1.45f);
  // Same with the seed's k-d tree crop.
  const auto by_tree =
      hp::extract_hand(c, Point3f{1.41f, 0.05f, 0.05f}, {}, hp::CropMethod::kdtree);
  EXPECT_EQ(by_tree.points.size(), 400u);
}

TEST(HandposeExtract, NoHandIsAReasonNotAnException) {
  OrganisedCloud c = empty_frame();
  EXPECT_EQ(hp::extract_hand(c, {1, 0, 0}).reason,
            "0 points within 24 cm of the hand joint (fewer than 100)");
  EXPECT_FALSE(hp::extract_hand(c, {kNaN, 0, 0}).found());
  std::size_t next = 0;
  draw_patch(c, next, 1.0f, 0.0f, 0.0f, 12, 0.01f);
  EXPECT_TRUE(hp::extract_hand(c, {1, 0, 0}).found());
  // The same patch far from the joint: the cloud without the hand.
  EXPECT_FALSE(hp::extract_hand(c, {1, 1.0f, 0}).found());
  // Points scattered 5 cm apart: no cluster, though enough points are near.
  OrganisedCloud sparse = empty_frame();
  for (int i = 0; i < 150; ++i)
    sparse.points[std::size_t(i)] = {1.0f + 0.05f * float(i % 5), 0.05f * float((i / 5) % 5) - 0.1f,
                                     0.05f * float(i / 25) - 0.1f};
  const auto none = hp::extract_hand(sparse, Point3f{1.1f, 0, 0}, {.crop_radius_m = 0.5});
  EXPECT_FALSE(none.found());
  EXPECT_NE(none.reason.find("no cluster"), std::string::npos) << none.reason;
}

TEST(HandposeExtract, VoxelGridThinsTheHand) {
  OrganisedCloud c = empty_frame(128, 96);
  std::size_t next = 0;
  draw_patch(c, next, 1.0f, 0.0f, 0.0f, 40, 0.002f);  // 1600 points 2 mm apart
  const auto full = hp::extract_hand(c, {1, 0, 0});
  const auto thin = hp::extract_hand(c, Point3f{1, 0, 0}, {.voxel_m = 0.01});
  ASSERT_TRUE(full.found());
  ASSERT_TRUE(thin.found());
  EXPECT_EQ(full.points.size(), 1600u);
  EXPECT_LT(thin.points.size(), 100u);
}

TEST(HandposeExtract, TheWristCutDropsTheForearm) {
  OrganisedCloud c = empty_frame(128, 96);
  std::size_t next = 0;
  draw_patch(c, next, 1.0f, 0.0f, 0.10f, 10, 0.008f);  // the hand: 100 points around z = 0.10
  for (int i = 0; i < 60; ++i)
    c.points[next++] = {1.0f, 0.0f, 0.045f - 0.003f * float(i)};  // forearm below the wrist
  const hp::ArmJoints arm{
      {1.0f, 0.0f, 0.08f}, Point3f{1.0f, 0.0f, 0.05f}, Point3f{1.0f, 0.0f, -0.2f}};
  hp::ExtractionOptions o;
  o.min_cluster_points = 50;
  const auto whole = hp::extract_hand(c, arm, o);
  o.wrist_cut = true;
  const auto cut = hp::extract_hand(c, arm, o);
  ASSERT_TRUE(whole.found() && cut.found()) << whole.reason << cut.reason;
  EXPECT_EQ(whole.points.size(), 160u);
  EXPECT_EQ(cut.points.size(), 100u);
  for (const Point3f& p : cut.points) EXPECT_GE(p.z, 0.05f);
  // Without an elbow there is no forearm direction: the hand stays whole.
  const auto no_elbow = hp::extract_hand(c, hp::ArmJoints{arm.hand, arm.wrist, std::nullopt}, o);
  EXPECT_EQ(no_elbow.points.size(), 160u);
  // A wrist joint past nearly the whole cluster leaves a handful: no hand, and why.
  const hp::ArmJoints past{{1.0f, 0.0f, 0.08f}, Point3f{1.0f, 0.0f, 0.1395f}, Point3f{1.0f, 0.0f, -0.2f}};
  const auto sliver = hp::extract_hand(c, past, o);
  EXPECT_FALSE(sliver.found());
  EXPECT_NE(sliver.reason.find("points beyond the wrist"), std::string::npos) << sliver.reason;
}

// PCL's ESF samples triangles until it has 20000: on a few points, or points on a line, it would
// never return (a live stream hung on a 3-point hand). Both are refused instead.
TEST(HandposeEsf, TooFewPointsOrALineAreRefusedNotHungOn) {
  std::vector<Point3f> few;
  for (int i = 0; i < 5; ++i) few.push_back({1.0f, 0.01f * float(i), 0.02f * float(i % 2)});
  EXPECT_THROW(hp::esf(few), std::invalid_argument);
  std::vector<Point3f> line;
  for (int i = 0; i < 200; ++i) line.push_back({1.0f + 0.001f * float(i), 0.002f * float(i), -0.001f * float(i)});
  try {
    hp::esf(line);
    ADD_FAILURE() << "a line was described";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("one line"), std::string::npos) << e.what();
  }
}

TEST(HandposeEsf, RotationLeavesItAlmostUnchangedAndShapesDiffer) {
  OrganisedCloud c = empty_frame(128, 96);
  std::size_t next = 0;
  draw_ball(c, next, {1.0f, 0.0f, 0.0f}, 0.05f, 30);
  std::vector<Point3f> ball(c.points.begin(), c.points.begin() + static_cast<long>(next));
  next = 0;
  draw_patch(c, next, 1.0f, 0.0f, 0.0f, 30, 0.004f);
  std::vector<Point3f> flat(c.points.begin(), c.points.begin() + static_cast<long>(next));
  std::vector<Point3f> turned = flat;  // the patch turned 90 degrees in its plane
  for (Point3f& p : turned) p = {p.x, -p.z, p.y};
  const auto d_ball = hp::esf(ball), d_flat = hp::esf(flat), d_turned = hp::esf(turned);
  ASSERT_EQ(d_flat.size(), hp::kEsfBins);
  EXPECT_LT(hp::distance(hp::Distance::l1, d_flat, d_turned),
            0.5 * hp::distance(hp::Distance::l1, d_flat, d_ball));
  EXPECT_THROW(hp::esf({{1, 0, 0}}), std::invalid_argument);
  hp::ExtractionOptions o;
  o.descriptor = hp::DescriptorKind::esf;
  EXPECT_EQ(hp::describe(flat, o).size(), hp::kEsfBins);
  o.descriptor = hp::DescriptorKind::vfh;
  EXPECT_EQ(hp::describe(flat, o).size(), hp::kVfhBins);
}

TEST(HandposeVfh, ShapesDifferAndTheSameShapeMatchesItself) {
  OrganisedCloud c = empty_frame(128, 96);
  std::size_t next = 0;
  draw_patch(c, next, 1.0f, 0.0f, 0.0f, 30, 0.004f);
  std::vector<Point3f> flat(c.points.begin(), c.points.begin() + static_cast<long>(next));
  next = 0;
  draw_ball(c, next, {1.0f, 0.0f, 0.0f}, 0.05f, 30);
  std::vector<Point3f> ball(c.points.begin(), c.points.begin() + static_cast<long>(next));
  std::vector<Point3f> ball_moved = ball;
  for (Point3f& p : ball_moved) p.y += 0.01f;  // 1 cm aside: almost the same view

  const auto d_flat = hp::vfh(flat, 0.03);
  const auto d_ball = hp::vfh(ball, 0.03);
  const auto d_moved = hp::vfh(ball_moved, 0.03);
  for (const float v : d_ball) EXPECT_TRUE(std::isfinite(v));
  for (const auto d : {hp::Distance::l1, hp::Distance::chi_square}) {
    EXPECT_LT(hp::distance(d, d_ball, d_moved), 0.25 * hp::distance(d, d_ball, d_flat))
        << hp::to_string(d);
    EXPECT_EQ(hp::distance(d, d_ball, d_ball), 0);
  }
  EXPECT_THROW(hp::vfh({{1, 0, 0}, {1, 0.5f, 0}}, 0.03), std::invalid_argument);
}

TEST(HandposeVote, DistanceWeightedKnnWithConfidenceAndRejection) {
  hp::Database db;
  for (int i = 0; i < 6; ++i)
    db.models.push_back({"five", "p" + std::to_string(i), bump(10, 100 + float(i))});
  for (int i = 0; i < 6; ++i)
    db.models.push_back({"one", "p" + std::to_string(i), bump(200, 100 + float(i))});
  db.distance = hp::Distance::l1;
  const hp::Classifier knn(db, {.k = 10});
  const auto v = knn.classify(bump(10, 103));
  EXPECT_EQ(v.label, "five");
  EXPECT_FALSE(v.rejected);
  // Six "five" at distances 0..4.5 and four "one" far away: the near ones dominate the weight.
  EXPECT_GT(v.confidence, 0.95);
  ASSERT_EQ(v.distribution.size(), 2u);
  EXPECT_EQ(v.distribution[1].first, "one");
  EXPECT_NEAR(v.distribution[0].second + v.distribution[1].second, 1.0, 1e-9);
  // Between the two: shares near a half.
  hp::Descriptor mid(hp::kVfhBins, 0.0f);
  mid[10] = 50, mid[11] = 25, mid[200] = 50, mid[201] = 25;
  EXPECT_LT(knn.classify(mid).confidence, 0.7);

  db.reject_distance = 20;
  const hp::Classifier strict(db, {.k = 10});
  EXPECT_FALSE(strict.classify(bump(10, 110)).rejected);  // 10 * 1.5 = 15 from the nearest
  const auto far = strict.classify(bump(100));
  EXPECT_TRUE(far.rejected);
  EXPECT_TRUE(far.label.empty());
  EXPECT_NE(far.reason.find("nearest model"), std::string::npos);
  hp::Descriptor bad(hp::kVfhBins, 0.0f);
  bad[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(knn.classify(bad).rejected);
}

TEST(HandposeVote, TheKdTreeFindsWhatBruteForceFinds) {
  std::mt19937 rng(3);
  std::gamma_distribution<float> g(0.5f, 4.0f);
  hp::Database db;
  const std::vector<std::string> labels{"closed", "one", "victory", "five"};
  for (int i = 0; i < 400; ++i) {
    hp::Descriptor d(hp::kVfhBins, 0.0f);
    const std::size_t centre = 30 + 60 * std::size_t(i % 4);
    for (std::size_t b = 0; b < hp::kVfhBins; ++b)
      d[b] = g(rng) * (b > centre - 10 && b < centre + 10 ? 5.0f : 1.0f);
    db.models.push_back({labels[std::size_t(i % 4)], "p" + std::to_string(i / 40), d});
  }
  for (const auto dist : {hp::Distance::l1, hp::Distance::chi_square}) {
    db.distance = dist;
    const hp::Classifier exact(db, {.k = 10, .index = hp::Index::brute_force});
    const hp::Classifier tree(db, {.k = 10, .index = hp::Index::kdtree, .kdtree_checks = 4096});
    int same = 0;
    for (int q = 0; q < 40; ++q) {
      const auto& query = db.models[std::size_t(q * 10 + 1)].vfh;
      same += exact.classify(query).label == tree.classify(query).label;
      EXPECT_EQ(exact.classify(query).nearest, 0.0);
    }
    EXPECT_GE(same, 38) << hp::to_string(dist);
  }
}

TEST(HandposeDatabase, SavedAndLoadedAndMalformedFilesNamed) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("handpose-db-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  hp::Database db;
  db.extraction.voxel_m = 0.005;
  db.distance = hp::Distance::l1;
  db.reject_distance = 42.5;
  db.models = {{"five", "anna", bump(4)}, {"one", "ben", bump(40)}};
  db.save(dir / "db.json");
  const auto back = hp::Database::load(dir / "db.json");
  EXPECT_EQ(back.extraction, db.extraction);
  EXPECT_EQ(back.distance, hp::Distance::l1);
  EXPECT_EQ(back.reject_distance, 42.5);
  ASSERT_EQ(back.models.size(), 2u);
  EXPECT_EQ(back.models[1].vfh, db.models[1].vfh);
  EXPECT_EQ(back.labels(), (std::vector<std::string>{"five", "one"}));

  std::ofstream(dir / "bad.json") << R"({"format":"beckon-handpose","version":1,"models":[]})";
  try {
    hp::Database::load(dir / "bad.json");
    FAIL() << "a database without extraction options loaded";
  } catch (const hp::DatabaseError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "other.json") << R"({"format":"something"})";
  EXPECT_THROW(hp::Database::load(dir / "other.json"), hp::DatabaseError);
  EXPECT_THROW(hp::Database::load(dir / "missing.json"), hp::DatabaseError);
  std::filesystem::remove_all(dir);
}

TEST(HandposeDataset, IndexAndPcdRoundTripAndBadLinesNamed) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("handpose-ds-" + std::to_string(::getpid()));
  hp::Dataset ds{dir, {}};
  ds.clouds.push_back({"a/000.pcd",
                       "five",
                       beckon::pointing::Side::left,
                       "anna",
                       {1.5f, 0.25f, -0.125f},
                       beckon::pointing::Zone::neck_to_hips,
                       Point3f{1.5f, 0.2f, -0.2f},
                       Point3f{1.6f, 0.2f, -0.4f}});
  ds.save_index();
  OrganisedCloud c = empty_frame(8, 6);
  c.points[3] = {1.25f, -0.5f, 0.75f};
  hp::save_pcd(ds.path_of(ds.clouds[0]), c);
  const auto back = hp::Dataset::load(dir);
  ASSERT_EQ(back.clouds.size(), 1u);
  EXPECT_EQ(back.clouds[0].label, "five");
  EXPECT_EQ(back.clouds[0].hand, beckon::pointing::Side::left);
  EXPECT_EQ(back.clouds[0].joint, (Point3f{1.5f, 0.25f, -0.125f}));
  EXPECT_EQ(back.clouds[0].zone, beckon::pointing::Zone::neck_to_hips);
  ASSERT_TRUE(back.clouds[0].elbow.has_value());
  EXPECT_EQ(*back.clouds[0].elbow, (Point3f{1.6f, 0.2f, -0.4f}));
  const auto cloud = hp::load_pcd(back.path_of(back.clouds[0]));
  EXPECT_EQ(cloud.width, 8u);
  EXPECT_EQ(cloud.height, 6u);
  EXPECT_EQ(cloud.points[3], c.points[3]);
  EXPECT_TRUE(std::isnan(cloud.points[4].x));

  std::ofstream(dir / "index.tsv", std::ios::app)
      << "b.pcd\tone\tmiddle\tben\t1\t2\t3\tneck_to_hips\n";
  try {
    hp::Dataset::load(dir);
    FAIL() << "a bad hand loaded";
  } catch (const hp::DatasetError& e) {
    EXPECT_NE(std::string(e.what()).find("index.tsv:3: hand 'middle'"), std::string::npos)
        << e.what();
  }
  std::ofstream(dir / "junk.pcd") << "not a pcd\n";
  EXPECT_THROW(hp::load_pcd(dir / "junk.pcd"), hp::DatasetError);
  EXPECT_THROW(hp::load_pcd(dir / "none.pcd"), hp::DatasetError);
  std::filesystem::remove_all(dir);
}
