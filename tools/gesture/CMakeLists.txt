# `beckon gesture train|synthetic|info`: template databases for gesture.dtw (the synthetic
# gestures come from the scenarios' library, when the build has it).
beckon_tool(beckon-gesture SOURCES gesture_tool.cpp LIBRARIES beckon::cli beckon::gesture)
if(TARGET beckon_scenario)
  target_link_libraries(beckon-gesture PRIVATE beckon_scenario)
  target_compile_definitions(beckon-gesture PRIVATE BECKON_GESTURE_SYNTHETIC=1)
else()
  target_compile_definitions(beckon-gesture PRIVATE BECKON_GESTURE_SYNTHETIC=0)
endif()
