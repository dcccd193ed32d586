# The floor of configs/scitos-sim.yaml in ROS map_server's format (drawn by
# tools/make_scitos_map.py): 12 m x 8 m, a corridor along y = 3..5 m between the lab (lower left),
# the kitchen (lower right), the office (upper left) and the museum (upper right).
image: scitos-lab.pgm
resolution: 0.05
origin: [-0.5, -0.5, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
