# beckon::nav: occupancy grids from map_server files (read with OpenCV, in the .cpp only) and A*
# paths kept a robot radius from walls.
beckon_library(nav SOURCES src/occupancy.cpp PRIVATE yaml-cpp beckon_dep::opencv)
