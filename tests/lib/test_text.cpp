// beckon::text: diagnostics, fixed decimals, "did you mean".
#include <gtest/gtest.h>

#include "beckon/text/diagnostic.hpp"
#include "beckon/text/format.hpp"

namespace beckon::text {
namespace {

TEST(Diagnostic, PrintsLikeACompiler) {
  EXPECT_EQ((Diagnostic{"a.yaml", 3, 7, "unknown key 'nmae'"}).str(), "a.yaml:3:7: error: unknown key 'nmae'");
  EXPECT_EQ((Diagnostic{"a.yaml", 0, 0, "cannot read"}).str(), "a.yaml: error: cannot read");
  const DiagnosticError e({{"a", 1, 2, "x"}, {"b", 3, 4, "y"}});
  EXPECT_STREQ(e.what(), "a:1:2: error: x\nb:3:4: error: y\n");
  ASSERT_EQ(e.diagnostics().size(), 2u);
  EXPECT_EQ(e.diagnostics()[1].line, 3);
}

TEST(Format, FixedNeverWritesMinusZero) {
  EXPECT_EQ(fixed(1.23456, 2), "1.23");
  EXPECT_EQ(fixed(-0.0004, 3), "0.000");
  EXPECT_EQ(fixed(-0.0006, 3), "-0.001");
  EXPECT_EQ(fixed(-2, 0), "-2");
}

TEST(Format, DecimalDropsTrailingZeros) {
  EXPECT_EQ(decimal(2.5, 3), "2.5");
  EXPECT_EQ(decimal(3, 3), "3");
  EXPECT_EQ(decimal(-18.4349, 2), "-18.43");
  EXPECT_EQ(decimal(-0.0004, 3), "0");
  EXPECT_EQ(decimal(120, 0), "120") << "no decimal point: the zeros are the number's";
}

TEST(Format, NearestNamesBestFirstAndNotTooFar) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  const std::vector<std::string> types = {"backend.turtlebot", "backend.diffdrive_sim", "text.console"};
  const std::vector<std::string> near = nearest("backend.turtlebto", types);
  ASSERT_FALSE(near.empty());
  EXPECT_EQ(near.front(), "backend.turtlebot");
  EXPECT_TRUE(nearest("zzz", types).empty());
  EXPECT_EQ(nearest("text.consol", types, 1), std::vector<std::string>{"text.console"});
}

TEST(Split, NonEmptyItemsInOrder) {
  EXPECT_EQ(split("closed,one,,five", ','), (std::vector<std::string>{"closed", "one", "five"}));
  EXPECT_EQ(split(",a,", ','), std::vector<std::string>{"a"});
  EXPECT_TRUE(split("", ',').empty());
  EXPECT_EQ(split("a:b", ':'), (std::vector<std::string>{"a", "b"}));
}

}  // namespace
}  // namespace beckon::text
