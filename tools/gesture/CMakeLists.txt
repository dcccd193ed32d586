# `beckon gesture train|info`: template databases for gesture.dtw.
beckon_tool(beckon-gesture SOURCES gesture_tool.cpp LIBRARIES beckon::gesture beckon::sdk)
