# A plugin built out of tree against an installed beckon:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/beckon/is/installed && cmake --build build
#   BECKON_PLUGIN_PATH=$PWD/build beckon check example.greeter
cmake_minimum_required(VERSION 3.22)
project(beckon_greeter LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(beckon 0.1 REQUIRED)

beckon_add_plugin(greeter SOURCES greeter.cpp)
target_compile_options(greeter PRIVATE -Wall -Wextra -Werror)

# The plugin's own test suite runs the conformance kit through GoogleTest.
find_package(GTest QUIET)
if(GTest_FOUND AND TARGET beckon::conformance_gtest)
  enable_testing()
  add_executable(greeter_conformance greeter_conformance_test.cpp)
  target_link_libraries(greeter_conformance PRIVATE beckon::conformance_gtest GTest::gtest_main)
  target_compile_definitions(greeter_conformance PRIVATE GREETER_LIBRARY="$<TARGET_FILE:greeter>")
  add_dependencies(greeter_conformance greeter)
  add_test(NAME greeter_conformance COMMAND greeter_conformance)
endif()
