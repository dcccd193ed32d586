# speech.pocketsphinx and `beckon eval speech`. pocketsphinx (Debian: libpocketsphinx-dev,
# pocketsphinx-en-us) and OpenCV (the eval's plot) stay private to this folder.
find_package(PkgConfig REQUIRED)
pkg_check_modules(POCKETSPHINX REQUIRED pocketsphinx)
# Debian's libopencv-{core,imgproc,imgcodecs}-dev ship no CMake package (that comes with the
# much larger libopencv-dev), so the three libraries are found directly.
find_path(OPENCV_INCLUDE_DIR opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs)
  find_library(OPENCV_${module}_LIBRARY NAMES opencv_${module} REQUIRED)
  list(APPEND OPENCV_PLOT_LIBRARIES ${OPENCV_${module}_LIBRARY})
endforeach()

# Endpointer, recogniser and stream: shared by the plugin and the evaluator.
add_library(beckon_speech STATIC endpointer.cpp recognizer.cpp stream.cpp)
target_include_directories(beckon_speech PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(beckon_speech SYSTEM PRIVATE ${POCKETSPHINX_INCLUDE_DIRS})
target_link_libraries(beckon_speech PRIVATE ${POCKETSPHINX_LIBRARIES})
target_compile_options(beckon_speech PRIVATE ${BECKON_WARNINGS})
set_target_properties(beckon_speech PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

beckon_add_plugin(speech_pocketsphinx SOURCES speech_pocketsphinx.cpp LIBRARIES beckon_speech beckon_grammar)

add_executable(beckon-eval-speech eval_speech.cpp plot.cpp)
target_link_libraries(beckon-eval-speech PRIVATE beckon_speech beckon_grammar beckon_audio beckon_sdk
                      ${OPENCV_PLOT_LIBRARIES})
target_include_directories(beckon-eval-speech SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_compile_options(beckon-eval-speech PRIVATE ${BECKON_WARNINGS})
install(TARGETS beckon-eval-speech RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
