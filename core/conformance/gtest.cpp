#include "beckon/conformance_gtest.hpp"

namespace beckon::conformance {

void expect_conformant(const std::string& target) {
  std::vector<Report> reports;
  try {
    reports = check(target);
  } catch (const std::exception& e) {
    FAIL() << "cannot check " << target << ": " << e.what();
  }
  ASSERT_FALSE(reports.empty()) << target << " provides no plugin types";
  for (const Report& r : reports)
    for (const CheckResult& c : r.results) EXPECT_TRUE(c.passed) << r.type_name << ": " << c.check << ": " << c.detail;
}

}  // namespace beckon::conformance
