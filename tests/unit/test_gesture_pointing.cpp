// gesture.pointing: its geometry library (pointing.hpp) on skeletons built here with known
// answers — ground-plane angles (seed 000's sign: negative = left), the least-squares ray, which
// arm points, the steadiness hold, hand zones at their boundaries, and joints that are missing,
// weak or not numbers — then the plugin itself on the bus under the replay clock.
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "beckon/host/runtime.hpp"
#include "beckon/skeleton/joints.hpp"
#include "beckon/pointing/bodies.hpp"
#include "beckon/pointing/pointing.hpp"
#include "plugin_test.hpp"

using namespace beckon;
using namespace beckon::test;
namespace pt = beckon::pointing;
using pt::Vec3;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kFrameNs = 33'333'333;  // 30 frames a second

double deg(double rad) { return geometry::degrees(rad); }
double rad(double d) { return geometry::radians(d); }

// Where a body stands in the sensor frame and which way it faces (rad from +x, counter-clockwise).
struct Placement {
  double x = 2.0, y = 0.0, yaw = 0.0;
};

// A point given in the body's own frame (ahead of it, to its left, up) in the sensor frame.
Vec3 place(const Placement& at, const Vec3& local) {
  const double c = std::cos(at.yaw), s = std::sin(at.yaw);
  return {at.x + c * local.x - s * local.y, at.y + s * local.x + c * local.y, local.z};
}

pt::Joint joint(const Vec3& p, double confidence = 1.0) { return {p.x, p.y, p.z, confidence}; }

// An adult standing upright, both arms hanging at rest: neck 1.45 m, hips 0.95 m, hands 0.77 m.
pt::Body standing(const Placement& at = {}, std::int64_t t = 0) {
  pt::Body b;
  b.time_ns = t;
  b.head = joint(place(at, {0, 0, 1.65}));
  b.neck = joint(place(at, {0, 0, 1.45}));
  b.hip_center = joint(place(at, {0, 0, 0.95}));
  b.left_hip = joint(place(at, {0, 0.10, 0.95}));
  b.right_hip = joint(place(at, {0, -0.10, 0.95}));
  for (const double side : {1.0, -1.0}) {
    pt::Arm& arm = side > 0 ? b.left : b.right;
    arm.shoulder = joint(place(at, {0, side * 0.18, 1.42}));
    arm.elbow = joint(place(at, {0, side * 0.20, 1.12}));
    arm.wrist = joint(place(at, {0, side * 0.20, 0.85}));
    arm.hand = joint(place(at, {0, side * 0.20, 0.77}));
  }
  return b;
}

// A unit direction in the sensor frame: angle on the ground plane with seed 000's sign
// (negative = left of +x), elevation above the horizontal.
Vec3 direction(double angle_deg, double elevation_deg = 0) {
  const double a = rad(angle_deg), e = rad(elevation_deg);
  return {std::cos(e) * std::cos(a), -std::cos(e) * std::sin(a), std::sin(e)};
}

Vec3 along(const Vec3& from, const Vec3& d, double length) {
  return {from.x + d.x * length, from.y + d.y * length, from.z + d.z * length};
}

// Stretches the arm straight from its shoulder along d (upper arm 0.30 m, forearm 0.27 m, hand
// 0.08 m).
void point(pt::Arm& arm, const Vec3& d) {
  const Vec3 s = arm.shoulder.position();
  arm.elbow = joint(along(s, d, 0.30), arm.elbow.confidence);
  arm.wrist = joint(along(s, d, 0.57), arm.wrist.confidence);
  arm.hand = joint(along(s, d, 0.65), arm.hand.confidence);
}

double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
double angle_between_deg(const Vec3& a, const Vec3& b) {
  return deg(std::acos(std::clamp(dot(a, b) / (norm(a) * norm(b)), -1.0, 1.0)));
}

}  // namespace

// --- ground-plane angle -------------------------------------------------------------------

TEST(PointingAngle, GroundAngleFollowsSeedSign) {
  EXPECT_NEAR(deg(*pt::ground_angle({1, 0, 0})), 0, 1e-9);
  EXPECT_NEAR(deg(*pt::ground_angle({1, 1, 0})), -45, 1e-9);  // y is the sensor's left
  EXPECT_NEAR(deg(*pt::ground_angle({1, -1, 0})), 45, 1e-9);
  EXPECT_NEAR(deg(*pt::ground_angle({0, 1, -5})), -90, 1e-9);  // height does not matter
  EXPECT_NEAR(std::fabs(deg(*pt::ground_angle({-1, 0, 0}))), 180, 1e-9);
  EXPECT_FALSE(pt::ground_angle({0, 0, 1}).has_value());  // straight up: no ground direction
  EXPECT_FALSE(pt::ground_angle({0, 0, 0}).has_value());
  EXPECT_FALSE(pt::ground_angle({kNaN, 0, 0}).has_value());
}

