# Bus types: every IDL file is generated once, into libbeckon_msgs, with the JSON codecs.
find_program(BECKON_IDLC idlc REQUIRED)
set(BECKON_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/ros.idl ${CMAKE_CURRENT_SOURCE_DIR}/idl/beckon.idl)
set(BECKON_GEN_DIR ${PROJECT_BINARY_DIR}/generated/beckon/idl)
set(BECKON_GEN_SOURCES)
set(BECKON_GEN_HEADERS)
foreach(idl ${BECKON_IDL_FILES})
  get_filename_component(stem ${idl} NAME_WE)
  add_custom_command(
    OUTPUT ${BECKON_GEN_DIR}/${stem}.c ${BECKON_GEN_DIR}/${stem}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${BECKON_GEN_DIR}
    COMMAND ${BECKON_IDLC} -Wno-implicit-extensibility -I ${CMAKE_CURRENT_SOURCE_DIR}/idl
            -o ${BECKON_GEN_DIR} ${idl}
    DEPENDS ${BECKON_IDL_FILES}
    COMMENT "idlc ${stem}.idl")
  list(APPEND BECKON_GEN_SOURCES ${BECKON_GEN_DIR}/${stem}.c)
  list(APPEND BECKON_GEN_HEADERS ${BECKON_GEN_DIR}/${stem}.h)
endforeach()

add_library(beckon_msgs SHARED ${BECKON_GEN_SOURCES} src/msgs.cpp)
add_library(beckon::msgs ALIAS beckon_msgs)
set_source_files_properties(${BECKON_GEN_SOURCES} PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(beckon_msgs PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(beckon_msgs PUBLIC CycloneDDS::ddsc nlohmann_json::nlohmann_json)
target_compile_options(beckon_msgs PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${BECKON_WARNINGS}>)
set_target_properties(beckon_msgs PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 1 EXPORT_NAME msgs)

# The plugin SDK is header-only over the C ABI and the message library.
add_library(beckon_sdk INTERFACE)
add_library(beckon::sdk ALIAS beckon_sdk)
target_link_libraries(beckon_sdk INTERFACE beckon_msgs CycloneDDS::ddsc nlohmann_json::nlohmann_json)
target_compile_features(beckon_sdk INTERFACE cxx_std_20)
set_target_properties(beckon_sdk PROPERTIES EXPORT_NAME sdk)

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/BeckonPlugin.cmake)


install(TARGETS beckon_msgs beckon_sdk EXPORT beckonTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/beckon DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${BECKON_GEN_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/beckon/idl)
install(FILES ${BECKON_IDL_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/beckon/idl)

include(CMakePackageConfigHelpers)
set(BECKON_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/beckon)
configure_package_config_file(cmake/beckonConfig.cmake.in
  ${PROJECT_BINARY_DIR}/beckonConfig.cmake INSTALL_DESTINATION ${BECKON_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/beckonConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/beckonConfig.cmake ${PROJECT_BINARY_DIR}/beckonConfigVersion.cmake
  cmake/BeckonPlugin.cmake DESTINATION ${BECKON_CMAKE_DIR})
