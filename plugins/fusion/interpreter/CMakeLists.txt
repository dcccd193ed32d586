# fusion.interpreter. The map of known rooms (unit_rooms) and the decisions (slots + pose ->
# action and reply; unit_interpreter) have no DDS.
beckon_plugin_core(interpreter_core SOURCES rooms.cpp interpreter.cpp
  LIBRARIES beckon::geometry beckon::files yaml-cpp PRIVATE beckon_dep::nanoflann)
beckon_add_plugin(interpreter SOURCES interpreter_plugin.cpp LIBRARIES interpreter_core)
