# backend.navigation_sim: a robot with a navigation stack, simulated on an occupancy map
# (beckon::nav: map_server maps, A* paths and unicycle kinematics).
beckon_add_plugin(navigation_sim SOURCES navigation_sim.cpp LIBRARIES beckon::nav beckon::text)
