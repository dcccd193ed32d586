# Unit tests (no processes spawned) and integration tests (the beckon CLI, several processes).
# Every DDS test keeps its traffic on loopback.
# The tests cover every bundled plugin: they need every optional library.
foreach(option POCKETSPHINX ESPEAK OPENCV SNDFILE ALSA OPENNI2)
  if(NOT BECKON_WITH_${option})
    message(FATAL_ERROR "the tests need every optional library: configure with -DBECKON_WITH_${option}=ON, "
                        "or without the tests (-DBECKON_BUILD_TESTS=OFF)")
  endif()
endforeach()
set(BECKON_TEST_ENV "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/tools/cyclonedds-loopback.xml")
add_subdirectory(plugins)
add_subdirectory(lib)
add_subdirectory(unit)
add_subdirectory(integration)
