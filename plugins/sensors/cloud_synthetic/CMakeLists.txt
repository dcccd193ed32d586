# cloud.synthetic over beckon::handsynth and beckon::cloud. The shipped script is configs/charlie's,
# found in the source tree or, installed, in share/beckon/charlie.
beckon_add_plugin(cloud_synthetic SOURCES cloud_synthetic.cpp
  LIBRARIES beckon::handsynth beckon::cloud beckon::skeleton beckon::files yaml-cpp)
target_compile_definitions(cloud_synthetic PRIVATE
  BECKON_SYNTHETIC_SCRIPT_DIRS="${PROJECT_SOURCE_DIR}/configs/charlie:${CMAKE_INSTALL_FULL_DATADIR}/beckon/charlie")
install(FILES ${PROJECT_SOURCE_DIR}/configs/charlie/experiment4.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/beckon/charlie)
