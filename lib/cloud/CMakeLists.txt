# beckon::cloud: geometry::OrganisedCloud to and from ROS 2's sensor_msgs/PointCloud2 (x, y, z
# float32), the layout checked on the way in. Message types only, no DDS entity and no PCL.
beckon_library(cloud SOURCES src/pointcloud2.cpp PUBLIC beckon::geometry beckon::sdk)
