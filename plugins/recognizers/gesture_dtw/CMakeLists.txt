# gesture.dtw: DTW, MSR Action3D clips, features, segmentation and the template database as a
# static library (shared with skeleton.file, beckon-gesture and beckon-eval-gestures), the plugin,
# and the tools.
add_library(beckon_dtw STATIC dtw.cpp msr_action3d.cpp features.cpp segmenter.cpp database.cpp recognizer.cpp)
target_include_directories(beckon_dtw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(beckon_dtw PRIVATE ${PROJECT_SOURCE_DIR}/sdk/include)  # beckon/json.hpp
target_link_libraries(beckon_dtw PUBLIC Threads::Threads)
target_compile_options(beckon_dtw PRIVATE ${BECKON_WARNINGS})
set_target_properties(beckon_dtw PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  POSITION_INDEPENDENT_CODE ON)

add_executable(beckon-eval-gestures eval_gestures.cpp)
target_link_libraries(beckon-eval-gestures PRIVATE beckon_dtw beckon_sdk beckon_eval_plot)
target_compile_options(beckon-eval-gestures PRIVATE ${BECKON_WARNINGS})
install(TARGETS beckon-eval-gestures RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The shipped template database is found in the source tree or, installed, in share/beckon/gestures.
beckon_add_plugin(gesture_dtw SOURCES gesture_dtw.cpp LIBRARIES beckon_dtw)
target_compile_definitions(gesture_dtw PRIVATE
  BECKON_GESTURE_DB_DIRS="${CMAKE_CURRENT_SOURCE_DIR}/templates:${CMAKE_INSTALL_FULL_DATADIR}/beckon/gestures")
install(DIRECTORY templates/ DESTINATION ${CMAKE_INSTALL_DATADIR}/beckon/gestures FILES_MATCHING PATTERN "*.json")

add_executable(beckon-gesture gesture_tool.cpp)
target_link_libraries(beckon-gesture PRIVATE beckon_dtw beckon_sdk)
target_compile_options(beckon-gesture PRIVATE ${BECKON_WARNINGS})
install(TARGETS beckon-gesture RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
