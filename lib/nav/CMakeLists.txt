# beckon::nav: occupancy grids from map_server files and A* paths kept a robot radius from walls;
# the unicycle kinematics, ramps and braking speeds of differential-drive bases. Map images are
# read with OpenCV (in map_file.cpp only); built without it, loading a map says so.
beckon_library(nav SOURCES src/occupancy.cpp src/map_file.cpp src/motion.cpp
  PUBLIC beckon::geometry PRIVATE yaml-cpp $<TARGET_NAME_IF_EXISTS:beckon_dep::opencv>)
target_compile_definitions(beckon_nav PRIVATE BECKON_NAV_WITH_OPENCV=$<BOOL:${BECKON_WITH_OPENCV}>)