TEST(PointingAngle, KnownDirectionsOfTheRightArm) {
  const pt::Options options;
  // Ahead, 30/45/90 degrees to the left (negative) and to the right (positive), level and
  // aiming at the floor: the height of the target does not change the ground-plane angle.
  for (const double expected : {0.0, -30.0, -45.0, -90.0, 30.0, 45.0, 90.0}) {
    for (const double elevation : {0.0, -20.0, 25.0}) {
      pt::Body b = standing();
      point(b.right, direction(expected, elevation));
      const pt::ArmPose pose = pt::measure_arm(b.right, options);
      ASSERT_TRUE(pose.tracked);
      EXPECT_TRUE(pose.pointing) << expected << " deg, elevation " << elevation;
      EXPECT_NEAR(deg(pose.angle), expected, 1.0) << "elevation " << elevation;
      EXPECT_NEAR(pose.extension, 1.0, 1e-9);
    }
  }
}

TEST(PointingAngle, LeftArmToTheLeftIsNegative) {
  pt::Body b = standing();
  point(b.left, direction(-60));
  const pt::FrameAnalysis f = pt::analyse(b, {});
  ASSERT_EQ(f.pointing_arm, pt::Side::left);
  EXPECT_NEAR(deg(f.left.angle), -60, 1.0);
}

// Upper arm towards -60 degrees, forearm and hand towards -20: shoulder->hand and elbow->hand
// give different angles, each computed by hand.
TEST(PointingAngle, ElbowHandVariant) {
  pt::Body b = standing();
  const Vec3 s = b.right.shoulder.position();
  const Vec3 e = along(s, direction(-60), 0.30);
  b.right.elbow = joint(e);
  b.right.wrist = joint(along(e, direction(-20), 0.27));
  b.right.hand = joint(along(e, direction(-20), 0.35));
  pt::Options shoulder_hand;
  pt::Options elbow_hand;
  elbow_hand.vector = pt::AngleVector::elbow_hand;
  const pt::ArmPose a = pt::measure_arm(b.right, shoulder_hand);
  const pt::ArmPose c = pt::measure_arm(b.right, elbow_hand);
  ASSERT_TRUE(a.pointing);  // 40 degrees of bend still leaves it 94 % extended
  ASSERT_TRUE(c.pointing);
  // 0.30 (cos 60, sin 60) + 0.35 (cos 20, sin 20) = (0.4789, 0.3795) -> -38.396 degrees
  EXPECT_NEAR(deg(a.angle), -38.396, 1.0);
  EXPECT_NEAR(deg(c.angle), -20, 1.0);
  EXPECT_GT(std::fabs(deg(a.angle) - deg(c.angle)), 15);
}

// The angle is relative to the sensor, not to the body: moving or turning the body while the arm
// keeps its direction in the sensor frame changes nothing; a body turned by yaw pointing ahead of
// itself points at -yaw (counter-clockwise is to the left, which is negative).
TEST(PointingAngle, RotatedAndTranslatedBody) {
  for (const Placement at : {Placement{2.0, 0.0, 0.0}, Placement{3.5, -1.2, rad(150)},
                             Placement{1.0, 2.0, rad(-100)}, Placement{-2.0, 0.5, rad(35)}}) {
    pt::Body b = standing(at);
    point(b.right, direction(45, -10));
    point(b.left, direction(-45, -10));
    const pt::FrameAnalysis f = pt::analyse(b, {});
    EXPECT_NEAR(deg(f.right.angle), 45, 1.0) << at.x << " " << at.y << " " << at.yaw;
    EXPECT_NEAR(deg(f.left.angle), -45, 1.0) << at.x << " " << at.y << " " << at.yaw;
  }
  for (const double yaw : {40.0, -25.0, 120.0}) {
    const Placement at{1.5, 0.7, rad(yaw)};
    pt::Body b = standing(at);
    point(b.right, {std::cos(at.yaw), std::sin(at.yaw), 0});  // straight ahead of the body
    EXPECT_NEAR(deg(pt::measure_arm(b.right, {}).angle), -yaw, 1.0) << yaw;
  }
}

// --- 3D ray -------------------------------------------------------------------------------

TEST(PointingRay, StraightArmRayIsItsDirection) {
  for (const Vec3 d : {direction(0), direction(-45, 20), direction(130, -30), direction(90, 60)}) {
    pt::Body b = standing({1, 1, rad(30)});
    point(b.right, d);
    const pt::ArmPose pose = pt::measure_arm(b.right, {});
    ASSERT_TRUE(pose.tracked);
    EXPECT_LT(angle_between_deg(pose.ray, d), 0.01);
    EXPECT_NEAR(norm(pose.ray), 1.0, 1e-12);
    EXPECT_NEAR(pose.origin.x, b.right.shoulder.x, 1e-12);  // the ray starts at the shoulder
    EXPECT_NEAR(pose.origin.y, b.right.shoulder.y, 1e-12);
    EXPECT_NEAR(pose.origin.z, b.right.shoulder.z, 1e-12);
  }
}

// The least-squares line through three points, by power iteration on their scatter matrix (an
// independent way to the same axis).
Vec3 reference_line(const std::vector<Vec3>& points) {
  Vec3 mean;
  for (const Vec3& p : points) mean = {mean.x + p.x / 3, mean.y + p.y / 3, mean.z + p.z / 3};
  double m[3][3] = {};
  for (const Vec3& p : points) {
    const double d[3] = {p.x - mean.x, p.y - mean.y, p.z - mean.z};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] += d[i] * d[j];
  }
  double v[3] = {1, 0.3, 0.1};
  for (int k = 0; k < 500; ++k) {
    double w[3] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) w[i] += m[i][j] * v[j];
    const double n = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    for (int i = 0; i < 3; ++i) v[i] = w[i] / n;
  }
  return {v[0], v[1], v[2]};
}

