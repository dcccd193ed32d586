# backend.scitos (issue 6, in progress): so far its motor safety and the navigation simulator's core — map_server
# occupancy maps read with OpenCV and A* paths — as a static library unit_occupancy tests.
# OpenCV's headers stay private to it (Debian's core/imgcodecs packages have no CMake config).
find_path(SCITOS_OPENCV_INCLUDE_DIR opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(SCITOS_OPENCV_CORE opencv_core REQUIRED)
find_library(SCITOS_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)
add_library(scitos_core STATIC occupancy.cpp safety.cpp)
target_include_directories(scitos_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(scitos_core SYSTEM PRIVATE ${SCITOS_OPENCV_INCLUDE_DIR})
target_compile_features(scitos_core PUBLIC cxx_std_20)
target_compile_options(scitos_core PRIVATE ${BECKON_WARNINGS})
target_link_libraries(scitos_core PRIVATE yaml-cpp ${SCITOS_OPENCV_IMGCODECS} ${SCITOS_OPENCV_CORE})
set_target_properties(scitos_core PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
