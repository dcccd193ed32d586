# Integration tests: the beckon CLI as users run it, in separate processes, over DDS on loopback.
# Every test gets BECKON_TEST_ENV and uses its own DDS domain, so `ctest -j` is safe.

add_executable(beckon_integration_tests
  support/process.cpp
  support/beckon_env.cpp
  cli_test.cpp
  cli_commands_test.cpp
  bus_test.cpp
  replay_test.cpp
  conformance_test.cpp
  grammar_cli_test.cpp
  pointing_eval_test.cpp
  deictic_scenario_test.cpp
  speech_eval_test.cpp
  gesture_test.cpp
  turtlebot_test.cpp
  scitos_test.cpp)
target_include_directories(beckon_integration_tests PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/sdk/include)  # beckon/json.hpp only (header-only); nothing of beckon is linked
target_link_libraries(beckon_integration_tests PRIVATE beckon::files GTest::gtest GTest::gtest_main Threads::Threads)
target_compile_options(beckon_integration_tests PRIVATE ${BECKON_WARNINGS})
target_compile_definitions(beckon_integration_tests PRIVATE
  BECKON_EXE="$<TARGET_FILE:beckon>"
  BECKON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The tests spawn these; build them first.
add_dependencies(beckon_integration_tests beckon beckon-eval beckon-gesture
  beckon-scenario beckon-plot beckon-grammar)

# The bundled plugin libraries: every MODULE target defined under plugins/ (found by walking the
# directory tree, so a new plugin is covered without editing this file).
function(beckon_collect_plugin_targets dir out)
  set(found)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "MODULE_LIBRARY")
      list(APPEND found ${t})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    beckon_collect_plugin_targets(${sub} sub_found)
    list(APPEND found ${sub_found})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()
beckon_collect_plugin_targets(${PROJECT_SOURCE_DIR}/plugins BECKON_BUNDLED_PLUGIN_TARGETS)
set(bundled_files)
foreach(t ${BECKON_BUNDLED_PLUGIN_TARGETS})
  list(APPEND bundled_files "$<TARGET_FILE:${t}>")
  add_dependencies(beckon_integration_tests ${t})
endforeach()
list(JOIN bundled_files ":" bundled_path)

# Every GoogleTest case is its own ctest entry, integration.Suite.Case (found by
# gtest_discover_tests: a new TEST needs no line here). Three groups by what they need: the
# speech ones decode with pocketsphinx (label speech, long timeouts: the shared-recordings
# scenario takes minutes), the whole conformance sweep (label conformance), and the rest.
set(integration_env "${BECKON_TEST_ENV};BECKON_ITEST_BUNDLED_LIBS=${bundled_path}")
set(speech_cases "EvalSpeech.ScoresRecordingsAndNamesEveryBadFile:SpeechDeployment.*:TurtleBotSim.*:Scenarios.*:Scitos.TheSpokenAndTypedDemoSessionRuns:DeicticScenario.*")
set(conformance_cases "Conformance.EveryBundledLibraryAndListedTypePasses")
beckon_discover(beckon_integration_tests LIST integration_speech PREFIX integration FILTER "${speech_cases}"
  TIMEOUT 900 LABELS integration speech ENVIRONMENT ${integration_env})
beckon_discover(beckon_integration_tests LIST integration_conformance PREFIX integration FILTER "${conformance_cases}"
  TIMEOUT 300 LABELS integration conformance ENVIRONMENT ${integration_env})
beckon_discover(beckon_integration_tests LIST integration_other PREFIX integration
  FILTER "-${speech_cases}:${conformance_cases}" TIMEOUT 300 LABELS integration ENVIRONMENT ${integration_env})

# The conformance kit: every bundled type by name, the way a user certifies an installed plugin.
foreach(type text.console audio.file audio.alsa intent.keywords intent.grammar speech.pocketsphinx backend.diffdrive_sim backend.turtlebot output.espeak audio.direction skeleton.file replay.file gesture.dtw gesture.pointing skeleton.openni2 fusion.integrator
    fusion.interpreter backend.scitos backend.navigation_sim fusion.handsequence world.objects fusion.grounding)
  add_test(NAME conformance.${type} COMMAND beckon check ${type})
  set_tests_properties(conformance.${type} PROPERTIES
    ENVIRONMENT "${BECKON_TEST_ENV}" LABELS "integration;conformance" TIMEOUT 120)
endforeach()

# The out-of-tree example against a clean install prefix
add_test(NAME integration.install.third_party_example
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_example.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(integration.install.third_party_example PROPERTIES
  ENVIRONMENT "${BECKON_TEST_ENV}" LABELS "integration" TIMEOUT 300
  # It installs the whole build tree, so it must see it complete; it also uses both cores.
  PROCESSORS 2)
# The minimal build (every optional library OFF) builds and runs the demo
add_test(NAME build.minimal
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/build/minimal_build.sh ${CMAKE_COMMAND} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/minimal)
set_tests_properties(build.minimal PROPERTIES LABELS "build" TIMEOUT 1500 PROCESSORS 2)
# backend.turtlebot and backend.scitos against ROS 2 peers in C (tests/interop: Cyclone DDS C API
# and ROS 2 IDL only).
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/interop ${CMAKE_CURRENT_BINARY_DIR}/interop)
add_dependencies(beckon_integration_tests ros2_peer scitos_peer)
target_compile_definitions(beckon_integration_tests PRIVATE BECKON_ROS2_PEER="$<TARGET_FILE:ros2_peer>"
  BECKON_SCITOS_PEER="$<TARGET_FILE:scitos_peer>")
# backend.charlie against backend.charlie_sim over a real WebSocket (integration.Charlie.*); the
# test's own raw client and hang-up server use Boost.Beast as the plugins do.
if(BECKON_WITH_BEAST)
  target_sources(beckon_integration_tests PRIVATE charlie_test.cpp)
  target_link_libraries(beckon_integration_tests PRIVATE beckon_dep::beast)
  foreach(type backend.charlie backend.charlie_sim)
    add_test(NAME conformance.${type} COMMAND beckon check ${type})
    set_tests_properties(conformance.${type} PROPERTIES
      ENVIRONMENT "${BECKON_TEST_ENV}" LABELS "integration;conformance" TIMEOUT 120)
  endforeach()
endif()
# The point-cloud sensors, checked by name like the bundled types above.
set(cloud_types)
if(BECKON_WITH_OPENNI2)
  list(APPEND cloud_types cloud.openni2)
endif()
if(BECKON_WITH_PCL)
  list(APPEND cloud_types cloud.file gesture.handpose cloud.synthetic)
endif()
foreach(type ${cloud_types})
  add_test(NAME conformance.${type} COMMAND beckon check ${type})
  set_tests_properties(conformance.${type} PROPERTIES
    ENVIRONMENT "${BECKON_TEST_ENV}" LABELS "integration;conformance" TIMEOUT 120)
endforeach()
# Clouds through the CLI: cloud.file, beckon record, beckon play and replay.file.
if(BECKON_WITH_PCL)
  target_sources(beckon_integration_tests PRIVATE cloud_test.cpp)
  # Charlie end to end through `beckon eval scenario`, and a user's own captures imported.
  if(BECKON_WITH_BEAST)
    target_sources(beckon_integration_tests PRIVATE charlie_scenario_test.cpp)
  endif()
endif()
