beckon_add_plugin(diffdrive_sim SOURCES diffdrive_sim.cpp LIBRARIES beckon::nav beckon::text)
