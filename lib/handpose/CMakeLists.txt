# beckon::handpose: seed 004's static hand poses from depth clouds — crop around the skeleton's
# hand joint, Euclidean clustering, VFH, a k-NN vote over a trained database — and labelled hand
# clouds on disk. PCL (and FLANN under it) is PRIVATE: the headers show plain points only, so
# plugins and tools that include them compile without PCL's headers.
beckon_library(handpose SOURCES src/extract.cpp src/classifier.cpp src/dataset.cpp src/training.cpp
  PUBLIC beckon::geometry beckon::pointing
  PRIVATE beckon_dep::pcl nlohmann_json::nlohmann_json)
