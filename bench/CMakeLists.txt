# Benchmarks: bus latency and throughput (one process and two) next to ddsperf, host start-up and
# resident memory. Figures are printed, never asserted (no ctest entries); run bench/run.sh or
# `cmake --build BUILD --target bench`.
set(BECKON_BENCH_PLUGIN_DIR ${PROJECT_BINARY_DIR}/bench-plugins)
# EXCLUDE_FROM_ALL keeps the bench plugins out of `install` (and out of lib/beckon/plugins); they
# are still built, as dependencies of bus_bench.
add_subdirectory(plugins EXCLUDE_FROM_ALL)

find_program(BECKON_DDSPERF ddsperf)
if(NOT BECKON_DDSPERF)
  set(BECKON_DDSPERF ddsperf)  # looked up on PATH at run time; pass --ddsperf otherwise
endif()

add_executable(bus_bench bus_bench.cpp)
target_link_libraries(bus_bench PRIVATE beckon_host beckon::cli Threads::Threads)
target_compile_options(bus_bench PRIVATE ${BECKON_WARNINGS})
target_compile_definitions(bus_bench PRIVATE
  BECKON_BENCH_BECKON_EXE="$<TARGET_FILE:beckon>"
  BECKON_BENCH_PLUGIN_DIR="${BECKON_BENCH_PLUGIN_DIR}"
  BECKON_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BECKON_BENCH_DDSPERF="${BECKON_DDSPERF}")
add_dependencies(bus_bench beckon bench_ping bench_pong)

add_custom_target(bench
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${PROJECT_BINARY_DIR}
  DEPENDS bus_bench
  USES_TERMINAL
  COMMENT "bus, start-up and memory benchmarks")
# The memory figure runs the bundled demo (configs/demo.yaml): build its plugins first.
foreach(t text_console intent_keywords diffdrive_sim)
  if(TARGET ${t})
    add_dependencies(bench ${t})
  endif()
endforeach()

# gesture.dtw search and wavefront (Google Benchmark): `build/bench/dtw_bench`.
find_package(benchmark REQUIRED)
add_executable(dtw_bench dtw_bench.cpp)
target_link_libraries(dtw_bench PRIVATE beckon::gesture benchmark::benchmark)
target_compile_options(dtw_bench PRIVATE ${BECKON_WARNINGS})
set_target_properties(dtw_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# Per-frame cost of the gesture front end (bridge, segmentation, pointing, features):
# `build/bench/gesture_frame_bench`.
add_executable(gesture_frame_bench gesture_frame_bench.cpp)
target_link_libraries(gesture_frame_bench PRIVATE beckon::gesture beckon::pointing beckon_msgs benchmark::benchmark)
target_compile_options(gesture_frame_bench PRIVATE ${BECKON_WARNINGS})
set_target_properties(gesture_frame_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# backend.turtlebot: stop latency and dead-source time, each next to a plain DDS baseline measured
# in the same run: `build/bench/turtlebot_bench` (starts build/bin/beckon with the plugin).
add_executable(turtlebot_bench turtlebot_bench.cpp)
target_link_libraries(turtlebot_bench PRIVATE beckon_msgs beckon::cli Threads::Threads)
target_compile_options(turtlebot_bench PRIVATE ${BECKON_WARNINGS})
target_compile_definitions(turtlebot_bench PRIVATE BECKON_BENCH_BECKON_EXE="$<TARGET_FILE:beckon>")
set_target_properties(turtlebot_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(turtlebot_bench beckon turtlebot)

# The Scitos deployment: stop latency on rt/cmd_vel while driving and while navigating, next to
# the same plain DDS baseline: `build/bench/scitos_bench`.
add_executable(scitos_bench scitos_bench.cpp)
target_link_libraries(scitos_bench PRIVATE beckon_msgs beckon::cli Threads::Threads)
target_compile_options(scitos_bench PRIVATE ${BECKON_WARNINGS})
target_compile_definitions(scitos_bench PRIVATE BECKON_BENCH_BECKON_EXE="$<TARGET_FILE:beckon>")
set_target_properties(scitos_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(scitos_bench beckon interpreter scitos navigation_sim)

# Resampling: libsoxr (beckon::audio) next to the hand-written windowed sinc it replaced, speed and
# quality: `build/bench/resample_bench`.
if(TARGET beckon_audio)
  add_executable(resample_bench resample_bench.cpp)
  target_link_libraries(resample_bench PRIVATE beckon::audio benchmark::benchmark)
  target_compile_options(resample_bench PRIVATE ${BECKON_WARNINGS})
  set_target_properties(resample_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()

# JSGF matching: the large and the ambiguous grammar of the unit tests, next to an everyday
# command: `build/bench/grammar_bench`.
add_executable(grammar_bench grammar_bench.cpp)
target_link_libraries(grammar_bench PRIVATE beckon::grammar benchmark::benchmark)
target_compile_options(grammar_bench PRIVATE ${BECKON_WARNINGS})
set_target_properties(grammar_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# Seed 004's hand-pose recognition per 640x480 frame next to the straightforward PCL pipeline:
# `build/bench/handpose_bench`.
if(TARGET beckon_handpose AND TARGET beckon_handsynth)
  add_executable(handpose_bench handpose_bench.cpp)
  target_link_libraries(handpose_bench PRIVATE beckon::handpose beckon::handsynth beckon::cli)
  target_compile_options(handpose_bench PRIVATE ${BECKON_WARNINGS})
  set_target_properties(handpose_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()

# Deictic grounding with 1000 objects: end of utterance -> grounded intent next to computing it
# all at the end: `build/bench/grounding_bench`.
add_executable(grounding_bench grounding_bench.cpp)
target_link_libraries(grounding_bench PRIVATE beckon::deixis benchmark::benchmark)
target_compile_options(grounding_bench PRIVATE ${BECKON_WARNINGS})
set_target_properties(grounding_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
