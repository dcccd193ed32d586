# `beckon gesture train|synthetic|info`: template databases for gesture.dtw (the synthetic
# gestures come from the scenarios' library).
beckon_tool(beckon-gesture SOURCES gesture_tool.cpp LIBRARIES beckon::cli beckon::gesture beckon_scenario)
