# beckon::charlie: the byte API of Charlie, seed 004's low-cost robot (direct commands and
# script slots, as its WebSocket server reads them) and the robot backend.charlie_sim simulates
# (motors, camera servo, distance sensor, script slots in files). No bus, no network: backend.charlie and
# backend.charlie_sim put these bytes on a WebSocket.
beckon_library(charlie SOURCES src/protocol.cpp src/robot.cpp PUBLIC beckon::geometry PRIVATE beckon::files)
