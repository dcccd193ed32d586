# gesture.dtw (issue 4, in progress): the DTW library first; the plugin comes with the skeleton type.
add_library(beckon_dtw STATIC dtw.cpp)
target_include_directories(beckon_dtw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(beckon_dtw PUBLIC Threads::Threads)
target_compile_options(beckon_dtw PRIVATE ${BECKON_WARNINGS})
set_target_properties(beckon_dtw PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
