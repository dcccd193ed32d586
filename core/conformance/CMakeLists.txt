# The conformance kit: a host of its own that drives one plugin through the plugin contract
# (registry, config validation, lifecycle, hostile input, real Cyclone DDS). `beckon check` runs
# it; third parties link beckon::conformance (or beckon::conformance_gtest) from the installed
# package. The host's headers stay private to it.
add_library(beckon_conformance SHARED conformance.cpp)
add_library(beckon::conformance ALIAS beckon_conformance)
target_include_directories(beckon_conformance PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(beckon_conformance PRIVATE beckon_host beckon::files)
target_compile_features(beckon_conformance PUBLIC cxx_std_20)
target_compile_options(beckon_conformance PRIVATE ${BECKON_WARNINGS})
set_target_properties(beckon_conformance PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 1 EXPORT_NAME conformance)
install(TARGETS beckon_conformance EXPORT beckonTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/beckon/conformance.hpp include/beckon/conformance_gtest.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/beckon)

find_package(GTest QUIET)
if(GTest_FOUND)
  add_library(beckon_conformance_gtest STATIC gtest.cpp)
  add_library(beckon::conformance_gtest ALIAS beckon_conformance_gtest)
  target_link_libraries(beckon_conformance_gtest PUBLIC beckon_conformance GTest::gtest)
  target_compile_options(beckon_conformance_gtest PRIVATE ${BECKON_WARNINGS})
  set_target_properties(beckon_conformance_gtest PROPERTIES EXPORT_NAME conformance_gtest)
  install(TARGETS beckon_conformance_gtest EXPORT beckonTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endif()
