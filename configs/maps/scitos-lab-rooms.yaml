# Known rooms of configs/maps/scitos-lab.yaml in seed 001's format (map frame, metres).
# fusion.interpreter rewrites this file when told "this is the X": deployments point it at a
# copy they own (tools/demo-scitos.sh does).
rooms:
  robot_laboratory: [1.5, 1.5]   # "the lab", "the robot laboratory"
  kitchen: [9.5, 1.5]
  office: [2.0, 6.8]
  museum: [8.5, 6.8]
  corridor: [6.0, 4.0]
