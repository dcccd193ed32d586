// The beckon conformance kit: checks one plugin library or type against the plugin contract.
// Used by `beckon check` and, through conformance_gtest.hpp, by third parties' own test suites.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace beckon::conformance {

struct CheckResult {
  std::string check;   // "descriptor", "parameter schema", "lifecycle x10", ...
  bool passed = false;
  std::string detail;  // what failed, or what was exercised
};

struct Report {
  std::string type_name;
  std::string library;
  std::vector<CheckResult> results;
  bool passed() const {
    for (const CheckResult& r : results)
      if (!r.passed) return false;
    return !results.empty();
  }
};

// target: a library file (every type in it is checked) or a plugin type name found on the
// search path. Throws std::runtime_error when the target cannot be found or loaded.
std::vector<Report> check(const std::string& target);

// The checks, in order, as they appear in reports.
std::vector<std::string> check_names();

}  // namespace beckon::conformance
