#!/usr/bin/env python3
"""`wsan coverage` against an independent reference: Shapely's (GEOS's) union of the
sensing discs, each a 1024-gon.

    python scripts/check-coverage.py WSAN_BINARY [CASES]

Draws CASES random deployments (a fixed seed: the same ones every time) of 30 to 250
sensors on small domains, writes each as a `file` deployment, and holds what `wsan
coverage --json` prints to the reference: the share covered at least once within 1e-5
(the polygons' own error is a few millionths), at least twice and three times within
1e-3 of the domain (the scan's stated bound), and the sensors with no radio path to a
corner node exactly (a breadth-first search here), and the number of holes no fewer than
the reference's holes two strips (2r/32) high or more, which a scan line surely crosses,
and no more than one over all of the reference's (the README says what the scan misses:
ground wholly between two of its lines). It prints the hole counts beside the
reference's. Exits 1 on the first field out of bounds.
"""

import json
import math
import os
import random
import subprocess
import sys
import tempfile

from shapely.geometry import Point, box
from shapely.ops import unary_union
from shapely.strtree import STRtree

SCENARIO = """seed = 1
[grid]
rows = {rows}
cols = {cols}
cell_size_m = {l}
[fire]
model = "none"
ignitions = [{{ cell = [1, 1], at_s = 0.0 }}]
[sensors]
deployment = "file"
positions = "positions.csv"
sensing_range_m = {r}
[radio]
range_m = {radio}
[[actors]]
planner = "paper"
speed_mps = 1.0
extinguish_s_per_cell = 30.0
"""


def reference(pts, w, h, r, radio):
    """The shares covered 1, 2, 3 times, the holes (count, largest) and the sensors cut off."""
    dom = box(0, 0, w, h)
    discs = [Point(p).buffer(r, quad_segs=256) for p in pts]
    union = unary_union(discs)
    tree = STRtree(discs)
    near = {i: set() for i in range(len(pts))}
    for i, d in enumerate(discs):
        for j in tree.query(d):
            j = int(j)
            if j != i and math.dist(pts[i], pts[j]) < 2 * r:
                near[i].add(j)
    twice = [discs[i].intersection(discs[j]) for i in near for j in near[i] if j > i]
    thrice = []
    for i in near:
        for j in near[i]:
            if j > i:
                for k in near[i] & near[j]:
                    if k > j:
                        g = discs[i].intersection(discs[j]).intersection(discs[k])
                        if not g.is_empty:
                            thrice.append(g)
    area = w * h
    share = lambda gs: unary_union(gs).intersection(dom).area / area if gs else 0.0
    uncovered = dom.difference(union)
    holes = [g for g in getattr(uncovered, "geoms", [uncovered]) if g.area > 1e-9]
    # Those at least two of the scan's strips (r/32) high: a scan line surely crosses each.
    tall = [g for g in holes if g.bounds[3] - g.bounds[1] >= 2 * r / 32]
    # Breadth-first from the sensors each corner node hears.
    slack = radio * (1 + 1e-12)
    corners = [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)]
    reached = {i for i, p in enumerate(pts) if any(math.dist(p, c) <= slack for c in corners)}
    frontier = list(reached)
    while frontier:
        nxt = []
        for i in frontier:
            for j in range(len(pts)):
                if j not in reached and math.dist(pts[i], pts[j]) <= slack:
                    reached.add(j)
                    nxt.append(j)
        frontier = nxt
    return {
        "covered": union.intersection(dom).area / area,
        "twice": share(twice),
        "thrice": share(thrice),
        "holes": len(holes),
        "tall_holes": len(tall),
        "largest": max((g.area for g in holes), default=0.0),
        "cut_off": len(pts) - len(reached),
    }


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    wsan, cases = sys.argv[1], int(sys.argv[2]) if len(sys.argv) == 3 else 24
    draw = random.Random(20261225)
    same_holes, worst_largest = 0, 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for case in range(cases):
            rows, cols, l = draw.choice([(10, 10, 10.0), (8, 15, 10.0), (20, 20, 5.0)])
            w, h = cols * l, rows * l
            n, r = draw.choice([30, 60, 120, 250]), draw.choice([4.0, 6.0, 9.0])
            radio = draw.choice([12.0, 20.0])
            pts = [(draw.uniform(0, w), draw.uniform(0, h)) for _ in range(n)]
            with open(os.path.join(tmp, "positions.csv"), "w") as f:
                f.write("x_m,y_m\n" + "".join(f"{x!r},{y!r}\n" for x, y in pts))
            path = os.path.join(tmp, "scenario.toml")
            with open(path, "w") as f:
                f.write(SCENARIO.format(rows=rows, cols=cols, l=l, r=r, radio=radio))
            got = json.loads(
                subprocess.run([wsan, "coverage", path, "--json"], check=True,
                               capture_output=True, text=True).stdout)
            want = reference(pts, w, h, r, radio)
            held = [
                ("covered", got["covered"], want["covered"], 1e-5),
                ("covered_k[1]", got["covered_k"][1], want["twice"], 1e-3),
                ("covered_k[2]", got["covered_k"][2], want["thrice"], 1e-3),
                ("disconnected_sensors", got["disconnected_sensors"], want["cut_off"], 0),
            ]
            if not want["tall_holes"] <= got["holes"] <= want["holes"] + 1:
                sys.exit(f"case {case} ({n} sensors, r = {r} m, {rows} x {cols} cells of {l} m): "
                         f"holes is {got['holes']}, the reference {want['holes']} "
                         f"({want['tall_holes']} two strips high or more; expected from those to one over all)")
            for key, a, b, within in held:
                if abs(a - b) > within:
                    sys.exit(f"case {case} ({n} sensors, r = {r} m, {rows} x {cols} cells of {l} m): "
                             f"{key} is {a}, the reference {b} (expected within {within})")
            same_holes += got["holes"] == want["holes"]
            if want["largest"] > 0:
                worst_largest = max(worst_largest, abs(got["largest_hole_m2"] - want["largest"]) / want["largest"])
            print(f"case {case:2}: {n:3} sensors, r = {r} m: covered {got['covered']:.6f} "
                  f"(reference {want['covered']:.6f}), holes {got['holes']} (reference {want['holes']}, "
                  f"{want['tall_holes']} of them two strips high or more)")
    print(f"{cases} deployments: the covered shares, the sensors cut off and the holes agree with the reference; "
          f"the hole count agrees in {same_holes}, the largest hole's area within "
          f"{100 * worst_largest:.2f}% at worst")


if __name__ == "__main__":
    main()
