// The conformance kit as part of the plugin's own GoogleTest suite: one line.
#include <beckon/conformance_gtest.hpp>

BECKON_CONFORMANCE_TEST(Greeter, GREETER_LIBRARY)
