// Seed 003's deictic grounding end to end through `beckon eval scenario`: configs/deictic-sim.yaml
// (espeak-ng speech -> speech.pocketsphinx -> intent.grammar with deictic.gram; synthetic
// pointing -> fusion.grounding over world.objects -> backend.turtlebot -> rt/cmd_vel ->
// backend.diffdrive_sim) drives to the object pointed at, asks when the words and the pointing
// disagree and takes the spoken answer, and grounds the words alone; the path pictures show the
// world's objects. The same on the Scitos.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

TEST(DeicticScenario, PointedWordedAndAnsweredTargetsAreDrivenTo) {
  TempDir dir;
  const fs::path plots = dir.path() / "plots";
  const RunResult r =
      beckon({"eval", "scenario", (kSourceDir / "configs" / "scenarios" / "deictic.yaml").string(),
              "--json", "--jobs", "2", "--plot", plots.string()},
             dir, 600);
  ASSERT_FALSE(r.timed_out) << r.description;
  const Json report = json::parse(r.out);
  EXPECT_EQ(r.exit.code, 0) << r.out << r.err;
  EXPECT_EQ(number_at(report, "n"), std::optional<double>(3)) << r.out;
  EXPECT_EQ(number_at(report, "correct"), std::optional<double>(3)) << r.out;
  // Each case's one command names its target.
  std::vector<std::string> targets;
  for (const Json& c : json::to_array(report.at("cases")))
    for (const Json& command : json::to_array(c.at("commands"))) {
      const std::string text = json::to_string(command);
      const auto at = text.find("target=");
      targets.push_back(at == std::string::npos ? ""
                                                : text.substr(at + 7, text.find(' ', at) - at - 7));
    }
  EXPECT_EQ(targets, (std::vector<std::string>{"box_red", "box_blue", "chair_green"}));
  const fs::path png = plots / "deictic" / "that-one.png";
  ASSERT_TRUE(fs::exists(png)) << "no path picture";
  EXPECT_GT(fs::file_size(png), 1000u);
}

// The Scitos G5: "go over there" while pointing at the corridor's floor and "go to that door"
// while pointing at the office door, grounded before the interpreter, which sends the nav goal
// that backend.navigation_sim drives to (the final poses are checked).
TEST(DeicticScenario, TheScitosGoesWherePointedAndToThePointedDoor) {
  TempDir dir;
  const RunResult r = beckon(
      {"eval", "scenario", (kSourceDir / "configs" / "scenarios" / "scitos-deictic.yaml").string(),
       "--json", "--jobs", "2"},
      dir, 600);
  ASSERT_FALSE(r.timed_out) << r.description;
  const Json report = json::parse(r.out);
  EXPECT_EQ(r.exit.code, 0) << r.out << r.err;
  EXPECT_EQ(number_at(report, "correct"), std::optional<double>(2)) << r.out;
}

}  // namespace
}  // namespace beckon::itest
