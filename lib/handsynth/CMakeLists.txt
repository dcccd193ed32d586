# beckon::handsynth: synthetic Kinect v1 depth clouds of an articulated hand (with its arm, body and
# a wall behind) in seed 004's static poses, for training and evaluating the hand-pose classifier.
# No PCL and no DDS: the model and the ray caster are plain C++.
beckon_library(handsynth SOURCES src/model.cpp src/render.cpp
  PUBLIC beckon::geometry beckon::pointing)
