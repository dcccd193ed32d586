# beckon::geometry: angles (degrees, radians, wrapping), the planar pose and the ROS messages
# that carry one. Header-only.
beckon_library(geometry PUBLIC beckon::sdk)
