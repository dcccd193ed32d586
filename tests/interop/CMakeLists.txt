# The ROS 2 side of the interop tests: stand-ins for ROS 2 robots in plain C against the Cyclone
# DDS C API and their own ROS 2 IDL only, nothing of beckon, so they check the wire format rather
# than beckon agreeing with itself.
#   ros2_peer    a TurtleBot-like base (tests/integration/turtlebot_test.cpp)
#   scitos_peer  a Scitos G5 with nav2: goal, RoboHead, latched motor stop (tests/integration/scitos_test.cpp)
set(ROS2_PEER_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${ROS2_PEER_GEN}/ros2_types.c ${ROS2_PEER_GEN}/ros2_types.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ROS2_PEER_GEN}
  COMMAND ${BECKON_IDLC} -Wno-implicit-extensibility -o ${ROS2_PEER_GEN} ${CMAKE_CURRENT_SOURCE_DIR}/ros2_types.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros2_types.idl
  COMMENT "idlc ros2_types.idl (interop peers)")
set_source_files_properties(${ROS2_PEER_GEN}/ros2_types.c PROPERTIES COMPILE_OPTIONS "-w")

function(beckon_interop_peer name)
  add_executable(${name} ${name}.c ${ROS2_PEER_GEN}/ros2_types.c)
  target_include_directories(${name} PRIVATE ${ROS2_PEER_GEN})
  target_link_libraries(${name} PRIVATE CycloneDDS::ddsc m)
  set_target_properties(${name} PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # POSIX clock_gettime and M_PI under strict C11.
  target_compile_definitions(${name} PRIVATE _POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${BECKON_WERROR}>:-Werror>)
endfunction()

beckon_interop_peer(ros2_peer)
beckon_interop_peer(scitos_peer)
