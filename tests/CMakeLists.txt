# Unit tests (no processes spawned) and integration tests (the beckon CLI, several processes).
# Every DDS test keeps its traffic on loopback.
set(BECKON_TEST_ENV "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/tools/cyclonedds-loopback.xml")
add_subdirectory(plugins)
add_subdirectory(lib)
add_subdirectory(unit)
add_subdirectory(integration)
