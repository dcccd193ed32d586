# `beckon handpose synth|train|info`: synthetic Kinect hand clouds and gesture.handpose's databases.
beckon_tool(beckon-handpose SOURCES handpose_tool.cpp LIBRARIES beckon::cli beckon::cloud beckon::handpose beckon::handsynth beckon::recording beckon::text)
