// `beckon eval pointing` on the team's VR pointing recordings (../shared/data/pointing): skipped
// with a message when they are absent; a folder without trials is a clear error either way.
#include <gtest/gtest.h>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

const fs::path kVrPointing =
    kSourceDir / ".." / "shared" / "data" / "pointing" / "vr-pointing" / "data";

TEST(PointingEval, GroundsRealPointingAmongCandidatesAndSpeechHelps) {
  if (!fs::is_directory(kVrPointing))
    GTEST_SKIP() << kVrPointing.string() << " is not here (the team's data)";
  TempDir dir;
  const auto run = [&](std::vector<std::string> more) {
    std::vector<std::string> args = {"eval",      "pointing", "--data",   kVrPointing.string(),
                                     "--objects", "12",       "--spread", "180",
                                     "--json"};
    args.insert(args.end(), more.begin(), more.end());
    const RunResult r = beckon(args, dir, 120);
    EXPECT_EQ(r.exit.code, 0) << r.err;
    return json::parse(r.out);
  };
  const Json gesture = run({}), both = run({"--speech"});
  for (const char* key : {"n", "correct", "accuracy", "sigma_deg", "clarifications", "ms_p95"})
    EXPECT_TRUE(number_at(gesture, key)) << key << " missing: " << json::dump(gesture);
  EXPECT_GT(*number_at(gesture, "n"), 1000) << "the calibration trials of every participant here";
  EXPECT_GT(*number_at(gesture, "accuracy"), 0.5) << "far above chance (1 in 12)";
  EXPECT_GT(*number_at(both, "accuracy"), *number_at(gesture, "accuracy"))
      << "a spoken colour helps";
  EXPECT_LT(*number_at(both, "clarifications"), *number_at(gesture, "clarifications"));
  // The bias and sigma fitted on the other participants (leave one out) take out the people's
  // systematic offset: sharper probabilities, so far fewer questions, and no fewer right.
  const Json fitted = run({"--speech", "--fit", "bias"});
  EXPECT_LT(*number_at(fitted, "sigma_deg"), 20) << "the eye-fingertip ray is sharper than 29 deg";
  EXPECT_LT(*number_at(fitted, "clarifications"), *number_at(both, "clarifications") / 2);
  EXPECT_GE(*number_at(fitted, "accuracy"), *number_at(both, "accuracy") - 0.01);
  EXPECT_TRUE(number_at(fitted, "correct_without_asking"));
  // Bad options are refused.
  const RunResult bad =
      beckon({"eval", "pointing", "--data", kVrPointing.string(), "--ray", "nose"}, dir);
  EXPECT_EQ(bad.exit.code, 2) << bad.err;
}

TEST(PointingEval, AFolderWithoutTrialsIsNamed) {
  TempDir dir;
  const RunResult r = beckon({"eval", "pointing", "--data", dir.path().string()}, dir);
  EXPECT_EQ(r.exit.code, 2);
  EXPECT_NE(r.err.find("no VRpoint_*.tsv trial files"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace beckon::itest
