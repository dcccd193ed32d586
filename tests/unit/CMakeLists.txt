# Unit tests: the host library and SDK in-process, with the test plugins from tests/plugins.
# One binary per area; every TEST in it is its own ctest entry (gtest_discover_tests), so a new
# TEST cannot silently never run. Each binary gets its own DDS domain, and its tests hold that
# domain's lock, so binaries run in parallel without hearing each other (topic names carry the
# process id as well). All are labelled unit and fast (the edit-compile-test loop:
# `ctest -L fast`, well under 2 minutes); a few cases are evaluations instead (label eval).

# beckon_unit_test(name domain sources... [TIMEOUT s] [LABELS l...] [EVAL pattern]): a test of
# the host or of plugins on the bus, linked with the host library.
function(beckon_unit_test name domain)
  cmake_parse_arguments(ARG "" "TIMEOUT;EVAL" "LABELS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE beckon_host beckon::files GTest::gtest GTest::gtest_main ${CMAKE_DL_LIBS} Threads::Threads)
  target_compile_options(${name} PRIVATE ${BECKON_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    BECKON_TEST_PLUGIN_DIR="${BECKON_TEST_PLUGIN_DIR}"
    BECKON_BUILD_PLUGIN_DIR="${BECKON_PLUGIN_OUTPUT_DIR}"
    BECKON_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BECKON_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    BECKON_TEST_DOMAIN=${domain})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  add_dependencies(${name} ${BECKON_TEST_PLUGINS})
  if(ARG_EVAL)
    beckon_discover(${name} LIST ${name}_eval FILTER "${ARG_EVAL}" TIMEOUT 300 DOMAIN ${domain} LABELS eval
      ENVIRONMENT ${BECKON_TEST_ENV})
    set(ARG_EVAL "-${ARG_EVAL}")
  endif()
  beckon_discover(${name} LIST ${name}_tests FILTER "${ARG_EVAL}" TIMEOUT "${ARG_TIMEOUT}" DOMAIN ${domain}
    LABELS unit fast ${ARG_LABELS} ENVIRONMENT ${BECKON_TEST_ENV})
endfunction()

# Tests of a library below the bus (no plugins, no DDS entities): one executable from one source,
# linked with the given libraries; the source, test-plugin and shared-data folders are defined
# for those that read files (test_util.hpp needs BECKON_TEST_PLUGIN_DIR).
function(beckon_library_test name source)
  add_executable(${name} ${source})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN} beckon::files GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${BECKON_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    BECKON_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BECKON_TEST_PLUGIN_DIR="${BECKON_TEST_PLUGIN_DIR}"
    BECKON_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  beckon_discover(${name} LIST ${name}_tests LABELS unit fast)
endfunction()


beckon_unit_test(unit_config 150 test_config.cpp)
beckon_unit_test(unit_loader 151 test_loader.cpp)
beckon_unit_test(unit_lifecycle 152 test_lifecycle.cpp)
beckon_unit_test(unit_runtime 153 test_runtime.cpp)
beckon_unit_test(unit_json 154 test_json.cpp)
# The SDK's guarantees (timers, port types, non-finite samples, dynamic writers) on test plugins.
beckon_unit_test(unit_sdk 149 test_sdk.cpp)
beckon_unit_test(unit_concurrency 155 test_concurrency.cpp)
beckon_unit_test(unit_audio 156 test_audio.cpp)
target_link_libraries(unit_audio PRIVATE beckon_audio beckon_dep::sndfile)
add_dependencies(unit_audio audio_file)
# The team's shared corpora live next to the repository (../shared); the tests skip without them.
beckon_unit_test(unit_grammar 160 test_grammar.cpp)
target_link_libraries(unit_grammar PRIVATE beckon_grammar)
beckon_unit_test(unit_intent_grammar 161 test_intent_grammar.cpp)
add_dependencies(unit_intent_grammar intent_grammar)
# output.espeak: links espeak-ng itself only to learn whether espeak can start here (skip if not).
beckon_unit_test(unit_espeak 162 test_espeak.cpp)
target_link_libraries(unit_espeak PRIVATE beckon_audio beckon_dep::espeak)
add_dependencies(unit_espeak espeak_output)
# audio.direction: its DSP library directly, and the plugin fed by audio.file; speech from the
# espeak-ng program, and the shared corpora's recordings when present (skipped without them).
# The DoaSpeech cases are an evaluation (minutes of audio at four SNRs, ~2.5 min under ASan on a
# slow machine): labelled eval, so the sanitizer run and the fast loop keep to the unit cases.
beckon_unit_test(unit_audio_direction 165 test_audio_direction.cpp EVAL "DoaSpeech.*")
target_link_libraries(unit_audio_direction PRIVATE audio_direction_dsp beckon_audio)
add_dependencies(unit_audio_direction audio_direction audio_file)
# audio.alsa: real capture from alsa-lib's null PCM and devices built on it (no sound card needed).
beckon_unit_test(unit_audio_alsa 166 test_audio_alsa.cpp)
add_dependencies(unit_audio_alsa audio_alsa)
# speech.pocketsphinx: its endpointer/recogniser library directly, and the plugin on the bus.
# Also in the ASan+UBSan run (31 s there, no findings when added).
beckon_unit_test(unit_speech 167 test_speech.cpp TIMEOUT 300 LABELS speech)
target_link_libraries(unit_speech PRIVATE beckon::speech beckon::grammar beckon::audio)
add_dependencies(unit_speech audio_file speech_pocketsphinx audio_direction intent_grammar)
# DTW library of gesture.dtw (no DDS).
beckon_library_test(unit_dtw test_dtw.cpp beckon::gesture)
# MSR Action3D reading, gesture features and recognition on the shared clips (no DDS).
beckon_library_test(unit_gesture_data test_gesture_data.cpp beckon::gesture beckon_host)
# gesture.pointing: its geometry library directly, and the plugin on the bus.
beckon_unit_test(unit_gesture_pointing 170 test_gesture_pointing.cpp)
target_link_libraries(unit_gesture_pointing PRIVATE beckon::pointing beckon::skeleton)
add_dependencies(unit_gesture_pointing gesture_pointing)
# gesture.dtw below the bus: segmentation, the Skeleton bridge, the template database and the
# recogniser (no DDS entities; the bridge uses the message types).
beckon_library_test(unit_gesture_recognizer test_gesture_recognizer.cpp beckon::gesture beckon_host)
# skeleton.openni2: without NiTE2 (wait and error modes), and its tracking path against a stand-in
# for NiTE2 + OpenNI2 (tests/unit/fake_nite2.cpp, test-only, outside the folders the host scans).
add_library(fake_nite2 SHARED fake_nite2.cpp)
target_compile_options(fake_nite2 PRIVATE ${BECKON_WARNINGS})
target_link_libraries(fake_nite2 PRIVATE Threads::Threads)
set_target_properties(fake_nite2 PROPERTIES CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
beckon_unit_test(unit_skeleton_openni2 171 test_skeleton_openni2.cpp)
target_link_libraries(unit_skeleton_openni2 PRIVATE beckon::skeleton)
add_dependencies(unit_skeleton_openni2 skeleton_openni2 fake_nite2)
target_compile_definitions(unit_skeleton_openni2 PRIVATE BECKON_FAKE_NITE2="$<TARGET_FILE:fake_nite2>")
# fusion.integrator: its decision core directly (every rule and timing edge, no DDS), and the
# plugin on the bus under the replay clock.
beckon_unit_test(unit_fusion_integrator 173 test_fusion_integrator.cpp)
target_link_libraries(unit_fusion_integrator PRIVATE fusion_integrator_core)
add_dependencies(unit_fusion_integrator fusion_integrator)
# backend.turtlebot: in-process against backend.diffdrive_sim on the real bus (replay clock, and
# real time for the liveliness cases), with intent.keywords as a command source; and the host's
# liveliness_ms QoS override.
beckon_unit_test(unit_turtlebot 172 test_turtlebot.cpp)
add_dependencies(unit_turtlebot turtlebot diffdrive_sim intent_keywords)
# Scenarios (tools/scenario): the format, tracks measured by gesture.pointing's and gesture.dtw's
# code, verdicts on bus logs (no DDS entities).
beckon_library_test(unit_scenario test_scenario.cpp beckon_scenario beckon::gesture beckon::pointing beckon::audio beckon_host)
# fusion.interpreter's map of known rooms (no DDS).
beckon_library_test(unit_rooms test_rooms.cpp interpreter_core beckon_host)
# backend.navigation_sim's core: occupancy maps and paths (no DDS).
beckon_library_test(unit_occupancy test_occupancy.cpp beckon::nav beckon_host)
# Charlie's byte API (seed 004): encoder and decoder, no network.
beckon_library_test(unit_charlie test_charlie.cpp beckon::charlie)
# Seed 004's 3-vote, hand sequences and state machine (the shipped configs/charlie table).
beckon_library_test(unit_handsequence test_handsequence.cpp beckon::handsequence beckon::charlie)
# fusion.interpreter's decisions on sentences of scitos.gram (no DDS).
beckon_library_test(unit_interpreter test_interpreter.cpp interpreter_core beckon_grammar)
# backend.scitos's motor safety (no DDS).
beckon_library_test(unit_scitos_safety test_scitos_safety.cpp scitos_core)
# backend.charlie's decisions (mapping, refusals, change-only sending, the stale stop, answers)
# and its URL parser, without network or bus.
if(BECKON_WITH_BEAST)
  beckon_library_test(unit_charlie_backend test_charlie_backend.cpp charlie_backend_core)
endif()
# cloud.file: PCD files written with PCL, published as PointCloud2 under the replay clock.
if(BECKON_WITH_PCL)
  beckon_unit_test(unit_cloud_file 190 test_cloud_file.cpp)
  target_link_libraries(unit_cloud_file PRIVATE beckon::cloud beckon_dep::pcl)
  add_dependencies(unit_cloud_file cloud_file)
endif()
# fusion.handsequence on the bus: seed 004's Experiment 4, keep-alives and the stale stop.
beckon_unit_test(unit_handsequence_plugin 195 test_handsequence_plugin.cpp)
add_dependencies(unit_handsequence_plugin fusion_handsequence)
# cloud.openni2: its depth-to-cloud core directly, and the plugin on the real libOpenNI2 without a
# camera (no stand-in: the live path runs where a Kinect is).
if(BECKON_WITH_OPENNI2)
  beckon_unit_test(unit_cloud_openni2 191 test_cloud_openni2.cpp)
  target_link_libraries(unit_cloud_openni2 PRIVATE cloud_openni2_core beckon_dep::openni2)
  add_dependencies(unit_cloud_openni2 cloud_openni2)
endif()
if(TARGET gesture_handpose)
  # gesture.handpose on the bus with synthetic Kinect frames.
  beckon_unit_test(unit_gesture_handpose 196 test_gesture_handpose.cpp)
  target_link_libraries(unit_gesture_handpose PRIVATE beckon::handpose beckon::handsynth beckon::cloud beckon::skeleton)
  add_dependencies(unit_gesture_handpose gesture_handpose)
endif()
# world.objects and fusion.grounding on the bus (issue 14): grounded commands, questions, answers.
beckon_unit_test(unit_grounding_plugin 197 test_grounding_plugin.cpp)
target_link_libraries(unit_grounding_plugin PRIVATE beckon::deixis)
add_dependencies(unit_grounding_plugin fusion_grounding world_objects)
