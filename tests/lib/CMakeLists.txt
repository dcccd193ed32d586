# Tests of the libraries in lib/: no plugins, no DDS entities, fast. Every TEST is its own ctest
# entry (gtest_discover_tests), labelled unit, fast and lib.

# beckon_lib_test(NAME SOURCES src... LIBRARIES lib...)
function(beckon_lib_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${BECKON_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    BECKON_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BECKON_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  beckon_discover(${name} LIST ${name}_tests LABELS unit fast lib TIMEOUT 60)
endfunction()

beckon_lib_test(lib_geometry SOURCES test_geometry.cpp LIBRARIES beckon::geometry beckon::nav)
beckon_lib_test(lib_text SOURCES test_text.cpp LIBRARIES beckon::text)
beckon_lib_test(lib_files SOURCES test_files.cpp LIBRARIES beckon::files)
if(BECKON_WITH_PCL)
  beckon_lib_test(lib_handpose SOURCES test_handpose.cpp LIBRARIES beckon::handpose)
endif()
beckon_lib_test(lib_handsynth SOURCES test_handsynth.cpp LIBRARIES beckon::handsynth)
beckon_lib_test(lib_cloud SOURCES test_cloud.cpp LIBRARIES beckon::cloud)
beckon_lib_test(lib_deixis SOURCES test_deixis.cpp test_grounding.cpp LIBRARIES beckon::deixis beckon::text)
