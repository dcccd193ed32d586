beckon_add_plugin(turtlebot SOURCES turtlebot.cpp)
