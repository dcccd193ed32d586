# ros2_peer: the ROS 2 side of the interop test (tests/integration/turtlebot_test.cpp). Plain C
# against the Cyclone DDS C API and its own ROS 2 IDL only, nothing of beckon, so it checks the
# wire format rather than beckon agreeing with itself.
set(ROS2_PEER_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${ROS2_PEER_GEN}/ros2_types.c ${ROS2_PEER_GEN}/ros2_types.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ROS2_PEER_GEN}
  COMMAND ${BECKON_IDLC} -Wno-implicit-extensibility -o ${ROS2_PEER_GEN} ${CMAKE_CURRENT_SOURCE_DIR}/ros2_types.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ros2_types.idl
  COMMENT "idlc ros2_types.idl (interop peer)")
add_executable(ros2_peer ros2_peer.c ${ROS2_PEER_GEN}/ros2_types.c)
set_source_files_properties(${ROS2_PEER_GEN}/ros2_types.c PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(ros2_peer PRIVATE ${ROS2_PEER_GEN})
target_link_libraries(ros2_peer PRIVATE CycloneDDS::ddsc m)
set_target_properties(ros2_peer PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# POSIX clock_gettime and M_PI under strict C11.
target_compile_definitions(ros2_peer PRIVATE _POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
target_compile_options(ros2_peer PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${BECKON_WERROR}>:-Werror>)

# scitos_peer: the same for the Scitos G5 (tests/integration/scitos_test.cpp): nav2's goal, the
# RoboHead and the latched motor stop read with ROS 2's QoS, a localised pose published.
add_executable(scitos_peer scitos_peer.c ${ROS2_PEER_GEN}/ros2_types.c)
target_include_directories(scitos_peer PRIVATE ${ROS2_PEER_GEN})
target_link_libraries(scitos_peer PRIVATE CycloneDDS::ddsc m)
set_target_properties(scitos_peer PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_compile_definitions(scitos_peer PRIVATE _POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
target_compile_options(scitos_peer PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${BECKON_WERROR}>:-Werror>)
