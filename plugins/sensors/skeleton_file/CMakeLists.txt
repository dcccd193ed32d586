# MSR Action3D files are read with gesture.dtw's reader (beckon_dtw, static, hidden symbols).
beckon_add_plugin(skeleton_file SOURCES skeleton_file.cpp LIBRARIES beckon_dtw)
