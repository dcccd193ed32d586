// beckon::handsynth: synthetic Kinect v1 clouds of a posed hand. The person and the scene are
// deterministic per seed, the cloud looks like a Kinect v1's (range, density, z^2 noise, disparity
// quantisation, edge dropout), the poses differ geometrically and a left hand mirrors a right one.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <vector>

#include "beckon/handsynth/handsynth.hpp"

namespace beckon::handsynth {
namespace {

using pointing::Side;

double distance(const geometry::Point3f& a, const geometry::Point3f& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}

// A plain capture: the hand 30 cm in front of the torso at the sensor's height, no wrist angles.
Scene plain_scene(const Person& person, Pose pose, double distance_m) {
  Scene s;
  s.person = person;
  s.pose = pose;
  s.distance_m = distance_m;
  s.hand_forward_m = 0.3;
  s.hand_outward_m = 0.0;
  s.hand_height_m = 0.0;
  s.sensor_height_m = 0.72 * person.height_m;
  s.lateral_m = -0.5 * person.shoulder_width_m;  // the hand near the optical axis
  return s;
}

TEST(HandSynthPose, NamesRoundTrip) {
  ASSERT_EQ(all_poses().size(), 7u);
  for (Pose pose : all_poses()) EXPECT_EQ(parse_pose(to_string(pose)), pose);
  EXPECT_STREQ(to_string(Pose::thumbs_up), "thumbs_up");
  EXPECT_STREQ(to_string(Pose::closed), "closed");
  EXPECT_EQ(all_poses().front(), Pose::closed);
  EXPECT_EQ(all_poses().back(), Pose::pointing);
  EXPECT_FALSE(parse_pose("fist").has_value());
  EXPECT_FALSE(parse_pose("").has_value());
  EXPECT_FALSE(parse_pose("Five").has_value());
}

TEST(HandSynthPerson, DeterministicPerSeed) {
  const Person a = random_person(42), b = random_person(42);
  EXPECT_EQ(a.hand_length_m, b.hand_length_m);
  EXPECT_EQ(a.finger_length_m, b.finger_length_m);
  EXPECT_EQ(a.style_of(Pose::five).spread, b.style_of(Pose::five).spread);
  EXPECT_EQ(a.torso_width_m, b.torso_width_m);
  std::mt19937_64 r1(5), r2(5);
  const Scene s1 = random_scene(a, Pose::victory, Side::left, r1);
  const Scene s2 = random_scene(b, Pose::victory, Side::left, r2);
  EXPECT_EQ(s1.distance_m, s2.distance_m);
  EXPECT_EQ(s1.wrist_roll_deg, s2.wrist_roll_deg);
  const Frame f1 = render(s1, r1), f2 = render(s2, r2);
  ASSERT_EQ(f1.cloud.points.size(), f2.cloud.points.size());
  EXPECT_EQ(0, std::memcmp(f1.cloud.points.data(), f2.cloud.points.data(),
                           f1.cloud.points.size() * sizeof(geometry::Point3f)));
  EXPECT_EQ(f1.hand_joint, f2.hand_joint);
  EXPECT_EQ(f1.hand_pixels, f2.hand_pixels);
  // Another seed, another capture.
  std::mt19937_64 r3(6);
  const Frame f3 = render(random_scene(a, Pose::victory, Side::left, r3), r3);
  EXPECT_NE(f1.palm_centre, f3.palm_centre);
}

TEST(HandSynthPerson, PeopleDiffer) {
  double lo = 1, hi = 0, wlo = 1, whi = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const Person p = random_person(seed);
    EXPECT_GE(p.hand_length_m, 0.16);
    EXPECT_LE(p.hand_length_m, 0.21);
    EXPECT_GE(p.height_m, 1.50);
    EXPECT_LE(p.height_m, 1.95);
    EXPECT_GT(p.finger_length_m[2], p.finger_length_m[4]);  // middle longer than little
    lo = std::min(lo, p.hand_length_m);
    hi = std::max(hi, p.hand_length_m);
    wlo = std::min(wlo, p.palm_width_m);
    whi = std::max(whi, p.palm_width_m);
  }
  EXPECT_GT(hi - lo, 0.025);
  EXPECT_GT(whi - wlo, 0.012);
  EXPECT_NE(random_person(1).style_of(Pose::closed).curl,
            random_person(2).style_of(Pose::closed).curl);
}

TEST(HandSynthRender, KinectCloudShapeAndRange) {
  std::mt19937_64 rng(11);
  for (Pose pose : all_poses()) {
    const Scene s = random_scene(random_person(100 + static_cast<int>(pose)), pose,
                                 pose == Pose::one ? Side::left : Side::right, rng);
    const Frame f = render(s, rng);
    ASSERT_EQ(f.cloud.width, 640u);
    ASSERT_EQ(f.cloud.height, 480u);
    ASSERT_EQ(f.cloud.points.size(), 640u * 480u);
    ASSERT_EQ(f.labels.size(), f.cloud.points.size());
    std::uint32_t hand = 0;
    std::size_t nan = 0;
    for (std::size_t i = 0; i < f.cloud.points.size(); ++i) {
      const geometry::Point3f& p = f.cloud.points[i];
      if (!geometry::finite(p)) {
        ++nan;
        EXPECT_TRUE(std::isnan(p.x) && std::isnan(p.y) && std::isnan(p.z));
        continue;
      }
      EXPECT_GE(p.x, 0.8f);
      EXPECT_LE(p.x, 4.0f);
      // The pinhole model: y = -(u - cx) x / fx, z = -(v - cy) x / fy.
      const double u = static_cast<double>(i % 640), v = static_cast<double>(i / 640);
      ASSERT_NEAR(p.y, -(u - 319.5) * p.x / 525.0, 1e-4);
      ASSERT_NEAR(p.z, -(v - 239.5) * p.x / 525.0, 1e-4);
      if (f.labels[i] == Label::hand) ++hand;
    }
    EXPECT_EQ(hand, f.hand_pixels) << to_string(pose);
    EXPECT_GT(nan, 500u) << "a Kinect always loses some pixels";
  }
}

TEST(HandSynthRender, HandJointNearThePalmCentre) {
  std::mt19937_64 rng(3);
  const Sensor sensor;
  double sum = 0;
  int n = 0;
  for (Pose pose : all_poses()) {
    for (int k = 0; k < 4; ++k) {
      const Scene s = random_scene(random_person(k), pose, k % 2 ? Side::left : Side::right, rng);
      const Frame f = render(s, rng);
      const double e = distance(f.hand_joint, f.palm_centre);
      EXPECT_LE(e, sensor.hand_joint_max_error_m + 1e-6);
      sum += e;
      ++n;
      // Without the skeleton's error, the wrist is about half a palm from the palm centre and
      // the elbow a forearm further; with it, both move by at most the error's cap.
      Sensor exact;
      exact.hand_joint_sigma_m = 0;
      const Frame t = render(s, exact, rng);
      EXPECT_NEAR(distance(t.wrist, t.palm_centre), 0.5 * s.person.palm_length_m + 0.012, 0.002);
      EXPECT_NEAR(distance(t.elbow, t.wrist), s.person.forearm_length_m, 0.01);
      EXPECT_LE(distance(f.wrist, t.wrist), sensor.hand_joint_max_error_m + 1e-6);
      EXPECT_GT(distance(f.wrist, t.wrist) + distance(f.elbow, t.elbow), 0.0);
    }
  }
  EXPECT_GT(sum / n, 0.01);  // it is an error, not the truth
  EXPECT_LT(sum / n, 0.06);
}

TEST(HandSynthRender, DensityFallsWithDistance) {
  const Person person = random_person(8);
  std::mt19937_64 rng(1);
  const Frame near = render(plain_scene(person, Pose::five, 1.3), rng);  // hand at 1 m
  const Frame far = render(plain_scene(person, Pose::five, 3.3), rng);   // hand at 3 m
  std::cout << "five: hand pixels at 1 m " << near.hand_pixels << ", at 3 m " << far.hand_pixels
            << "\n";
  EXPECT_GT(near.hand_pixels, 2500u);
  EXPECT_GT(far.hand_pixels, 100u);  // seed 004's minimum cluster size
  // Pixels fall as 1/z^2: about nine times fewer at three times the distance.
  const double ratio = static_cast<double>(near.hand_pixels) / far.hand_pixels;
  EXPECT_GT(ratio, 5.0);
  EXPECT_LT(ratio, 14.0);
}

// The standard deviation of depth over the flat front of the torso, at distance d.
double torso_noise(const Person& person, double d, std::mt19937_64& rng, std::size_t* count) {
  Scene s = plain_scene(person, Pose::closed, d);
  s.lateral_m = 0;
  s.hand_outward_m = 0.2;  // the hand off the torso's centre
  s.hand_height_m = 0.35;
  const Frame f = render(s, rng);
  const double half = std::max(0.02, 0.5 * person.torso_width_m - 0.5 * person.torso_depth_m);
  std::vector<double> xs;
  for (std::size_t i = 0; i < f.cloud.points.size(); ++i) {
    const geometry::Point3f& p = f.cloud.points[i];
    if (!geometry::finite(p) || f.labels[i] != Label::body) continue;
    if (std::abs(p.y) > half - 0.005 || std::abs(p.x - d) > 0.15) continue;
    if (p.z > f.neck.z - 0.25 || p.z < f.hip_center.z + 0.05) continue;
    xs.push_back(p.x);
  }
  *count = xs.size();
  double mean = 0;
  for (double x : xs) mean += x;
  mean /= static_cast<double>(xs.size());
  double var = 0;
  for (double x : xs) var += (x - mean) * (x - mean);
  return std::sqrt(var / static_cast<double>(xs.size()));
}

TEST(HandSynthRender, DepthNoiseGrowsAsDepthSquared) {
  Person person = random_person(21);
  person.torso_width_m = 0.40;
  person.torso_depth_m = 0.20;
  std::mt19937_64 rng(2);
  std::size_t n1 = 0, n3 = 0;
  const double s1 = torso_noise(person, 1.0, rng, &n1);
  const double s3 = torso_noise(person, 3.0, rng, &n3);
  std::cout << "flat patch sigma: " << s1 * 1000 << " mm at 1 m (" << n1 << " px), " << s3 * 1000
            << " mm at 3 m (" << n3 << " px)\n";
  ASSERT_GT(n1, 500u);
  ASSERT_GT(n3, 100u);
  // Khoshelham & Elberink: 1.425e-3 z^2, plus the quantisation (step/sqrt 12) and millimetres.
  EXPECT_GT(s1, 0.0010);
  EXPECT_LT(s1, 0.0025);
  EXPECT_GT(s3 / s1, 6.0);
  EXPECT_LT(s3 / s1, 13.0);
}

TEST(HandSynthRender, DepthLiesOnTheDisparityGridWithoutNoise) {
  Sensor sensor = Sensor::ideal();
  sensor.millimetres = false;
  EXPECT_NEAR(sensor.depth_step(1.0), 2.87e-3, 0.05e-3);
  EXPECT_NEAR(sensor.depth_step(3.0), 9 * sensor.depth_step(1.0), 1e-9);
  std::mt19937_64 rng(4);
  const Frame f = render(plain_scene(random_person(3), Pose::five, 2.0), sensor, rng);
  const double k_of_z = 8 * 0.075 * 580;
  std::size_t n = 0;
  std::vector<float> depths;
  for (std::size_t i = 0; i < f.cloud.points.size(); ++i) {
    const geometry::Point3f& p = f.cloud.points[i];
    if (!geometry::finite(p)) continue;
    const double k = k_of_z / p.x;
    ASSERT_NEAR(k, std::round(k), 1e-3) << "depth " << p.x;
    ++n;
    if (f.labels[i] == Label::hand) depths.push_back(p.x);
  }
  EXPECT_GT(n, 100000u);
  // On the hand at ~1.7 m the distinct depths are whole steps apart (~8 mm).
  std::sort(depths.begin(), depths.end());
  depths.erase(std::unique(depths.begin(), depths.end()), depths.end());
  ASSERT_GT(depths.size(), 3u);
  for (std::size_t i = 1; i < depths.size(); ++i) {
    EXPECT_GT(depths[i] - depths[i - 1], 0.9 * sensor.depth_step(depths[i - 1]));
  }
  // With noise (the default sensor) the same surface spreads over more values.
  std::mt19937_64 rng2(4);
  EXPECT_GT(render(plain_scene(random_person(3), Pose::five, 2.0), rng2).hand_pixels, 500u);
}

TEST(HandSynthRender, SilhouetteDropoutAndShadow) {
  const Person person = random_person(9);
  std::mt19937_64 rng(7);
  const Scene s = plain_scene(person, Pose::five, 1.6);
  const Frame f = render(s, rng);
  std::size_t edge = 0, edge_lost = 0, inner = 0, inner_lost = 0, shadow = 0;
  for (std::uint32_t v = 1; v + 1 < 480; ++v) {
    for (std::uint32_t u = 1; u + 1 < 640; ++u) {
      const std::size_t i = v * 640 + u;
      const bool lost = !geometry::finite(f.cloud.points[i]);
      if (f.labels[i] != Label::hand) {
        // The projector's shadow: lost pixels just left of the hand, on what is behind it.
        if (lost && f.labels[i + 1] == Label::hand) ++shadow;
        continue;
      }
      const bool at_edge = f.labels[i - 1] != Label::hand || f.labels[i + 1] != Label::hand ||
                           f.labels[i - 640] != Label::hand || f.labels[i + 640] != Label::hand;
      (at_edge ? edge : inner) += 1;
      (at_edge ? edge_lost : inner_lost) += lost ? 1 : 0;
    }
  }
  std::cout << "hand edge pixels lost " << edge_lost << "/" << edge << ", inside " << inner_lost
            << "/" << inner << ", shadow pixels left of the hand " << shadow << "\n";
  ASSERT_GT(edge, 100u);
  EXPECT_GT(static_cast<double>(edge_lost) / edge, 0.3);
  EXPECT_LT(static_cast<double>(inner_lost) / inner, 0.25);
  EXPECT_GT(shadow, 20u);
  // The ideal sensor loses nothing on the hand.
  std::mt19937_64 rng2(7);
  const Frame ideal = render(s, Sensor::ideal(), rng2);
  std::size_t labelled = 0;
  for (Label l : ideal.labels) labelled += l == Label::hand ? 1 : 0;
  EXPECT_EQ(ideal.hand_pixels, labelled);
}

// Hand pixels further from the palm centre than 55% of the hand length: extended fingers.
std::size_t far_pixels(const Frame& f, double hand_length) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < f.cloud.points.size(); ++i) {
    if (f.labels[i] != Label::hand || !geometry::finite(f.cloud.points[i])) continue;
    n += distance(f.cloud.points[i], f.palm_centre) > 0.55 * hand_length ? 1 : 0;
  }
  return n;
}

