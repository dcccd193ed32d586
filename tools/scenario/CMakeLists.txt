# Scenarios (docs/scenarios.md): the format, the tracks a case becomes and the checks, as a
# static library (beckon eval scenario and the unit tests), and `beckon scenario`.
add_library(beckon_scenario STATIC scenario.cpp)
target_include_directories(beckon_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(beckon_scenario PUBLIC beckon::skeleton beckon::sdk PRIVATE beckon::audio beckon::recording yaml-cpp)
target_compile_options(beckon_scenario PRIVATE ${BECKON_WARNINGS})

beckon_tool(beckon-scenario SOURCES scenario_tool.cpp LIBRARIES beckon::cli beckon_scenario beckon::gesture)
target_compile_definitions(beckon-scenario PRIVATE BECKON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
