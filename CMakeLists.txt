cmake_minimum_required(VERSION 3.22)
project(beckon VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(BECKON_WERROR "Treat warnings as errors" ON)
option(BECKON_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BECKON_BUILD_TESTS "Build the tests" ON)
option(BECKON_BUILD_BENCH "Build the benchmarks" ON)

include(GNUInstallDirs)
# Build tree mirrors the install tree so the host finds plugins the same way in both:
# <prefix>/bin/beckon looks in <prefix>/lib/beckon/plugins.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(BECKON_PLUGIN_SUBDIR lib/beckon/plugins)
set(BECKON_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/${BECKON_PLUGIN_SUBDIR})
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN/../../${CMAKE_INSTALL_LIBDIR};$ORIGIN/../lib;$ORIGIN/../..")
set(CMAKE_BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")

set(BECKON_WARNINGS -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor)
if(BECKON_WERROR)
  list(APPEND BECKON_WARNINGS -Werror)
endif()
if(BECKON_SANITIZE)
  # GCC 12 reports false maybe-uninitialized warnings inside <regex> under ASan.
  list(APPEND BECKON_WARNINGS -Wno-maybe-uninitialized)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan, Eigen switches to its own aligned allocator, while Debian's PCL (built without
  # ASan) frees with free(): a cloud allocated on one side and freed on the other crashes. glibc's
  # malloc is 16-byte aligned on x86-64, so tell Eigen to use it, as PCL's build does.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

include(cmake/BeckonDependencies.cmake)

if(BECKON_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

# Layers (docs/architecture.md): sdk <- lib <- plugins, core, tools.
add_subdirectory(sdk)
add_subdirectory(lib)
add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(tools)

if(BECKON_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(BECKON_BUILD_BENCH)
  add_subdirectory(bench)
endif()

install(EXPORT beckonTargets NAMESPACE beckon:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/beckon)
