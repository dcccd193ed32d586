// lib/deixis: seed 003's Table 1, the cull, rays from the arm, angles to boxes, interest over a
// timed stream, the floor point, and bad input (NaN joints, a ray at the sky, an empty world).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "beckon/deixis/deixis.hpp"

namespace beckon::deixis {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// An object `deg` degrees to the left of a ray along +x from the origin, 3 m away.
Object at_angle(const std::string& id, double deg, double half = 0.0) {
  return {id,
          "vehicle",
          {},
          {3 * std::cos(deg * kDeg), 3 * std::sin(deg * kDeg), 0},
          {half, half, half}};
}

// Seed 003's Table 1: angles 16.7, 19.4, 22.3 and 31.9 degrees give 0.355, 0.334, 0.311 and 0.
TEST(Deixis, Table1ComesOutOfAGaussianWithSigmaNear29Degrees) {
  const std::vector<double> angles = {16.7 * kDeg, 19.4 * kDeg, 22.3 * kDeg, 31.9 * kDeg};
  const std::vector<double> p = target_probabilities(angles, Options{});
  ASSERT_EQ(p.size(), 4u);
  EXPECT_NEAR(p[0], 0.355, 0.01);
  EXPECT_NEAR(p[1], 0.334, 0.01);
  EXPECT_NEAR(p[2], 0.311, 0.01);
  EXPECT_EQ(p[3], 0.0) << "beyond the 30 degree cull";
  // The same through the geometry: objects at those angles off a ray.
  const Ray ray{{0, 0, 0}, {1, 0, 0}};
  const std::vector<Object> world = {at_angle("vehicle-3", 16.7), at_angle("vehicle-1", -19.4),
                                     at_angle("vehicle-2", 22.3), at_angle("vehicle-0", 31.9)};
  const std::vector<double> q = target_probabilities(ray, world, Options{});
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(q[i], p[i], 1e-6) << world[i].id;
}

TEST(Deixis, NothingWithinTheCullGivesNoProbabilityAtAll) {
  const std::vector<double> p =
      target_probabilities({40 * kDeg, 90 * kDeg, std::nan("")}, Options{});
  EXPECT_EQ(p, (std::vector<double>{0, 0, 0}));
  EXPECT_TRUE(target_probabilities(std::vector<double>{}, Options{}).empty()) << "an empty world";
  Options wide;
  wide.cull_deg = 45;
  EXPECT_DOUBLE_EQ(target_probabilities({40 * kDeg, 90 * kDeg}, wide)[0], 1.0);
}

TEST(Deixis, RaysFromTheArmStartAtTheHand) {
  const Vec3 shoulder{0, 0, 1.4}, elbow{0.25, 0, 1.3}, wrist{0.5, 0, 1.2};
  const auto sw = ray_through(shoulder, wrist);
  ASSERT_TRUE(sw);
  EXPECT_DOUBLE_EQ(sw->origin.x, 0.5);
  EXPECT_NEAR(sw->direction.x * sw->direction.x + sw->direction.z * sw->direction.z, 1.0, 1e-12);
  EXPECT_LT(sw->direction.z, 0) << "the arm points down and ahead";
  const auto fit = fitted_ray(shoulder, elbow, wrist);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->direction.x, sw->direction.x, 1e-9) << "three points on a line: the same ray";
  EXPECT_NEAR(fit->direction.z, sw->direction.z, 1e-9);
  // Bad joints: coincident or not finite.
  EXPECT_FALSE(ray_through(wrist, wrist));
  EXPECT_FALSE(ray_through({std::nan(""), 0, 0}, wrist));
  EXPECT_FALSE(fitted_ray(shoulder, {0, std::numeric_limits<double>::infinity(), 0}, wrist));
  EXPECT_EQ(parse_ray_kind("eye-fingertip"), RayKind::eye_fingertip);
  EXPECT_FALSE(parse_ray_kind("nose"));
}

