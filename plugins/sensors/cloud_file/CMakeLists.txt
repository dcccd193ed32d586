# cloud.file reads PCD files with PCL (libpcl-dev; build option BECKON_WITH_PCL): PCL's headers
# stay in cloud_file.cpp, so nothing else compiles them.
beckon_add_plugin(cloud_file SOURCES cloud_file.cpp LIBRARIES beckon::cloud beckon_dep::pcl)