TEST(PointingRay, BentArmGivesTheLeastSquaresLineOrientedToTheWrist) {
  const Vec3 s{2.0, -0.2, 1.4}, e{1.72, -0.08, 1.28}, w{1.60, 0.05, 1.36};
  const std::optional<Vec3> ray = pt::fit_ray(s, e, w);
  ASSERT_TRUE(ray.has_value());
  Vec3 expected = reference_line({s, e, w});
  const Vec3 to_wrist{w.x - s.x, w.y - s.y, w.z - s.z};
  if (dot(expected, to_wrist) < 0) expected = {-expected.x, -expected.y, -expected.z};
  EXPECT_LT(angle_between_deg(*ray, expected), 0.01);
  EXPECT_GT(dot(*ray, to_wrist), 0);
  // Not simply shoulder -> wrist: the elbow pulls the line (by 2.7 degrees here).
  EXPECT_GT(angle_between_deg(*ray, to_wrist), 2.0);
  // The same points listed the other way round: the same line, the other orientation.
  const std::optional<Vec3> back = pt::fit_ray(w, e, s);
  ASSERT_TRUE(back.has_value());
  EXPECT_GT(angle_between_deg(*back, *ray), 179.99);
  // Coincident points have no line.
  EXPECT_FALSE(pt::fit_ray(s, s, s).has_value());
}

// --- which arm points -----------------------------------------------------------------------

TEST(PointingArm, RestingArmIsIgnored) {
  pt::Body b = standing();
  const pt::FrameAnalysis rest = pt::analyse(b, {});
  EXPECT_TRUE(rest.left.tracked);
  EXPECT_TRUE(rest.right.tracked);
  EXPECT_FALSE(rest.left.pointing);  // straight, but hanging
  EXPECT_FALSE(rest.right.pointing);
  EXPECT_GT(rest.left.extension, 0.9);
  EXPECT_LT(deg(rest.left.raise), 30);
  EXPECT_FALSE(rest.pointing_arm.has_value());

  point(b.right, direction(20, -5));
  const pt::FrameAnalysis f = pt::analyse(b, {});
  EXPECT_EQ(f.pointing_arm, pt::Side::right);
  EXPECT_FALSE(f.left.pointing);
  EXPECT_NEAR(deg(f.right.raise), 85, 1.0);
}

TEST(PointingArm, BothPointingTheStraighterWins) {
  pt::Body b = standing();
  point(b.right, direction(30));
  point(b.left, direction(-30));
  // Bend the right elbow a little: still pointing, but less extended than the left.
  b.right.elbow.z += 0.06;
  const pt::FrameAnalysis f = pt::analyse(b, {});
  ASSERT_TRUE(f.left.pointing);
  ASSERT_TRUE(f.right.pointing);
  EXPECT_LT(f.right.extension, f.left.extension);
  EXPECT_EQ(f.pointing_arm, pt::Side::left);
  b.left.elbow.z += 0.12;  // now the left is the more bent one
  EXPECT_EQ(pt::analyse(b, {}).pointing_arm, pt::Side::right);
}

TEST(PointingArm, BentRaisedOrUpwardArmsDoNotPoint) {
  pt::Body b = standing();
  // Upper arm out to the side, forearm folded back up: raised but not extended.
  const Vec3 s = b.right.shoulder.position();
  const Vec3 e = along(s, direction(0), 0.30);
  b.right.elbow = joint(e);
  b.right.wrist = joint(along(e, direction(0, 90), 0.27));
  b.right.hand = joint(along(e, direction(0, 90), 0.35));
  pt::ArmPose pose = pt::measure_arm(b.right, {});
  EXPECT_TRUE(pose.tracked);
  EXPECT_LT(pose.extension, 0.9);
  EXPECT_FALSE(pose.pointing);
  // Straight up is a raised hand: no direction on the ground.
  point(b.right, direction(0, 89));
  EXPECT_FALSE(pt::measure_arm(b.right, {}).pointing);
  // The threshold is the option: a lower min_extension accepts the bent arm.
  pt::Body bent = standing();
  point(bent.right, direction(10));
  bent.right.elbow.z += 0.20;  // 82 % extended
  pt::Options strict, loose;
  loose.min_extension = 0.5;
  EXPECT_FALSE(pt::measure_arm(bent.right, strict).pointing);
  EXPECT_TRUE(pt::measure_arm(bent.right, loose).pointing);
  // Raised just past the rest cone points; just inside it does not.
  pt::Body low = standing();
  point(low.right, direction(0, -90 + 31));
  EXPECT_TRUE(pt::measure_arm(low.right, {}).pointing);
  point(low.right, direction(0, -90 + 29));
  EXPECT_FALSE(pt::measure_arm(low.right, {}).pointing);
}

// --- steadiness --------------------------------------------------------------------------

