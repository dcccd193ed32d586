# skeleton.file: MSR Action3D clips and recordings, read with beckon::skeleton.
beckon_add_plugin(skeleton_file SOURCES skeleton_file.cpp LIBRARIES beckon::skeleton)
