// beckon::geometry and the motion part of beckon::nav: angles, poses, the ROS messages that carry
// them, and the unicycle kinematics the simulated robots move by.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "beckon/geometry/ros.hpp"
#include "beckon/nav/motion.hpp"

namespace beckon::geometry {
namespace {

TEST(Angles, DegreesAndRadiansRoundTrip) {
  EXPECT_DOUBLE_EQ(radians(180), kPi);
  EXPECT_DOUBLE_EQ(degrees(kPi / 2), 90);
  EXPECT_NEAR(degrees(radians(37.5)), 37.5, 1e-12);
}

TEST(Angles, WrapIntoHalfOpenTurn) {
  EXPECT_NEAR(wrap_radians(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_radians(-5 * kPi / 2), -kPi / 2, 1e-12);
  // Half a turn is +pi (+180), from either side: a turn by it is never taken the long way.
  EXPECT_DOUBLE_EQ(wrap_radians(-kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_radians(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_degrees(-180), 180);
  EXPECT_DOUBLE_EQ(wrap_degrees(540), 180);
  EXPECT_DOUBLE_EQ(wrap_degrees(-190), 170);
  EXPECT_DOUBLE_EQ(wrap_degrees(359), -1);
}

TEST(Pose, ComposeTurnsTheOffsetByTheHeading) {
  const Pose2D facing_y{1, 2, kPi / 2};
  const Pose2D ahead = compose(facing_y, 3, 0);
  EXPECT_NEAR(ahead.x, 1, 1e-12);
  EXPECT_NEAR(ahead.y, 5, 1e-12);
  const Pose2D left = compose(facing_y, 0, 1);  // left of +y is -x
  EXPECT_NEAR(left.x, 0, 1e-12);
  EXPECT_NEAR(left.y, 2, 1e-12);
  EXPECT_DOUBLE_EQ(left.yaw, kPi / 2);
}

// The planar pose helpers of ros.hpp: yaw from any non-zero quaternion, poses only in the frame
// asked for.
TEST(Msgs, PlanarPoseFromOdometry) {
  Sample<nav_msgs_msg_dds__Odometry_> o;
  set_stamp(o->header_, 0, "map");
  o->pose_.pose_.position_.x_ = 2;
  o->pose_.pose_.position_.y_ = -1;
  o->pose_.pose_.orientation_ = yaw_quaternion(2.5);
  std::string why;
  auto pose = planar_pose(*o, "map", &why);
  ASSERT_TRUE(pose) << why;
  EXPECT_DOUBLE_EQ(pose->x, 2);
  EXPECT_NEAR(pose->yaw, 2.5, 1e-12);
  o->pose_.pose_.orientation_.z_ *= 3;  // not unit: the same yaw
  o->pose_.pose_.orientation_.w_ *= 3;
  EXPECT_NEAR(planar_pose(*o, "map")->yaw, 2.5, 1e-12);
  EXPECT_FALSE(planar_pose(*o, "odom", &why));
  EXPECT_EQ(why, "frame 'map' is not 'odom'");
  o->pose_.pose_.orientation_ = {};
  EXPECT_FALSE(planar_pose(*o, "map", &why));
  EXPECT_EQ(why, "non-finite pose or zero quaternion");
  o->pose_.pose_.orientation_.w_ = 1;
  o->pose_.pose_.position_.x_ = std::nan("");
  EXPECT_FALSE(planar_pose(*o, "map"));
}

}  // namespace
}  // namespace beckon::geometry

namespace beckon::nav {
namespace {

TEST(Motion, RampMovesAtMostOneStep) {
  EXPECT_DOUBLE_EQ(ramp(0, 1, 0.25), 0.25);
  EXPECT_DOUBLE_EQ(ramp(0.9, 1, 0.25), 1);
  EXPECT_DOUBLE_EQ(ramp(0, -1, 0.25), -0.25);
}

TEST(Motion, DriveFollowsTheExactArc) {
  const geometry::Pose2D start{0, 0, 0};
  const geometry::Pose2D straight = drive(start, 0.5, 0, 2);
  EXPECT_NEAR(straight.x, 1, 1e-12);
  EXPECT_NEAR(straight.y, 0, 1e-12);
  // A quarter circle of radius 1 (v = 1 m/s, w = 1 rad/s for pi/2 s) ends at (1, 1), facing +y,
  // in one step as in many.
  const geometry::Pose2D quarter = drive(start, 1, 1, geometry::kPi / 2);
  EXPECT_NEAR(quarter.x, 1, 1e-12);
  EXPECT_NEAR(quarter.y, 1, 1e-12);
  EXPECT_NEAR(quarter.yaw, geometry::kPi / 2, 1e-12);
  geometry::Pose2D stepped = start;
  for (int i = 0; i < 1000; ++i) stepped = drive(stepped, 1, 1, geometry::kPi / 2000);
  EXPECT_NEAR(stepped.x, 1, 1e-9);
  EXPECT_NEAR(stepped.y, 1, 1e-9);
  // Turning in place moves nothing but the heading, which stays within one turn.
  const geometry::Pose2D spun = drive(start, 0, 2, 3);
  EXPECT_DOUBLE_EQ(spun.x, 0);
  EXPECT_NEAR(spun.yaw, geometry::wrap_radians(6), 1e-12);
}

TEST(Motion, BrakingSpeedsStopWithinTheDistance) {
  EXPECT_DOUBLE_EQ(stopping_speed(2, 1), 2);  // sqrt(2 a d)
  EXPECT_DOUBLE_EQ(stopping_speed(-1, 1), 0);
  // Stepping at the discrete braking speed and braking at accel covers no more than what is
  // left, and not much less.
  const double accel = 0.8, dt = 0.02;
  for (const double remaining : {0.001, 0.05, 0.3, 1.0, 2.5}) {
    double v = braking_speed(remaining, accel, dt), covered = 0;
    while (v > 0) {
      covered += v * dt;
      v -= accel * dt;
    }
    EXPECT_LE(covered, remaining + 1e-12) << remaining;
    EXPECT_GE(covered, remaining - accel * dt * dt * 2) << remaining;
  }
  EXPECT_DOUBLE_EQ(braking_speed(0, accel, dt), 0);
}

}  // namespace
}  // namespace beckon::nav