// Feeds frames to a tracker at 30 fps and records what it reports.
class Feeder {
 public:
  explicit Feeder(const pt::Options& options = {}) : tracker_(options) {}
  // One frame of a body pointing with the right arm along d (std::nullopt: both arms at rest).
  std::optional<pt::Pointing> frame(const std::optional<Vec3>& d) {
    pt::Body b = standing({}, t_);
    if (d) point(b.right, *d);
    const pt::Update u = tracker_.update(b);
    t_ += kFrameNs;
    if (u.pointing) reports.push_back(*u.pointing);
    return u.pointing;
  }
  // Frames for `seconds`; returns how many reported.
  int hold(const std::optional<Vec3>& d, double seconds) {
    int n = 0;
    for (std::int64_t end = t_ + std::llround(seconds * 1e9); t_ < end;) n += frame(d) ? 1 : 0;
    return n;
  }
  std::int64_t now() const { return t_; }
  void jump_to(std::int64_t t) { t_ = t; }
  std::vector<pt::Pointing> reports;

 private:
  pt::Tracker tracker_;
  std::int64_t t_ = 1'000'000'000;
};

TEST(PointingHold, NothingBeforeHoldTimeThenExactlyOnce) {
  Feeder f;
  EXPECT_EQ(f.hold(std::nullopt, 1.0), 0);  // at rest: nothing
  const std::int64_t start = f.now();
  const Vec3 d = direction(-30, -10);
  // Every frame before hold_time after the first pointing frame reports nothing; the first at
  // or past it reports; the rest of a long hold nothing more.
  while (f.now() - start < 500'000'000) EXPECT_FALSE(f.frame(d).has_value()) << f.now() - start;
  const std::optional<pt::Pointing> p = f.frame(d);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(f.hold(d, 3.0), 0);
  ASSERT_EQ(f.reports.size(), 1u);
  EXPECT_EQ(p->side, pt::Side::right);
  EXPECT_NEAR(deg(p->angle), -30, 1.0);
  EXPECT_LT(angle_between_deg(p->ray, d), 0.01);
  EXPECT_GE(p->held_s, 0.5);
  EXPECT_LT(p->held_s, 0.5 + 0.034);
  // A still, straight arm tracked with full confidence.
  EXPECT_NEAR(p->steadiness, 1.0, 1e-3);
  EXPECT_NEAR(p->straightness, 1.0, 1e-9);
  EXPECT_NEAR(p->joint_confidence, 1.0, 1e-12);
  EXPECT_NEAR(p->confidence, p->joint_confidence * p->straightness * p->steadiness, 1e-12);
}

TEST(PointingHold, NoneWhileMovingAgainAfterReHolding) {
  Feeder f;
  ASSERT_EQ(f.hold(direction(-40), 1.0), 1);
  // Sweeping to the right at 60 degrees a second for 1.5 s: never steady for 0.5 s.
  for (int i = 0; i < 45; ++i) EXPECT_FALSE(f.frame(direction(-40 + 2.0 * i)).has_value()) << i;
  // Held at the new direction: reported again, once, with the new angle.
  EXPECT_EQ(f.hold(direction(50), 2.0), 1);
  ASSERT_EQ(f.reports.size(), 2u);
  EXPECT_NEAR(deg(f.reports.back().angle), 50, 1.0);
  // Moving just beyond the tolerance (6 degrees) and holding: a new pointing.
  EXPECT_EQ(f.hold(direction(56), 1.0), 1);
  // Within it (3 degrees): the same hold, nothing new.
  EXPECT_EQ(f.hold(direction(59), 1.0), 0);
  // The arm drops and rises again in the same direction: a new hold.
  EXPECT_EQ(f.hold(std::nullopt, 0.3), 0);
  EXPECT_EQ(f.hold(direction(59), 1.0), 1);
  EXPECT_EQ(f.reports.size(), 4u);
}

TEST(PointingHold, JitterWithinToleranceStillHoldsAndLowersSteadiness) {
  Feeder f;
  int reported = 0;
  for (int i = 0; i < 60; ++i) {
    // +-2 degrees of alternating wobble around -10 degrees.
    reported += f.frame(direction(-10 + (i % 2 ? 2.0 : -2.0), -5)).has_value() ? 1 : 0;
  }
  ASSERT_EQ(reported, 1);
  const pt::Pointing& p = f.reports.front();
  EXPECT_NEAR(deg(p.angle), -10, 1.0);  // the mean over the hold
  EXPECT_LT(p.steadiness, 0.8);         // about 2 degrees rms of a 5 degree tolerance
  EXPECT_GT(p.steadiness, 0.4);
  EXPECT_LT(p.confidence, 0.8);
}

