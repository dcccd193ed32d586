# beckon::deixis: seed 003's deictic grounding geometry (rays, angles to objects, the cull,
# P(target | pose), interest, the floor point), the world model read from YAML, and grounding a
# referring expression (class, attributes, side, order) among the objects pointed at. No bus
# types; fusion.grounding adapts it.
beckon_library(deixis SOURCES src/deixis.cpp src/world.cpp src/grounding.cpp src/history.cpp
  PUBLIC beckon::pointing PRIVATE beckon::text yaml-cpp)
