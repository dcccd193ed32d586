// The conformance kit over every bundled plugin, found automatically: each plugin library the
// build made from plugins/ (BECKON_ITEST_BUNDLED_LIBS, set by CMake) and each type that
// `beckon plugins --json` lists must pass `beckon check`.
#include <gtest/gtest.h>

#include <cstdlib>
#include <set>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

std::vector<std::string> bundled_libraries() {
  std::vector<std::string> out;
  const char* env = std::getenv("BECKON_ITEST_BUNDLED_LIBS");
  std::string text = env ? env : "";
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find(':', start), text.size());
    if (end > start) out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// Every check of `beckon check --json` output passed; returns the types it covered.
std::set<std::string> passed_types(const RunResult& r) {
  std::set<std::string> types;
  Json reports;
  try {
    reports = json::parse(r.out);
  } catch (const JsonError& e) {
    ADD_FAILURE() << "check --json is not JSON: " << e.what() << "\n" << r.description;
    return types;
  }
  if (!reports.is_array() || reports.size() == 0) {
    ADD_FAILURE() << "no report\n" << r.description;
    return types;
  }
  for (const Json& rep : json::to_array(reports)) {
    const std::string type = string_at(rep, "type").value_or("?");
    const Json* passed = json::find(rep, "passed");
    EXPECT_TRUE(passed && passed->is_boolean() && json::to_bool(*passed)) << type << " is not conformant\n" << r.description;
    const Json* checks = json::find(rep, "checks");
    EXPECT_TRUE(checks && checks->is_array() && checks->size() >= 3) << type << ": too few checks\n" << r.description;
    if (checks && checks->is_array())
      for (const Json& c : json::to_array(*checks)) {
        const Json* ok = json::find(c, "passed");
        EXPECT_TRUE(ok && ok->is_boolean() && json::to_bool(*ok)) << type << ": " << json::dump(c);
      }
    types.insert(type);
  }
  return types;
}

TEST(Conformance, EveryBundledLibraryAndListedTypePasses) {
  TempDir dir;
  const std::vector<std::string> libs = bundled_libraries();
  ASSERT_FALSE(libs.empty()) << "BECKON_ITEST_BUNDLED_LIBS is not set (run through ctest)";

  // What the search path offers.
  const RunResult list = beckon({"plugins", "--json"}, dir);
  ASSERT_EQ(list.exit.code, 0) << list.description;
  std::map<std::string, std::string> library_of;  // type -> library
  const Json listed = json::parse(list.out);
  for (const Json& o : json::to_array(listed))
    library_of[string_at(o, "type").value_or("")] = string_at(o, "library").value_or("");

  // Each bundled library by file: all its types pass, and each is listed by `beckon plugins`.
  std::set<std::string> covered;
  for (const std::string& lib : libs) {
    SCOPED_TRACE(lib);
    const RunResult r = beckon({"check", lib, "--json"}, dir, 120);
    ASSERT_FALSE(r.timed_out) << r.description;
    EXPECT_EQ(r.exit.code, 0) << r.description;
    for (const std::string& type : passed_types(r)) {
      covered.insert(type);
      ASSERT_TRUE(library_of.count(type)) << type << " from " << lib << " is not found by `beckon plugins`";
      EXPECT_EQ(fs::weakly_canonical(library_of[type]), fs::weakly_canonical(lib)) << type;
    }
  }
  // Nothing is listed that the build did not make from plugins/ (each type is also checked by
  // name in the conformance.TYPE tests).
  for (const auto& [type, lib] : library_of) {
    SCOPED_TRACE(type);
    EXPECT_TRUE(covered.count(type)) << type << " (" << lib << ") is listed but was not built from plugins/";
  }
  for (const BundledType& t : kBundled) EXPECT_TRUE(covered.count(t.name)) << t.name << " was not checked";
}

// `beckon check` on something that is not a plugin: bad input, exit 2.
TEST(Conformance, CheckRejectsNonPlugins) {
  TempDir dir;
  const RunResult unknown = beckon({"check", "no.such_type"}, dir);
  EXPECT_EQ(unknown.exit.code, 2) << unknown.description;
  const fs::path junk = dir.write("libjunk.so", "not an ELF file");
  const RunResult bad_file = beckon({"check", junk.string()}, dir);
  EXPECT_EQ(bad_file.exit.code, 2) << bad_file.description;
  EXPECT_TRUE(contains(bad_file.err, "libjunk.so")) << bad_file.description;
}

}  // namespace
}  // namespace beckon::itest
