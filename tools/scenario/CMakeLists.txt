# Scenarios (docs/scenarios.md): the format, the tracks a case becomes and the checks, as a
# static library the unit tests link, and `beckon eval scenario` (beckon-eval-scenario).
add_library(beckon_scenario STATIC scenario.cpp)
target_include_directories(beckon_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(beckon_scenario PUBLIC beckon_dtw beckon_sdk PRIVATE beckon::audio yaml-cpp)
target_compile_options(beckon_scenario PRIVATE ${BECKON_WARNINGS})

add_executable(beckon-eval-scenario eval_scenario.cpp)
target_link_libraries(beckon-eval-scenario PRIVATE beckon_scenario beckon_eval_plot Threads::Threads)
target_compile_options(beckon-eval-scenario PRIVATE ${BECKON_WARNINGS})
install(TARGETS beckon-eval-scenario RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(beckon-scenario scenario_tool.cpp)
target_link_libraries(beckon-scenario PRIVATE beckon_scenario)
target_compile_options(beckon-scenario PRIVATE ${BECKON_WARNINGS})
install(TARGETS beckon-scenario RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_compile_definitions(beckon-scenario PRIVATE BECKON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
