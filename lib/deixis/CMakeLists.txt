# beckon::deixis: seed 003's deictic grounding geometry (rays, angles to objects, the cull,
# P(target | pose), interest, the floor point). No bus types; fusion.grounding adapts it.
beckon_library(deixis SOURCES src/deixis.cpp PUBLIC beckon::pointing)
