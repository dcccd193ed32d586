# beckon::handsequence: seed 004's command layer over hand poses: the most frequent of three
# consecutive classifications confirms a pose, poses of one hand in one zone make a sequence of
# one to three, and a state machine read from YAML turns sequences into robot actions.
beckon_library(handsequence SOURCES src/machine.cpp PUBLIC beckon::text beckon::pointing PRIVATE yaml-cpp)