// A large object pointed at near its edge: its centre is far off the ray, its nearest point is
// not; a ray through the box is at 0 degrees.
TEST(Deixis, TheNearestPointOfABoxIsNearerThanItsCentre) {
  const Ray ray{{0, 0, 0}, {1, 0, 0}};
  const Object wide{"door", "door", {}, {3, 1.0, 0}, {0.2, 0.9, 1.0}};  // spans y 0.1 .. 1.9
  const double centre = angle_to(ray, wide, Aim::centre),
               nearest = angle_to(ray, wide, Aim::nearest_point);
  EXPECT_NEAR(centre / kDeg, std::atan2(1.0, 3.0) / kDeg, 1e-9);
  EXPECT_LT(nearest, centre);
  EXPECT_NEAR(nearest / kDeg, std::atan2(0.1, 3.2) / kDeg, 0.05)
      << "its near edge, at the back of the box";
  const Object through{"box", "box", {}, {3, 0.1, 0}, {0.3, 0.3, 0.3}};
  EXPECT_EQ(angle_to(ray, through, Aim::nearest_point), 0.0);
  const Object behind{"chair", "chair", {}, {-2, 0, 0}, {0.3, 0.3, 0.3}};
  EXPECT_GT(angle_to(ray, behind, Aim::nearest_point) / kDeg, 170) << "behind the person";
}

// Interest is P * dt between poses; more than 0.3 s of it counts as pointed at.
TEST(Deixis, InterestAccumulatesOverTheUtteranceAndGapsAddNothing) {
  Interest interest(0.5);
  const std::vector<std::string> ids = {"a", "b"};
  for (int i = 0; i <= 10; ++i) interest.add(0.1 * i, ids, {0.8, 0.2});  // 1 s at 10 Hz
  EXPECT_NEAR(interest.of("a"), 0.8, 1e-9);
  EXPECT_NEAR(interest.of("b"), 0.2, 1e-9);
  EXPECT_EQ(interest.pointed_at(0.3), std::vector<std::string>{"a"});
  interest.add(5.0, ids, {0.0, 1.0});  // 4 s later: capped at 0.5 s
  EXPECT_NEAR(interest.of("b"), 0.7, 1e-9);
  interest.gap();
  interest.add(9.0, ids, {0.0, 1.0});  // after a gap: no dt across it
  EXPECT_NEAR(interest.of("b"), 0.7, 1e-9);
  EXPECT_EQ(interest.pointed_at(0.3), (std::vector<std::string>{"a", "b"}));
  interest.add(std::nan(""), ids, {1, 1});
  EXPECT_NEAR(interest.of("a"), 0.8, 1e-9) << "a pose without a time adds nothing";
  EXPECT_EQ(interest.of("nobody"), 0.0);
  interest.clear();
  EXPECT_TRUE(interest.pointed_at().empty());
}

TEST(Deixis, ARayMeetsTheFloorAheadOrNotAtAll) {
  const auto down = ray_through({0, 0, 1.4}, {0.5, 0, 1.2});
  ASSERT_TRUE(down);
  const auto p = floor_point(*down, 0.0);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 0.5 + 1.2 * 0.5 / 0.2, 1e-9);
  EXPECT_NEAR(p->z, 0.0, 1e-12);
  const auto sky = ray_through({0, 0, 1.2}, {0.5, 0, 1.4});
  ASSERT_TRUE(sky);
  EXPECT_FALSE(floor_point(*sky, 0.0)) << "pointing at the sky";
  const auto level = ray_through({0, 0, 1.2}, {0.5, 0, 1.2});
  EXPECT_FALSE(floor_point(*level, 0.0));
  const auto shallow = ray_through({0, 0, 1.2}, {1.0, 0, 1.19});
  EXPECT_FALSE(floor_point(*shallow, 0.0, 30)) << "120 m away: beyond the range";
}

}  // namespace
}  // namespace beckon::deixis