TEST(PointingHold, TimeGoingBackOrAGapRestartsTheHold) {
  Feeder f;
  const Vec3 d = direction(15);
  EXPECT_EQ(f.hold(d, 0.4), 0);
  f.jump_to(f.now() + 2'000'000'000);  // the body was not seen for 2 s
  EXPECT_EQ(f.hold(d, 0.4), 0);        // 0.8 s of pointing in all, but not continuous
  f.jump_to(f.now() - 5'000'000'000);  // a replayed clip starting again
  EXPECT_EQ(f.hold(d, 0.4), 0);
  EXPECT_EQ(f.hold(d, 0.2), 1);  // the hold since the jump reaches 0.5 s
}

TEST(PointingHold, HoldTimeAndSteadyAngleAreOptions) {
  pt::Options quick;
  quick.hold_time_s = 0;
  Feeder immediate(quick);
  EXPECT_TRUE(immediate.frame(direction(5)).has_value());  // no wait at all
  EXPECT_FALSE(immediate.frame(direction(5)).has_value());

  pt::Options wide;
  wide.steady_angle_deg = 20;
  Feeder tolerant(wide);
  // 30 degrees a second for 0.6 s is 18 degrees: steady enough for a 20 degree tolerance.
  int n = 0;
  for (int i = 0; i < 18; ++i) n += tolerant.frame(direction(i * 1.0)).has_value() ? 1 : 0;
  EXPECT_EQ(n, 1);
  Feeder strict;
  n = 0;
  for (int i = 0; i < 18; ++i) n += strict.frame(direction(i * 1.0)).has_value() ? 1 : 0;
  EXPECT_EQ(n, 0);
}

TEST(PointingHold, BadOptionsAreRefused) {
  const auto refused = [](auto change) {
    pt::Options o;
    change(o);
    EXPECT_THROW((void)pt::Tracker{o}, std::invalid_argument);
  };
  refused([](pt::Options& o) { o.min_confidence = 1.5; });
  refused([](pt::Options& o) { o.min_extension = -0.1; });
  refused([](pt::Options& o) { o.steady_angle_deg = 0; });
  refused([](pt::Options& o) { o.hold_time_s = -1; });
  refused([](pt::Options& o) { o.hold_time_s = kNaN; });
  refused([](pt::Options& o) { o.min_raise_deg = 90; });
  EXPECT_NO_THROW((void)pt::Tracker{pt::Options{}});
  EXPECT_EQ(pt::parse_angle_vector("elbow-hand"), pt::AngleVector::elbow_hand);
  EXPECT_EQ(pt::parse_angle_vector("shoulder-hand"), pt::AngleVector::shoulder_hand);
  EXPECT_FALSE(pt::parse_angle_vector("hand").has_value());
}

// --- hand zones ---------------------------------------------------------------------------

TEST(HandZones, BoundariesBelongToTheMiddleZone) {
  const pt::Body b = standing({0, 0, 0});  // neck at 1.45 m, hip_center at 0.95 m
  const auto zone_at = [&](double z) { return pt::hand_zone(joint({0.3, 0, z}), b, 0.5); };
  EXPECT_EQ(zone_at(1.70), pt::Zone::above_neck);
  EXPECT_EQ(zone_at(1.4501), pt::Zone::above_neck);
  EXPECT_EQ(zone_at(1.45), pt::Zone::neck_to_hips);
  EXPECT_EQ(zone_at(1.20), pt::Zone::neck_to_hips);
  EXPECT_EQ(zone_at(0.95), pt::Zone::neck_to_hips);
  EXPECT_EQ(zone_at(0.9499), pt::Zone::below_hips);
  EXPECT_EQ(zone_at(0.10), pt::Zone::below_hips);
  EXPECT_STREQ(pt::to_string(pt::Zone::neck_to_hips), "neck_to_hips");
  EXPECT_STREQ(pt::to_string(pt::Zone::above_neck), "above_neck");
  EXPECT_STREQ(pt::to_string(pt::Zone::below_hips), "below_hips");
  EXPECT_STREQ(pt::to_string(pt::Zone::unknown), "unknown");
}

// Config files name zones and sides the way to_string writes them (lib/handsequence's machines).
TEST(HandZones, NamesParseBackAndNothingElseDoes) {
  for (const pt::Zone z : {pt::Zone::unknown, pt::Zone::above_neck, pt::Zone::neck_to_hips, pt::Zone::below_hips})
    EXPECT_EQ(pt::parse_zone(pt::to_string(z)), z);
  for (const pt::Side side : {pt::Side::left, pt::Side::right}) EXPECT_EQ(pt::parse_side(pt::to_string(side)), side);
  EXPECT_FALSE(pt::parse_zone("command"));
  EXPECT_FALSE(pt::parse_zone(""));
  EXPECT_FALSE(pt::parse_side("Left"));
}

TEST(HandZones, HipsFromHipCentreOrBothHips) {
  pt::Body b = standing({0, 0, 0});
  b.hip_center = {};  // not tracked
  b.left_hip.z = 0.90;
  b.right_hip.z = 1.00;  // mean 0.95
  const auto zone_at = [&](double z) { return pt::hand_zone(joint({0.3, 0, z}), b, 0.5); };
  EXPECT_EQ(zone_at(0.951), pt::Zone::neck_to_hips);
  EXPECT_EQ(zone_at(0.949), pt::Zone::below_hips);
  b.right_hip.confidence = 0.2;  // one hip is not enough
  EXPECT_EQ(zone_at(1.2), pt::Zone::unknown);
  b.right_hip.confidence = 1;
  b.neck = {};
  EXPECT_EQ(zone_at(1.2), pt::Zone::unknown);
}

TEST(HandZones, PerHandInTheFrameAndWristStandsInForTheHand) {
  pt::Body b = standing();
  point(b.right, direction(0, 60));  // hand at 1.42 + 0.65 sin 60 = 1.98 m
  point(b.left, direction(-20, 0));  // hand at shoulder height, 1.42 m
  pt::FrameAnalysis f = pt::analyse(b, {});
  EXPECT_EQ(f.right_zone, pt::Zone::above_neck);
  EXPECT_EQ(f.left_zone, pt::Zone::neck_to_hips);
  b = standing();
  EXPECT_EQ(pt::analyse(b, {}).left_zone, pt::Zone::below_hips);
  b.left.hand = {};  // a skeleton without hands (ROS4HRI): the wrist, 0.85 m, decides
  b.left.wrist.z = 1.0;
  EXPECT_EQ(pt::analyse(b, {}).left_zone, pt::Zone::neck_to_hips);
  b.left.wrist = {};
  EXPECT_EQ(pt::analyse(b, {}).left_zone, pt::Zone::unknown);
}

// --- missing, weak and non-finite joints ---------------------------------------------------

TEST(PointingBadJoints, NeverPropagate) {
  struct Spoil {
    const char* what;
    void (*apply)(pt::Body&);
  };
  const Spoil spoils[] = {
      {"shoulder missing", [](pt::Body& b) { b.right.shoulder = {}; }},
      {"elbow missing", [](pt::Body& b) { b.right.elbow = {}; }},
      {"wrist missing", [](pt::Body& b) { b.right.wrist = {}; }},
      {"elbow weak", [](pt::Body& b) { b.right.elbow.confidence = 0.49; }},
      {"shoulder NaN", [](pt::Body& b) { b.right.shoulder.x = kNaN; }},
      {"wrist inf", [](pt::Body& b) { b.right.wrist.z = std::numeric_limits<double>::infinity(); }},
      {"elbow confidence NaN", [](pt::Body& b) { b.right.elbow.confidence = kNaN; }},
      {"all at one point",
       [](pt::Body& b) { b.right.elbow = b.right.wrist = b.right.hand = b.right.shoulder; }},
  };
  for (const Spoil& spoil : spoils) {
    pt::Tracker tracker;
    int reported = 0;
    for (int i = 0; i < 60; ++i) {
      pt::Body b = standing({}, i * kFrameNs);
      point(b.right, direction(25));
      spoil.apply(b);
      const pt::Update u = tracker.update(b);
      reported += u.pointing ? 1 : 0;
      EXPECT_FALSE(u.frame.right.tracked) << spoil.what;
      EXPECT_FALSE(u.frame.right.pointing) << spoil.what;
      EXPECT_FALSE(u.frame.pointing_arm.has_value()) << spoil.what;
      EXPECT_TRUE(std::isfinite(u.frame.right.angle)) << spoil.what;
    }
    EXPECT_EQ(reported, 0) << spoil.what;
  }
  // A hand not usable falls back to the wrist for the angle; a NaN hand never shows.
  pt::Body b = standing();
  point(b.right, direction(25));
  b.right.hand.y = kNaN;
  const pt::ArmPose pose = pt::measure_arm(b.right, {});
  EXPECT_TRUE(pose.pointing);
  EXPECT_NEAR(deg(pose.angle), 25, 1.0);
  // Zones of a NaN neck, NaN hand and wrist, or weak hips: unknown.
  pt::Body z = standing();
  z.neck.z = kNaN;
  EXPECT_EQ(pt::analyse(z, {}).left_zone, pt::Zone::unknown);
  z = standing();
  z.left.hand.z = kNaN;
  z.left.wrist.x = kNaN;
  EXPECT_EQ(pt::analyse(z, {}).left_zone, pt::Zone::unknown);
  EXPECT_EQ(pt::analyse(z, {}).right_zone, pt::Zone::below_hips);
  z = standing();
  z.hip_center.confidence = z.left_hip.confidence = 0.1;
  EXPECT_EQ(pt::analyse(z, {}).right_zone, pt::Zone::unknown);
  // An empty body: nothing anywhere.
  const pt::FrameAnalysis empty = pt::analyse(pt::Body{}, {});
  EXPECT_FALSE(empty.left.tracked || empty.right.tracked || empty.pointing_arm.has_value());
  EXPECT_EQ(empty.left_zone, pt::Zone::unknown);
}

TEST(PointingBadJoints, MinConfidenceIsTheThreshold) {
  pt::Body b = standing();
  point(b.right, direction(-15));
  b.right.wrist.confidence = 0.6;
  pt::Options o;
  EXPECT_TRUE(pt::measure_arm(b.right, o).pointing);
  EXPECT_NEAR(pt::measure_arm(b.right, o).joint_confidence, 0.6, 1e-12);
  o.min_confidence = 0.7;
  EXPECT_FALSE(pt::measure_arm(b.right, o).tracked);
  o.min_confidence = 0;  // even then, confidence 0 is "not tracked"
  b.right.wrist.confidence = 0;
  EXPECT_FALSE(pt::measure_arm(b.right, o).tracked);
}

TEST(PointingBody, JointNamesFillTheirSlots) {
  pt::Body b;
  EXPECT_TRUE(b.set("left_shoulder", {1, 2, 3, 0.9}));
  EXPECT_TRUE(b.set("right_hand", {4, 5, 6, 0.8}));
  EXPECT_TRUE(b.set("left_hip", {0, 0, 1, 1}));
  EXPECT_TRUE(b.set("neck", {0, 0, 1.5, 1}));
  EXPECT_TRUE(b.set("hip_center", {0, 0, 1, 1}));
  EXPECT_FALSE(b.set("left_knee", {0, 0, 0.5, 1}));
  EXPECT_FALSE(b.set("nose", {0, 0, 1.6, 1}));
  EXPECT_DOUBLE_EQ(b.left.shoulder.y, 2);
  EXPECT_DOUBLE_EQ(b.right.hand.z, 6);
  EXPECT_DOUBLE_EQ(b.left_hip.z, 1);
  EXPECT_DOUBLE_EQ(b.neck.z, 1.5);
  EXPECT_DOUBLE_EQ(b.right.shoulder.confidence, 0);  // untouched
}

// --- the plugin on the bus ------------------------------------------------------------------

namespace {

// The joints of a test body as a Skeleton message.
void fill(beckon_msg_Skeleton& s, const pt::Body& b, const std::string& body_id) {
  set_stamp(s.header, b.time_ns, "kinect_depth");
  assign(s.body_id, body_id);
  assign(s.source, "unit-test");
  const std::vector<std::pair<std::string_view, const pt::Joint*>> joints = {
      {"left_shoulder", &b.left.shoulder},
      {"left_elbow", &b.left.elbow},
      {"left_wrist", &b.left.wrist},
      {"left_hand", &b.left.hand},
      {"right_shoulder", &b.right.shoulder},
      {"right_elbow", &b.right.elbow},
      {"right_wrist", &b.right.wrist},
      {"right_hand", &b.right.hand},
      {"neck", &b.neck},
      {"head", &b.head},
      {"hip_center", &b.hip_center},
      {"left_hip", &b.left_hip},
      {"right_hip", &b.right_hip}};
  std::vector<std::string_view> names;
  std::vector<skeleton::JointValue> values;
  for (const auto& [name, j] : joints) {
    names.push_back(name);
    values.push_back({j->x, j->y, j->z, j->confidence});
  }
  skeleton::assign_joints(s, names, values);
}

struct SeenPointing {
  std::string body_id, hand, frame, source;
  double angle, confidence, held;
  Vec3 origin, ray;
  std::int64_t stamp;
};

struct SeenZones {
  std::string body_id, left, right;
};

}  // namespace

class GesturePointingPlugin : public PluginTest {
 protected:
  void SetUp() override { load_bundled("gesture_pointing"); }

  std::unique_ptr<host::Runtime> make(const std::string& params) {
    auto rt = runtime(instance(instance_, "gesture.pointing", params,
                               {{"skeleton", skeleton_topic_}, {"pointing", pointing_topic_}, {"zones", zones_topic_}}),
                      "replay", lossless({skeleton_topic_, pointing_topic_, zones_topic_}));
    pointings_ = lossless_reader<beckon_msg_Pointing>(*rt, pointing_topic_, BECKON_QOS_COMMAND);
    zones_ = lossless_reader<beckon_msg_HandZones>(*rt, zones_topic_, BECKON_QOS_STATE);
    return rt;
  }

  void drain(host::Runtime& rt) {
    for (int i = 0; i < 20; ++i) {  // DDS delivery of the last samples
      rt.spin(0.001);
      pointings_->take([&](const beckon_msg_Pointing& p) {
        seen_.push_back({std::string(str(p.body_id)), std::string(str(p.hand)),
                         std::string(str(p.header.frame_id_)), std::string(str(p.source)), p.angle,
                         p.confidence, p.held, Vec3{p.origin.x_, p.origin.y_, p.origin.z_},
                         Vec3{p.ray.x_, p.ray.y_, p.ray.z_}, stamp_ns(p.header)});
      });
      zones_->take([&](const beckon_msg_HandZones& z) {
        zones_seen_.push_back(
            {std::string(str(z.body_id)), std::string(str(z.left)), std::string(str(z.right))});
      });
    }
  }

  host::InstanceStatus status_of(host::Runtime& rt) const {
    for (const auto& s : rt.status())
      if (s.name == instance_) return s;
    ADD_FAILURE() << "no instance " << instance_;
    return {};
  }

  const std::string instance_ = "pointing_" + std::to_string(getpid());
  const std::string skeleton_topic_ = unique_topic("skeleton");
  const std::string pointing_topic_ = unique_topic("pointing");
  const std::string zones_topic_ = unique_topic("hand_zones");
  std::unique_ptr<TestReader<beckon_msg_Pointing>> pointings_;
  std::unique_ptr<TestReader<beckon_msg_HandZones>> zones_;
  std::vector<SeenPointing> seen_;
  std::vector<SeenZones> zones_seen_;
};

TEST_F(GesturePointingPlugin, SteadyPointingAndZonesOnTheBus) {
  auto rt = make("{hold_time: 0.5, steady_angle: 5}");
  ASSERT_TRUE(rt->start()) << status_of(*rt).error;
  const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  TestWriter<beckon_msg_Skeleton> writer(rt->participant(), skeleton_topic_, q.get());
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer.wait_for_readers(1));

  const Placement at{2.5, 0.4, rad(180)};  // facing the sensor
  std::int64_t t = 5'000'000'000;
  const auto send = [&](const std::string& body_id, const std::optional<Vec3>& right_arm) {
    pt::Body b = standing(at, t);
    if (right_arm) point(b.right, *right_arm);
    Sample<beckon_msg_Skeleton> s;
    fill(*s, b, body_id);
    ASSERT_TRUE(writer.write(*s));
    rt->spin(0.001);
  };
  // Body "1": 0.3 s at rest, then 1 s pointing 30 degrees to the right of the sensor's axis.
  // Body "2" at the same time: pointing left for 0.3 s only (never long enough).
  for (int i = 0; i < 9; ++i, t += kFrameNs) {
    send("1", std::nullopt);
    send("2", direction(-45));
  }
  for (int i = 0; i < 30; ++i, t += kFrameNs) {
    send("1", direction(30, -10));
    send("2", std::nullopt);
  }
  // A sample with a NaN joint: rejected and counted, changes nothing.
  {
    pt::Body b = standing(at, t);
    point(b.right, direction(-80));
    b.right.elbow.x = kNaN;
    Sample<beckon_msg_Skeleton> s;
    fill(*s, b, "1");
    ASSERT_TRUE(writer.write(*s));
    rt->spin(0.001);
  }
  drain(*rt);

  ASSERT_EQ(seen_.size(), 1u);
  const SeenPointing& p = seen_.front();
  EXPECT_EQ(p.body_id, "1");
  EXPECT_EQ(p.hand, "right");
  EXPECT_EQ(p.frame, "kinect_depth");
  EXPECT_EQ(p.source, instance_);
  EXPECT_NEAR(deg(p.angle), 30, 1.0);
  EXPECT_LT(angle_between_deg(p.ray, direction(30, -10)), 0.1);
  const Vec3 shoulder = place(at, {0, -0.18, 1.42});
  EXPECT_NEAR(p.origin.x, shoulder.x, 1e-6);
  EXPECT_NEAR(p.origin.y, shoulder.y, 1e-6);
  EXPECT_NEAR(p.origin.z, shoulder.z, 1e-6);
  EXPECT_GT(p.confidence, 0.9);
  EXPECT_LE(p.confidence, 1.0);
  EXPECT_GE(p.held, 0.5);
  EXPECT_LT(p.held, 0.6);
  EXPECT_GT(p.stamp, 5'000'000'000 + 9 * kFrameNs);

  // Body 1: both hands below the hips, then the right hand between neck and hips. Body 2: left
  // below the hips throughout, right between neck and hips, then back below.
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> by_body;
  for (const SeenZones& z : zones_seen_) by_body[z.body_id].emplace_back(z.left, z.right);
  using Zones = std::vector<std::pair<std::string, std::string>>;
  EXPECT_EQ(by_body["1"], (Zones{{"below_hips", "below_hips"}, {"below_hips", "neck_to_hips"}}));
  EXPECT_EQ(by_body["2"], (Zones{{"below_hips", "neck_to_hips"}, {"below_hips", "below_hips"}}));
  EXPECT_EQ(by_body.size(), 2u);

  const host::InstanceStatus s = status_of(*rt);
  EXPECT_EQ(s.rejected, 1u);
  EXPECT_EQ(s.state, host::State::active);
  EXPECT_TRUE(s.error.empty()) << s.error;
  rt->stop();
}

TEST_F(GesturePointingPlugin, ElbowHandParameterAndBadParameters) {
  auto rt = make("{vector: elbow-hand, hold_time: 0}");
  ASSERT_TRUE(rt->start()) << status_of(*rt).error;
  const host::QosPtr q = host::make_qos(BECKON_QOS_SENSOR);
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  TestWriter<beckon_msg_Skeleton> writer(rt->participant(), skeleton_topic_, q.get());
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer.wait_for_readers(1));
  pt::Body b = standing({}, 1'000'000'000);
  const Vec3 s = b.right.shoulder.position();
  const Vec3 e = along(s, direction(-60), 0.30);
  b.right.elbow = joint(e);
  b.right.wrist = joint(along(e, direction(-20), 0.27));
  b.right.hand = joint(along(e, direction(-20), 0.35));
  Sample<beckon_msg_Skeleton> sample;
  fill(*sample, b, "7");
  ASSERT_TRUE(writer.write(*sample));
  rt->spin(0.001);
  drain(*rt);
  ASSERT_EQ(seen_.size(), 1u);  // hold_time 0: the first pointing frame
  EXPECT_NEAR(deg(seen_.front().angle), -20, 1.0);
  rt->stop();

  // Outside the declared ranges or not one of the choices: refused before anything starts.
  for (const char* bad : {"{vector: wrist}", "{steady_angle: 0}", "{min_extension: 2}"}) {
    EXPECT_THROW(make(bad), host::ConfigError) << bad;
  }
}

namespace {

// The per-body table of fusion.handsequence and fusion.grounding: a new id takes the place of the
// body not heard from for longest.
TEST(BodyTable, ANewBodyEvictsTheOneNotHeardFromForLongest) {
  pt::BodyTable<int> bodies(2);
  int made = 0;
  const auto make = [&] { return ++made * 10; };
  EXPECT_EQ(bodies.of("a", make), 10);
  EXPECT_EQ(bodies.of("b", make), 20);
  bodies.of("a", make) += 1;  // heard again: b is now the oldest
  EXPECT_EQ(bodies.of("c", make), 30);
  EXPECT_EQ(bodies.size(), 2u);
  std::map<std::string, int> kept;
  bodies.for_each([&](const std::string& id, int v) { kept[id] = v; });
  EXPECT_EQ(kept, (std::map<std::string, int>{{"a", 11}, {"c", 30}}));
  EXPECT_EQ(bodies.of("b", make), 40) << "b was forgotten: a fresh state";
  bodies.clear();
  EXPECT_EQ(bodies.size(), 0u);
}

}  // namespace
