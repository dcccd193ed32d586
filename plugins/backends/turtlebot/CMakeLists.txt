beckon_add_plugin(turtlebot SOURCES turtlebot.cpp LIBRARIES beckon::nav beckon::text)
