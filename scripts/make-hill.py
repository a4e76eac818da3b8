#!/usr/bin/env python3
"""Writes configs/fire/hill-elevation.asc, the terrain of configs/fire/hill.toml and
configs/fire/alexandridis-hill.toml: a 40 x 40 grid of 10 m cells (an ESRI ASCII grid), a
plain at 100 m with a round hill whose top, 60 m up, stands at row 20, column 28 (1-based),
its sides falling off as a Gaussian of 8 cells' spread: slopes up to 24.5 degrees, 8 cells
from the top.

    python3 scripts/make-hill.py > configs/fire/hill-elevation.asc

Deterministic: the same file every time (two decimals)."""
import math

ROWS, COLS, SIZE = 40, 40, 10.0
TOP_ROW, TOP_COL, SPREAD, HEIGHT, BASE = 20, 28, 8.0, 60.0, 100.0

print(f"ncols {COLS}")
print(f"nrows {ROWS}")
print("xllcorner 500000")
print("yllcorner 4100000")
print(f"cellsize {SIZE:g}")
print("NODATA_value -9999")
for r in range(1, ROWS + 1):
    row = []
    for c in range(1, COLS + 1):
        d2 = (r - TOP_ROW) ** 2 + (c - TOP_COL) ** 2
        row.append(f"{BASE + HEIGHT * math.exp(-d2 / (2 * SPREAD**2)):.2f}")
    print(" ".join(row))
