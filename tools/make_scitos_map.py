#!/usr/bin/env python3
"""Draws configs/maps/scitos-lab.pgm, the floor the Scitos simulation drives on (map_server
format: 254 free, 0 occupied, 5 cm cells). A 12 m x 8 m floor: a corridor along y = 3..5 m, the
lab and the kitchen below it, the office and the museum above, one door each, a table in the lab.
Run from the repository root; the YAML and the rooms file next to it are written by hand."""
import sys

RES = 0.05
ORIGIN = (-0.5, -0.5)          # the map's lower left corner, metres
WIDTH, HEIGHT = 13.0, 9.0      # metres
WALL = 0.1                     # wall thickness, metres

cols, rows = round(WIDTH / RES), round(HEIGHT / RES)
occupied = [[False] * cols for _ in range(rows)]  # row 0 = lowest y


def box(x0, y0, x1, y1):
    for r in range(rows):
        y = ORIGIN[1] + (r + 0.5) * RES
        if not (y0 <= y <= y1):
            continue
        for c in range(cols):
            x = ORIGIN[0] + (c + 0.5) * RES
            if x0 <= x <= x1:
                occupied[r][c] = True


def hwall(y, x0, x1, doors=()):
    """A wall along x at height y, with doors (x_from, x_to) left open."""
    edges = [x0] + [e for d in doors for e in d] + [x1]
    for a, b in zip(edges[0::2], edges[1::2]):
        box(a, y - WALL / 2, b, y + WALL / 2)


def vwall(x, y0, y1):
    box(x - WALL / 2, y0, x + WALL / 2, y1)


# Outer walls of the 12 x 8 m floor.
hwall(0, 0, 12)
hwall(8, 0, 12)
vwall(0, 0, 8)
vwall(12, 0, 8)
# The corridor's walls, a door into each room.
hwall(3, 0, 12, doors=[(2.0, 3.2), (8.8, 10.0)])   # lab, kitchen
hwall(5, 0, 12, doors=[(1.5, 2.7), (9.0, 10.2)])   # office, museum
vwall(6, 0, 3)   # lab | kitchen
vwall(5, 5, 8)   # office | museum
box(3.5, 0.8, 4.5, 1.6)  # a table in the lab

out = sys.argv[1] if len(sys.argv) > 1 else "configs/maps/scitos-lab.pgm"
with open(out, "wb") as f:
    f.write(b"P5\n# beckon: tools/make_scitos_map.py\n%d %d\n255\n" % (cols, rows))
    for r in reversed(range(rows)):  # the image's top row is the map's highest y
        f.write(bytes(0 if occupied[r][c] else 254 for c in range(cols)))
