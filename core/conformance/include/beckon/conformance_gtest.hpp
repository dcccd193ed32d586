// Run the conformance kit inside a GoogleTest suite:
//
//   #include <beckon/conformance_gtest.hpp>
//   BECKON_CONFORMANCE_TEST(MyPlugin, "/path/to/libbeckon_my_plugin.so")
//
// Link beckon::conformance_gtest. Each check of each type becomes one expectation, with the
// check's detail as the failure message.
#pragma once

#include <gtest/gtest.h>

#include "beckon/conformance.hpp"

namespace beckon::conformance {
void expect_conformant(const std::string& target);
}

#define BECKON_CONFORMANCE_TEST(SUITE, TARGET) \
  TEST(SUITE, Conformance) { ::beckon::conformance::expect_conformant(TARGET); }
