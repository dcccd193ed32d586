# beckon::gesture: DTW (exact, pruned, anti-diagonal), trajectory features, resting-pose
# segmentation, the template database and the nearest-template recogniser (seed 000).
beckon_library(gesture
  SOURCES src/dtw.cpp src/features.cpp src/segmenter.cpp src/database.cpp src/recognizer.cpp
  PUBLIC beckon::skeleton Threads::Threads PRIVATE beckon::files)