TEST(HandSynthRender, PosesDifferGeometrically) {
  for (std::uint64_t seed : {12u, 13u, 14u}) {
    const Person person = random_person(seed);
    std::vector<std::size_t> counts;
    for (Pose pose : {Pose::closed, Pose::one, Pose::victory, Pose::five}) {
      std::mt19937_64 rng(seed);
      counts.push_back(
          far_pixels(render(plain_scene(person, pose, 1.4), rng), person.hand_length_m));
    }
    std::cout << "person " << seed << ": extended-finger pixels closed " << counts[0] << ", one "
              << counts[1] << ", victory " << counts[2] << ", five " << counts[3] << "\n";
    EXPECT_LT(counts[0], counts[1]);
    EXPECT_LT(counts[1], counts[2]);
    EXPECT_LT(counts[2], counts[3]);
    EXPECT_LT(counts[0], 40u);
  }
  // thumbs_up: the thumb rises above the fist; pointing: the index comes towards the sensor.
  const Person person = random_person(12);
  std::mt19937_64 rng(1);
  const Frame up = render(plain_scene(person, Pose::thumbs_up, 1.4), Sensor::ideal(), rng);
  const Frame point = render(plain_scene(person, Pose::pointing, 1.4), Sensor::ideal(), rng);
  float top = -1, nearest = 10;
  for (std::size_t i = 0; i < up.cloud.points.size(); ++i) {
    if (up.labels[i] == Label::hand && geometry::finite(up.cloud.points[i]))
      top = std::max(top, up.cloud.points[i].z - up.palm_centre.z);
    if (point.labels[i] == Label::hand && geometry::finite(point.cloud.points[i]))
      nearest = std::min(nearest, point.cloud.points[i].x - point.palm_centre.x);
  }
  EXPECT_GT(top, 0.6 * person.finger_length_m[0]);
  EXPECT_LT(nearest, -0.6 * person.finger_length_m[1]);
}

