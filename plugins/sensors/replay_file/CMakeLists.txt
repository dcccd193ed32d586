beckon_add_plugin(replay_file SOURCES replay_file.cpp LIBRARIES beckon::recording)
