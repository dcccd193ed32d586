# gesture.dtw (issue 4, in progress): DTW, MSR Action3D clips and features as a library, and
# `beckon eval gestures`; the plugin comes with the skeleton bus type.
add_library(beckon_dtw STATIC dtw.cpp msr_action3d.cpp features.cpp)
target_include_directories(beckon_dtw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(beckon_dtw PUBLIC Threads::Threads)
target_compile_options(beckon_dtw PRIVATE ${BECKON_WARNINGS})
set_target_properties(beckon_dtw PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

add_executable(beckon-eval-gestures eval_gestures.cpp)
target_link_libraries(beckon-eval-gestures PRIVATE beckon_dtw beckon_sdk)
target_compile_options(beckon-eval-gestures PRIVATE ${BECKON_WARNINGS})
install(TARGETS beckon-eval-gestures RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
