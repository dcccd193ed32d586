# Integration tests: the beckon CLI as users run it, in separate processes, over DDS on loopback.
# Every test is its own ctest entry (labelled `integration`; the per-plugin conformance checks
# also `conformance`), gets BECKON_TEST_ENV and uses its own DDS domain, so `ctest -j` is safe.

add_executable(beckon_integration_tests
  support/process.cpp
  support/beckon_env.cpp
  cli_test.cpp
  cli_commands_test.cpp
  bus_test.cpp
  replay_test.cpp
  conformance_test.cpp
  grammar_cli_test.cpp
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

# One ctest per GoogleTest case: name, timeout (s), extra labels.
function(beckon_integration_test name timeout)
  add_test(NAME integration.${name} COMMAND beckon_integration_tests --gtest_filter=${name})
  set_tests_properties(integration.${name} PROPERTIES
    ENVIRONMENT "${BECKON_TEST_ENV};BECKON_ITEST_BUNDLED_LIBS=${bundled_path}"
    LABELS "integration;${ARGN}"
    # A misspelt name matches no test, and gtest would call that a pass.
    FAIL_REGULAR_EXPRESSION "0 tests from 0 test suites ran"
    TIMEOUT ${timeout})
endfunction()

# `beckon eval speech` (decodes with pocketsphinx; the noise file is ten minutes long)
beckon_integration_test(EvalSpeech.ScoresRecordingsAndNamesEveryBadFile 300 speech)
beckon_integration_test(EvalSpeech.BadArgumentsExitTwoWithTheReason 60)
beckon_integration_test(SpeechDeployment.ASpokenCommandDrivesTheRobot 150 speech)
beckon_integration_test(TurtleBotSim.ASpokenCommandAloneIsExecutedAfterTheWindow 200 speech)
beckon_integration_test(Scenarios.TableOneCasesAllPass 300 speech)
beckon_integration_test(Scenarios.AWrongExpectationFailsAndABrokenFileIsNamed 150 speech)
beckon_integration_test(Scenarios.TheRepositoryMadeDemoSessionPassesAndDrawsItsPath 250 speech)
beckon_integration_test(Scenarios.GeneratedFromTheSharedRecordingsForOneSubject 700 speech)

# gestures: train, eval, skeleton.file -> gesture.dtw, record and replay
beckon_integration_test(Gestures.TrainInfoAndEvalOnTrainTestFolders 60)
beckon_integration_test(Gestures.ReplayedClipsAreRecognisedWholeAndByTheRestingPose 120)
beckon_integration_test(Gestures.AStrangerMovementIsRejectedByDistance 60)
beckon_integration_test(Gestures.BadClipsAreNamedAndATenMinuteClipIsRejected 300)
beckon_integration_test(Gestures.TrainRefusesBadInputWithExitTwo 60)
beckon_integration_test(Record.RecordedSkeletonsReplayAndTrain 150)
beckon_integration_test(GesturesShared.HeldOutSubjectThroughTheDeployment 300)

# 1. validate and run of bad configs
beckon_integration_test(Validate.BadConfigReportsEveryErrorWithPosition 30)
beckon_integration_test(Validate.MissingFileAndYamlSyntaxError 30)
beckon_integration_test(Validate.GoodConfigsExitZero 30)
beckon_integration_test(Validate.PluginParameterErrors 30)
beckon_integration_test(Run.BadConfigStartsNothing 60)
beckon_integration_test(Run.BadArgumentsExitTwo 30)
beckon_integration_test(Cli.EveryCommandsHelpExitsZeroWithItsUsage 60)
beckon_integration_test(Cli.UnknownOptionsAndBadValuesExitTwoNamingThem 60)
beckon_integration_test(Cli.AVerbIsAProgramFoundOnThePath 30)
beckon_integration_test(Play.ARecordingPlaysBackOntoItsTopicsWithItsGaps 90)
beckon_integration_test(Registry.ADeploymentLoadsOnlyThePluginsItNames 60)
# 2. plugins and inspect
beckon_integration_test(Plugins.ListsBundledTypes 30)
beckon_integration_test(Plugins.JsonParsesAndAgreesWithTable 30)
beckon_integration_test(Inspect.DiffdriveShowsParametersAndTopics 30)
beckon_integration_test(Inspect.ConsoleShowsDefaultsRangesUnits 30)
beckon_integration_test(Inspect.UnknownTypeSuggestsNearest 30)
# 3. echo and pub
beckon_integration_test(Pub.BadJsonAndUnknownFieldsExitTwo 60)
beckon_integration_test(Bus.EchoPubRoundTripWithType 60)
beckon_integration_test(Bus.EchoPubRoundTripTypeFromDomain 60)
beckon_integration_test(Bus.EchoTimesOutWithExitOne 60)
# 4. replay determinism
beckon_integration_test(Replay.DemoBusLogIsByteIdentical 180)
beckon_integration_test(Replay.DifferentCommandsGiveDifferentLog 180)
# 5. two processes; streamed Twist
beckon_integration_test(Bus.TwoProcessesCommandsMoveTheRobot 120)
beckon_integration_test(Bus.CmdVelTwistDrivesAndWatchdogStops 90)
# 6. signals
beckon_integration_test(Signals.SigtermStopsRobotAndExitsZero 90)
beckon_integration_test(Signals.SigintStopsRobotAndExitsZero 90)
# 7. ROS 2 String input
beckon_integration_test(Bus.RosStringSentenceBecomesIntent 120)
# 8. conformance: every bundled library (found automatically) ...
beckon_integration_test(Conformance.EveryBundledLibraryAndListedTypePasses 300 conformance)
beckon_integration_test(Conformance.CheckRejectsNonPlugins 30)
# ... and each bundled type by name, the way a user certifies an installed plugin.
foreach(type text.console audio.file audio.alsa intent.keywords intent.grammar speech.pocketsphinx backend.diffdrive_sim backend.turtlebot output.espeak audio.direction skeleton.file replay.file gesture.dtw gesture.pointing skeleton.openni2 fusion.integrator
    fusion.interpreter backend.scitos backend.navigation_sim)
  add_test(NAME conformance.${type} COMMAND beckon check ${type})
  set_tests_properties(conformance.${type} PROPERTIES
    ENVIRONMENT "${BECKON_TEST_ENV}" LABELS "integration;conformance" TIMEOUT 120)
endforeach()

# 9. the out-of-tree example against a clean install prefix
add_test(NAME integration.install.third_party_example
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_example.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(integration.install.third_party_example PROPERTIES
  ENVIRONMENT "${BECKON_TEST_ENV}" LABELS "integration" TIMEOUT 300
  # It installs the whole build tree, so it must see it complete; it also uses both cores.
  PROCESSORS 2)
# 9b. the minimal build (every optional library OFF) builds and runs the demo
add_test(NAME build.minimal
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/build/minimal_build.sh ${CMAKE_COMMAND} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/minimal)
set_tests_properties(build.minimal PROPERTIES LABELS "build" TIMEOUT 1500 PROCESSORS 2)
# 6. beckon grammar (no bus)
beckon_integration_test(Grammar.ParsePrintsOneJsonObjectAndExitCodes 30)
beckon_integration_test(Grammar.BadInputExitsTwoWithPositions 30)
beckon_integration_test(Grammar.ExpandAndHelp 60)
# 10. backend.turtlebot against a ROS 2 peer in C (tests/interop: Cyclone DDS C API and ROS 2 IDL only)
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/interop ${CMAKE_CURRENT_BINARY_DIR}/interop)
add_dependencies(beckon_integration_tests ros2_peer scitos_peer)
target_compile_definitions(beckon_integration_tests PRIVATE BECKON_ROS2_PEER="$<TARGET_FILE:ros2_peer>"
  BECKON_SCITOS_PEER="$<TARGET_FILE:scitos_peer>")
beckon_integration_test(TurtleBotInterop.DrivesARos2PeerClosedOnItsOdometryAndStopsIt 120)
# 11. the Scitos G5 deployment (issue 6), typed sessions under the replay clock, judged from the bus log
beckon_integration_test(Scitos.ScriptedSessionGivesTheRightRobotCommandsAndReplies 240)
beckon_integration_test(Scitos.BadCommandsAreRefusedAloudAndNothingMoves 120)
beckon_integration_test(Scitos.TheBumperLatchesTheStopUntilAReset 120)
beckon_integration_test(Scitos.CorruptRoomsFileAndMissingMapAreRefused 120)
beckon_integration_test(Scitos.TheBackendDropsMotionWhileStoppedAndKeepsEveryCommandWithinLimits 120)
beckon_integration_test(Scitos.TheSpokenAndTypedDemoSessionRuns 240 speech)
beckon_integration_test(Scitos.ABadDirectiveInACommandFileNamesTheLine 60)
beckon_integration_test(ScitosInterop.ARos2PeerGetsGoalsTheHeadAndTheLatchedStop 120)
