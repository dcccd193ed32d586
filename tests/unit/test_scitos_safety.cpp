// backend.scitos's motor safety (plugins/backends/scitos/safety.hpp): limits, non-finite input,
// and the latched stop that only an explicit reset with every hazard cleared releases.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "safety.hpp"

using namespace beckon::scitos;

namespace {

TEST(ScitosSafety, CommandsStayWithinTheLimitsKeepingTheirCurvature) {
  const MotorSafety s;
  const Velocity ok = s.command({0.5, 1.0});
  EXPECT_DOUBLE_EQ(ok.linear, 0.5);
  EXPECT_DOUBLE_EQ(ok.angular, 1.0);
  const Velocity fast = s.command({2.8, 1.0});  // twice the linear limit: both halved
  EXPECT_DOUBLE_EQ(fast.linear, 1.4);
  EXPECT_DOUBLE_EQ(fast.angular, 0.5);
  const Velocity spin = s.command({0, -10});
  EXPECT_DOUBLE_EQ(spin.angular, -3.49);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const Velocity bad : {Velocity{nan, 0}, Velocity{0, inf}, Velocity{-inf, 1}}) {
    const Velocity v = s.command(bad);
    EXPECT_EQ(v.linear, 0);
    EXPECT_EQ(v.angular, 0);
  }
}

TEST(ScitosSafety, TheStopIsLatchedUntilAResetWithEveryHazardCleared) {
  MotorSafety s;
  EXPECT_TRUE(s.may_navigate());
  EXPECT_TRUE(s.hazard("bumper", true));  // engaged now: the caller cancels navigation
  EXPECT_FALSE(s.hazard("emergency button", true));  // already stopped
  EXPECT_TRUE(s.state().stopped);
  EXPECT_EQ(s.state().reason, "bumper");
  EXPECT_FALSE(s.may_navigate());
  EXPECT_EQ(s.command({0.3, 0}).linear, 0);  // every motion dropped
  std::string why;
  EXPECT_FALSE(s.reset(&why));
  EXPECT_EQ(why, "cannot reset: bumper, emergency button are still active");
  s.hazard("bumper", false);
  EXPECT_TRUE(s.state().stopped);  // cleared hazards do not release it by themselves
  EXPECT_FALSE(s.reset(&why));
  EXPECT_EQ(why, "cannot reset: emergency button is still active");
  s.hazard("emergency button", false);
  EXPECT_EQ(s.command({0.3, 0}).linear, 0);  // still latched
  EXPECT_TRUE(s.reset(&why));
  EXPECT_FALSE(s.state().stopped);
  EXPECT_DOUBLE_EQ(s.command({0.3, 0}).linear, 0.3);
  // A spoken emergency stop latches too, with no hazard to wait for.
  EXPECT_TRUE(s.engage("spoken emergency stop"));
  EXPECT_FALSE(s.may_navigate());
  EXPECT_TRUE(s.reset());
  EXPECT_TRUE(s.may_navigate());
}

}  // namespace
