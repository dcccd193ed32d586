# Confusion-matrix pictures for the evaluators (beckon eval speech, beckon eval gestures) and the
# picture of the path a robot drove.
# Debian's libopencv-{core,imgproc,imgcodecs}-dev ship no CMake package (that comes with the
# much larger libopencv-dev), so the three libraries are found directly; OpenCV's headers stay
# private to this library.
find_path(OPENCV_INCLUDE_DIR opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs)
  find_library(OPENCV_${module}_LIBRARY NAMES opencv_${module} REQUIRED)
  list(APPEND OPENCV_PLOT_LIBRARIES ${OPENCV_${module}_LIBRARY})
endforeach()
add_library(beckon_eval_plot STATIC confusion_plot.cpp path_plot.cpp)
target_include_directories(beckon_eval_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(beckon_eval_plot SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(beckon_eval_plot PRIVATE ${OPENCV_PLOT_LIBRARIES})
target_compile_options(beckon_eval_plot PRIVATE ${BECKON_WARNINGS})

# `beckon plot route`: a run's route from its bus log, over the deployment's occupancy map
# (backend.navigation_sim's map reader).
add_executable(beckon-plot plot_tool.cpp)
target_link_libraries(beckon-plot PRIVATE beckon_eval_plot navigation_core beckon_sdk)
target_compile_options(beckon-plot PRIVATE ${BECKON_WARNINGS})
install(TARGETS beckon-plot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
