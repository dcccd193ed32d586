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

# Every TEST of a GoogleTest executable is its own ctest entry (gtest_discover_tests), so a new
# TEST cannot silently never run:
#   beckon_discover(target LIST name [PREFIX p] [FILTER gtest-pattern] [TIMEOUT s] [DOMAIN d]
#                   [LABELS l...] [ENVIRONMENT VAR=value...])
# Entries are named PREFIX.Suite.Case (PREFIX defaults to the target); FILTER picks the cases of
# this call, so several calls can give a binary's cases different labels and timeouts. DOMAIN:
# the cases hold that DDS domain's lock, so they run one at a time while other binaries run
# beside them. Each call needs its own LIST name.
include(GoogleTest)
function(beckon_discover target)
  cmake_parse_arguments(ARG "" "LIST;PREFIX;FILTER;TIMEOUT;DOMAIN" "LABELS;ENVIRONMENT" ${ARGN})
  if(NOT ARG_PREFIX)
    set(ARG_PREFIX ${target})
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set(filter)
  if(ARG_FILTER)
    set(filter TEST_FILTER "${ARG_FILTER}")
  endif()
  set(lock)
  if(ARG_DOMAIN)
    set(lock RESOURCE_LOCK dds_domain_${ARG_DOMAIN})
  endif()
  # Lists inside PROPERTIES are flattened by gtest_discover_tests, so labels and the environment
  # are set by a script ctest reads after the discovered tests.
  gtest_discover_tests(${target} TEST_PREFIX "${ARG_PREFIX}." ${filter} TEST_LIST ${ARG_LIST} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} ${lock})
  set(script "${CMAKE_CURRENT_BINARY_DIR}/${ARG_LIST}_properties.cmake")
  # (file(GENERATE): the environment may name $<TARGET_FILE:...>s.)
  file(GENERATE OUTPUT "${script}" CONTENT "if(${ARG_LIST})\n  set_tests_properties(\${${ARG_LIST}} PROPERTIES\n    LABELS \"${ARG_LABELS}\"\n    ENVIRONMENT \"${ARG_ENVIRONMENT}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

add_subdirectory(plugins)
add_subdirectory(lib)
add_subdirectory(unit)
add_subdirectory(integration)
