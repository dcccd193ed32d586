# The host library: registry, config, lifecycle and runtime. The `beckon` CLI and the conformance
# kit are thin layers over it.
add_library(beckon_host SHARED
  src/lifecycle.cpp
  src/registry.cpp
  src/config.cpp
  src/runtime.cpp)
add_library(beckon::host ALIAS beckon_host)
target_include_directories(beckon_host PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(beckon_host PUBLIC beckon_sdk PRIVATE yaml-cpp ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_options(beckon_host PRIVATE ${BECKON_WARNINGS})
target_compile_definitions(beckon_host PRIVATE
  BECKON_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${BECKON_PLUGIN_SUBDIR}")
set_target_properties(beckon_host PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 1 EXPORT_NAME host)

add_executable(beckon src/main.cpp src/cli_bus.cpp src/cli_grammar.cpp)
target_link_libraries(beckon PRIVATE beckon_host beckon_conformance beckon_grammar)
target_compile_options(beckon PRIVATE ${BECKON_WARNINGS})

install(TARGETS beckon_host EXPORT beckonTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS beckon RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/beckon DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
