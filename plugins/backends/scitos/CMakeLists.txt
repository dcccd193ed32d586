# backend.scitos: the Scitos G5 backend. Its motor safety is a static library without DDS that
# unit_scitos_safety tests directly.
add_library(scitos_core STATIC safety.cpp)
target_include_directories(scitos_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(scitos_core PUBLIC cxx_std_20)
target_compile_options(scitos_core PRIVATE ${BECKON_WARNINGS})
set_target_properties(scitos_core PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
beckon_add_plugin(scitos SOURCES scitos.cpp LIBRARIES scitos_core)
