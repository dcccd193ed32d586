# backend.navigation_sim: a robot with a navigation stack, simulated on an occupancy map. Its core
# (map_server maps read with OpenCV, A* paths) is a static library without DDS that unit_occupancy
# tests directly; OpenCV's headers stay private to it (Debian's core/imgcodecs packages have no
# CMake config).
find_path(NAV_OPENCV_INCLUDE_DIR opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(NAV_OPENCV_CORE opencv_core REQUIRED)
find_library(NAV_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)
add_library(navigation_core STATIC occupancy.cpp)
target_include_directories(navigation_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(navigation_core SYSTEM PRIVATE ${NAV_OPENCV_INCLUDE_DIR})
target_compile_features(navigation_core PUBLIC cxx_std_20)
target_compile_options(navigation_core PRIVATE ${BECKON_WARNINGS})
target_link_libraries(navigation_core PRIVATE yaml-cpp ${NAV_OPENCV_IMGCODECS} ${NAV_OPENCV_CORE})
set_target_properties(navigation_core PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
beckon_add_plugin(navigation_sim SOURCES navigation_sim.cpp LIBRARIES navigation_core)
