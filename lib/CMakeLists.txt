# Shared algorithm libraries (docs/architecture.md): one folder each, target beckon::NAME, headers
# under NAME/include/beckon/NAME/. A library may use the SDK (its message types and JSON) and
# other libraries, never the bus: no DDS entity is made below plugins/.
#
# beckon_library(NAME [SHARED] [INSTALL] [SOURCES src...] [PUBLIC lib...] [PRIVATE lib...])
#   No SOURCES: header-only. Static libraries are built position-independent with hidden
#   symbols, so a plugin that links one exports nothing of it. SHARED + INSTALL: part of the
#   installed package (find_package(beckon)), for third-party plugins.
function(beckon_library name)
  cmake_parse_arguments(ARG "SHARED;INSTALL" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target beckon_${name})
  set(include_dir $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(NOT ARG_SOURCES)
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${include_dir})
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC})
    target_compile_features(${target} INTERFACE cxx_std_20)
  else()
    if(ARG_SHARED)
      add_library(${target} SHARED ${ARG_SOURCES})
      set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 1)
    else()
      add_library(${target} STATIC ${ARG_SOURCES})
      set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON
        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
    endif()
    target_include_directories(${target} PUBLIC ${include_dir})
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
    target_compile_features(${target} PUBLIC cxx_std_20)
    target_compile_options(${target} PRIVATE ${BECKON_WARNINGS})
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(beckon::${name} ALIAS ${target})
  if(ARG_INSTALL)
    install(TARGETS ${target} EXPORT beckonTargets
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(DIRECTORY include/beckon DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endfunction()

# In dependency order.
add_subdirectory(text)
add_subdirectory(files)
add_subdirectory(geometry)
add_subdirectory(cli)
add_subdirectory(grammar)
add_subdirectory(recording)
add_subdirectory(skeleton)
add_subdirectory(gesture)
add_subdirectory(pointing)
add_subdirectory(deixis)
add_subdirectory(cloud)
add_subdirectory(nav)
add_subdirectory(plot)
add_subdirectory(charlie)
add_subdirectory(handsequence)
add_subdirectory(handsynth)
if(BECKON_WITH_SNDFILE)
  add_subdirectory(audio)
endif()
if(BECKON_WITH_POCKETSPHINX)
  add_subdirectory(speech)
endif()
if(BECKON_WITH_PCL)
  add_subdirectory(handpose)
endif()