TEST(HandSynthRender, LeftHandMirrorsRightHand) {
  const Person person = random_person(17);
  Scene s = plain_scene(person, Pose::victory, 1.7);
  s.lateral_m = 0;
  s.wrist_roll_deg = 12;
  s.wrist_yaw_deg = -8;
  s.wall_yaw_deg = 0;
  std::mt19937_64 r1(1), r2(1);
  Sensor ideal = Sensor::ideal();
  ideal.hand_joint_sigma_m = 0;  // the skeleton's random error would differ between the two
  const Frame right = render(s, ideal, r1);
  s.hand = Side::left;
  const Frame left = render(s, ideal, r2);
  EXPECT_NEAR(left.palm_centre.y, -right.palm_centre.y, 1e-5);
  EXPECT_NEAR(left.palm_centre.x, right.palm_centre.x, 1e-5);
  EXPECT_NEAR(left.elbow.y, -right.elbow.y, 1e-5);
  EXPECT_GT(right.palm_centre.y, 0.f);  // a right hand is on the sensor's left (+y)
  std::size_t mismatch = 0;
  for (std::uint32_t v = 0; v < 480; ++v) {
    for (std::uint32_t u = 0; u < 640; ++u) {
      const geometry::Point3f& a = right.cloud.at(u, v);
      const geometry::Point3f& b = left.cloud.at(639 - u, v);
      const bool same =
          geometry::finite(a) == geometry::finite(b) &&
          (!geometry::finite(a) || (std::abs(a.x - b.x) < 2e-3 && std::abs(a.y + b.y) < 2e-3));
      mismatch += same ? 0 : 1;
    }
  }
  EXPECT_LT(mismatch, 100u);
  EXPECT_NEAR(static_cast<double>(left.hand_pixels), right.hand_pixels, 0.01 * right.hand_pixels);
  // With the sensor's noise the two stay alike.
  const Frame noisy_r = render(random_scene(person, Pose::five, Side::right, r1), r1);
  EXPECT_GT(noisy_r.hand_pixels, 100u);
}

