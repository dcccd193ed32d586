# beckon::pointing: where an arm points (seeds 000 and 003), which arm, when a pointing is held,
# and the hand zones of seed 004. pointing.hpp is free of the bus types; body.hpp reads a
# Skeleton message into a Body.
beckon_library(pointing SOURCES src/pointing.cpp PUBLIC beckon::geometry)
