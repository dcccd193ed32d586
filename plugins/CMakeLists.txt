# Bundled plugins, one folder each, grouped by kind. A plugin is a thin adapter over lib/ and the
# SDK (beckon_add_plugin); code only its plugin needs may stay in its folder.

# beckon_plugin_core(NAME SOURCES src... [LIBRARIES lib...]): a plugin's own logic kept apart from
# the bus, as a static library its unit tests link directly. Hidden symbols, so nothing of it is
# exported from the plugin; the plugin's folder is its include directory.
function(beckon_plugin_core name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_LIBRARIES})
  target_compile_features(${name} PUBLIC cxx_std_20)
  target_compile_options(${name} PRIVATE ${BECKON_WARNINGS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endfunction()

# Light plugins: the SDK and lib/ alone.
add_subdirectory(sensors/text_console)
add_subdirectory(sensors/replay_file)
add_subdirectory(sensors/skeleton_file)
add_subdirectory(recognizers/intent_keywords)
add_subdirectory(recognizers/intent_grammar)
add_subdirectory(recognizers/audio_direction)
add_subdirectory(recognizers/gesture_dtw)
add_subdirectory(recognizers/gesture_pointing)
add_subdirectory(fusion/integrator)
add_subdirectory(fusion/interpreter)
add_subdirectory(backends/diffdrive_sim)
add_subdirectory(backends/turtlebot)
add_subdirectory(backends/scitos)

# Plugins over an optional library (cmake/BeckonDependencies.cmake): left out when it is OFF.
if(BECKON_WITH_SNDFILE)
  add_subdirectory(sensors/audio_file)
endif()
if(BECKON_WITH_SNDFILE AND BECKON_WITH_ALSA)
  add_subdirectory(sensors/audio_alsa)
endif()
if(BECKON_WITH_OPENNI2)
  add_subdirectory(sensors/skeleton_openni2)
endif()
if(BECKON_WITH_POCKETSPHINX)
  add_subdirectory(recognizers/speech_pocketsphinx)
endif()
if(BECKON_WITH_OPENCV)
  add_subdirectory(backends/navigation_sim)
endif()
if(BECKON_WITH_SNDFILE AND BECKON_WITH_ESPEAK)
  add_subdirectory(outputs/espeak)
endif()