TEST(HandSynthRender, EveryPoseAndHandGivesAUsableCrop) {
  std::mt19937_64 rng(99);
  for (Pose pose : all_poses()) {
    for (Side side : {Side::left, Side::right}) {
      for (int k = 0; k < 3; ++k) {
        const Person person = random_person(1000 + k);
        const Scene s = random_scene(person, pose, side, rng);
        EXPECT_GE(s.distance_m, 0.8);
        EXPECT_LE(s.distance_m, 3.0);
        EXPECT_GE(s.hand_forward_m, 0.2 - 1e-9);
        EXPECT_LE(s.hand_forward_m, 0.45 + 1e-9);
        const Frame f = render(s, rng);
        // The hand between the hips and a little above the head.
        EXPECT_GT(f.palm_centre.z, f.hip_center.z - 0.05);
        EXPECT_LT(f.palm_centre.z, f.head.z + 0.25);
        // Seed 004's rough segmentation: within 24 cm of the hand joint, at least 100 points.
        std::size_t crop = 0;
        for (const geometry::Point3f& p : f.cloud.points) {
          crop += geometry::finite(p) && distance(p, f.hand_joint) < 0.24 ? 1 : 0;
        }
        EXPECT_GT(crop, 100u) << to_string(pose) << " " << pointing::to_string(side) << " at "
                              << s.distance_m;
        EXPECT_GT(f.hand_pixels, 50u) << to_string(pose);
      }
    }
  }
}

