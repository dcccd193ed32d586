# The room of configs/deictic-sim.yaml (frame odom: the simulated TurtleBot starts at the origin
# facing +x, where the skeleton sensor also stands). The person stands 2.5 m ahead of it, facing
# it; two boxes to the robot's right of the person, a chair to its left, a door behind the robot.
frame: odom
objects:
  - {id: box_red, class: box, position: [3.27, -1.52, 0.3], extent: [0.3, 0.3, 0.3], attributes: {colour: red, size: large}}
  - {id: box_blue, class: box, position: [1.73, -1.52, 0.3], extent: [0.3, 0.3, 0.3], attributes: {colour: blue, size: large}}
  - {id: chair_green, class: chair, position: [2.23, 1.7, 0.45], extent: [0.25, 0.25, 0.45], attributes: {colour: green}}
  - {id: door, class: door, position: [-2.0, 0.0, 1.0], extent: [0.05, 0.45, 1.0]}
