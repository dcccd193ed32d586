# The host: registry, config, lifecycle and runtime (libbeckon_host), the conformance kit beside
# it, and the `beckon` command line. The host's headers (include/beckon/host) are for the CLI,
# the kit, the tests and the benchmarks only: they are not installed, and plugins never see them.
add_library(beckon_host SHARED
  src/lifecycle.cpp
  src/registry.cpp
  src/config.cpp
  src/runtime.cpp)
add_library(beckon::host ALIAS beckon_host)
target_include_directories(beckon_host PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(beckon_host PUBLIC beckon_sdk beckon::text PRIVATE beckon::files beckon::recording yaml-cpp ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_options(beckon_host PRIVATE ${BECKON_WARNINGS})
target_compile_definitions(beckon_host PRIVATE
  BECKON_VERSION="${PROJECT_VERSION}"
  BECKON_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${BECKON_PLUGIN_SUBDIR}")
set_target_properties(beckon_host PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 1 EXPORT_NAME host)
# Installed without headers: the conformance kit and `beckon` need it at run time.
install(TARGETS beckon_host EXPORT beckonTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

add_subdirectory(conformance)

add_executable(beckon src/main.cpp src/cli_deploy.cpp src/cli_plugins.cpp src/cli_bus.cpp)
target_link_libraries(beckon PRIVATE beckon_host beckon_conformance beckon::cli beckon::recording)
# beckon VERB runs beckon-VERB: next to beckon in the build tree, from libexec/beckon installed.
target_compile_definitions(beckon PRIVATE BECKON_INSTALL_LIBEXEC_DIR="${CMAKE_INSTALL_FULL_LIBEXECDIR}/beckon")
target_compile_options(beckon PRIVATE ${BECKON_WARNINGS})
install(TARGETS beckon RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