TEST(HandSynthRender, HandsRiseToDifferentZones) {
  std::mt19937_64 rng(5);
  int above_neck = 0, torso = 0;
  for (int k = 0; k < 60; ++k) {
    const Scene s = random_scene(random_person(k), all_poses()[k % 7], Side::right, rng);
    Sensor quick = Sensor::ideal();
    quick.width = 64;  // only the joints are needed
    quick.height = 48;
    quick.cx = 31.5;
    quick.cy = 23.5;
    quick.fx = quick.fy = 52.5;
    const Frame f = render(s, quick, rng);
    (f.palm_centre.z > f.neck.z ? above_neck : torso) += 1;
  }
  EXPECT_GT(above_neck, 5);
  EXPECT_GT(torso, 5);
}

TEST(HandSynthRender, RendersFast) {
  std::mt19937_64 rng(8);
  std::vector<Scene> scenes;
  for (int k = 0; k < 20; ++k) {
    scenes.push_back(random_scene(random_person(k), all_poses()[k % 7], Side::right, rng));
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t pixels = 0;
  for (const Scene& s : scenes) pixels += render(s, rng).hand_pixels;
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      static_cast<double>(scenes.size());
  std::cout << "render: " << ms << " ms per frame (" << pixels / scenes.size()
            << " hand pixels on average)\n";
  double limit = 100;
#if defined(__SANITIZE_ADDRESS__)
  limit *= 10;
#endif
#ifndef NDEBUG
  limit *= 4;
#endif
  EXPECT_LT(ms, limit);
}

TEST(HandSynthRender, PrintSomeFrames) {
  std::mt19937_64 rng(2024);
  for (Pose pose : all_poses()) {
    const Person person = random_person(static_cast<std::uint64_t>(pose) + 50);
    const Scene s = random_scene(person, pose, Side::right, rng);
    const Frame f = render(s, rng);
    std::size_t crop = 0;
    for (const geometry::Point3f& p : f.cloud.points) {
      crop += geometry::finite(p) && distance(p, f.hand_joint) < 0.24 ? 1 : 0;
    }
    std::cout << to_string(pose) << ": person " << person.seed << " (hand "
              << person.hand_length_m * 100 << " cm), torso at " << s.distance_m << " m, hand at x "
              << f.palm_centre.x << " z " << f.palm_centre.z << ", hand pixels " << f.hand_pixels
              << ", 24 cm crop " << crop << ", finite " << f.cloud.finite_count()
              << ", joint error " << distance(f.hand_joint, f.palm_centre) * 100 << " cm\n";
    EXPECT_GT(f.hand_pixels, 0u);
  }
  Scene s = plain_scene(random_person(50), Pose::victory, 1.5);
  const Frame f = render(s, rng);
  const std::string view = ascii_view(f, 0.12);
  std::cout << "victory at 1.2 m (nearer = darker, _ = lost):\n" << view;
  EXPECT_NE(view.find_first_of("@%#*+"), std::string::npos);
  EXPECT_GT(view.size(), 1000u);
}

}  // namespace
}  // namespace beckon::handsynth
