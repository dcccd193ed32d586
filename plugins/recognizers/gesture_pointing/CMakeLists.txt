# The geometry (pointing angle, ray, arm choice, steadiness, hand zones) is a static library of its
# own so unit_gesture_pointing and the benchmarks call it without DDS; hidden symbols, so nothing
# of it is exported from the plugin.
add_library(gesture_pointing_core STATIC pointing.cpp)
target_include_directories(gesture_pointing_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(gesture_pointing_core PUBLIC cxx_std_20)
target_compile_options(gesture_pointing_core PRIVATE ${BECKON_WARNINGS})
set_target_properties(gesture_pointing_core PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
beckon_add_plugin(gesture_pointing SOURCES gesture_pointing.cpp LIBRARIES gesture_pointing_core)
