# The decision core (no DDS, no clock) is a static library of its own so unit_fusion_integrator
# tests every rule directly; hidden symbols, so nothing of it is exported from the plugin.
add_library(fusion_integrator_core STATIC integrator.cpp)
target_include_directories(fusion_integrator_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(fusion_integrator_core PUBLIC cxx_std_20)
target_compile_options(fusion_integrator_core PRIVATE ${BECKON_WARNINGS})
set_target_properties(fusion_integrator_core PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
beckon_add_plugin(fusion_integrator SOURCES fusion_integrator.cpp LIBRARIES fusion_integrator_core)
