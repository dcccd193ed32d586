# beckon::plot: confusion matrices and robot paths as PNG (OpenCV, in the .cpp files only), and
# the percentiles the evaluators print. Built without OpenCV, drawing says so.
if(BECKON_WITH_OPENCV)
  beckon_library(plot SOURCES src/confusion.cpp src/path.cpp PRIVATE beckon_dep::opencv beckon::text)
else()
  beckon_library(plot SOURCES src/without_opencv.cpp)
endif()
