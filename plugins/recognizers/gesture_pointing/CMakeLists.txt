# gesture.pointing over beckon::pointing.
beckon_add_plugin(gesture_pointing SOURCES gesture_pointing.cpp LIBRARIES beckon::pointing beckon::skeleton)
