# beckon::skeleton: the Kinect joint frame, Skeleton message joints, MSR Action3D clips and the
# bridge between frames, Skeleton messages and recordings.
beckon_library(skeleton SOURCES src/msr_action3d.cpp PUBLIC beckon::sdk beckon::recording)
