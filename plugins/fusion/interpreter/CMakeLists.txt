# fusion.interpreter. The map of known rooms: a static library with no DDS that unit_rooms tests
# directly.
add_library(interpreter_rooms STATIC rooms.cpp)
target_include_directories(interpreter_rooms PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(interpreter_rooms PUBLIC cxx_std_20)
target_compile_options(interpreter_rooms PRIVATE ${BECKON_WARNINGS})
target_link_libraries(interpreter_rooms PRIVATE yaml-cpp)
set_target_properties(interpreter_rooms PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# The interpreter's decisions (slots + pose -> action and reply), no DDS either: unit_interpreter.
add_library(interpreter_core STATIC interpreter.cpp)
target_include_directories(interpreter_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(interpreter_core PRIVATE ${BECKON_WARNINGS})
target_link_libraries(interpreter_core PUBLIC interpreter_rooms)
set_target_properties(interpreter_core PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
beckon_add_plugin(interpreter SOURCES interpreter_plugin.cpp LIBRARIES interpreter_core)
