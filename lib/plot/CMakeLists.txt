# beckon::plot: confusion matrices and robot paths as PNG (OpenCV, in the .cpp files only), and
# the percentiles the evaluators print.
beckon_library(plot SOURCES src/confusion.cpp src/path.cpp PRIVATE beckon_dep::opencv)
