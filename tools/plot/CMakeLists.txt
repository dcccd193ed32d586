# `beckon plot route`: a run's route from its bus log, over the deployment's occupancy map.
beckon_tool(beckon-plot SOURCES plot_tool.cpp LIBRARIES beckon::cli beckon::plot beckon::nav beckon::recording)
