# gesture.handpose over beckon::handpose (PCL stays inside that library's sources). The shipped
# database is found in the source tree or, installed, in share/beckon/handpose.
beckon_add_plugin(gesture_handpose SOURCES gesture_handpose.cpp
  LIBRARIES beckon::handpose beckon::cloud beckon::pointing beckon::files)
target_compile_definitions(gesture_handpose PRIVATE
  BECKON_HANDPOSE_DB_DIRS="${CMAKE_CURRENT_SOURCE_DIR}/models:${CMAKE_INSTALL_FULL_DATADIR}/beckon/handpose")
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/beckon/handpose FILES_MATCHING PATTERN "*.json")
