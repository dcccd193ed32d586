# cloud.openni2 links OpenNI2 (Debian: libopenni2-dev). Its depth-to-cloud conversion is a core of
# its own (no OpenNI2), which the unit tests link directly.
beckon_plugin_core(cloud_openni2_core SOURCES depth_cloud.cpp LIBRARIES beckon::geometry)
beckon_add_plugin(cloud_openni2 SOURCES cloud_openni2.cpp
  LIBRARIES cloud_openni2_core beckon::cloud beckon_dep::openni2 Threads::Threads)
# As skeleton.openni2: libOpenNI2's static initialisers allocate process-wide state that its
# unloading never frees, so once loaded the plugin (and libOpenNI2) stays loaded.
target_link_options(cloud_openni2 PRIVATE "LINKER:-z,nodelete")
