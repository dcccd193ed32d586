# beckon_add_plugin(NAME SOURCES src... [LIBRARIES lib...] [DESTINATION dir])
# Builds one plugin library against beckon::sdk with hidden symbols (only the entry point is
# exported) and installs it where the host looks (lib/beckon/plugins).
function(beckon_add_plugin name)
  cmake_parse_arguments(ARG "" "DESTINATION" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "beckon_add_plugin(${name}): SOURCES is required")
  endif()
  add_library(${name} MODULE ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE beckon::sdk ${ARG_LIBRARIES})
  set_target_properties(${name} PROPERTIES
    PREFIX "libbeckon_"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED BECKON_PLUGIN_OUTPUT_DIR)  # inside the beckon build tree
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${BECKON_PLUGIN_OUTPUT_DIR})
    target_compile_options(${name} PRIVATE ${BECKON_WARNINGS})
  endif()
  if(ARG_DESTINATION)
    set(dest ${ARG_DESTINATION})
  else()
    set(dest lib/beckon/plugins)
  endif()
  install(TARGETS ${name} LIBRARY DESTINATION ${dest})
endfunction()
