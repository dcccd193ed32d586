# gesture.dtw over beckon::gesture. The shipped template database is found in the source tree
# or, installed, in share/beckon/gestures.
beckon_add_plugin(gesture_dtw SOURCES gesture_dtw.cpp LIBRARIES beckon::gesture beckon::files)
target_compile_definitions(gesture_dtw PRIVATE
  BECKON_GESTURE_DB_DIRS="${CMAKE_CURRENT_SOURCE_DIR}/templates:${CMAKE_INSTALL_FULL_DATADIR}/beckon/gestures")
install(DIRECTORY templates/ DESTINATION ${CMAKE_INSTALL_DATADIR}/beckon/gestures FILES_MATCHING PATTERN "*.json")
