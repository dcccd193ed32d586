# beckon-<verb> programs: `beckon VERB ...` runs beckon-VERB from next to itself or from
# libexec/beckon (docs/architecture.md), so a third party adds a verb by installing a program.
# beckon_tool(NAME SOURCES src... [LIBRARIES lib...])
function(beckon_tool name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES})
  target_compile_options(${name} PRIVATE ${BECKON_WARNINGS})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/beckon)
endfunction()

add_subdirectory(grammar)
if(BECKON_WITH_SNDFILE)
  add_subdirectory(scenario)  # cases become audio tracks
endif()
add_subdirectory(gesture)
add_subdirectory(plot)
add_subdirectory(eval)
if(TARGET beckon_handpose AND TARGET beckon_handsynth)
  add_subdirectory(handpose)
endif()
