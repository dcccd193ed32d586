beckon_add_plugin(audio_file SOURCES audio_file.cpp LIBRARIES beckon::audio)
