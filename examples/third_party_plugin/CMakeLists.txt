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
