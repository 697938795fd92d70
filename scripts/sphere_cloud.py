#!/usr/bin/env python3
"""Writes a deterministic cloud of overlapping spheres above the ground (`x y z r` lines) for
`--spheres-file`: the distant pass's stress case (many billboards per pixel, hidden spheres).

    python3 scripts/sphere_cloud.py 2500 > cloud.txt
    vkao bench --scene sphere-on-plane --spheres-file cloud.txt \
        --sweep distant_accumulation=multiply,bitmask
"""
import random
import sys

count = int(sys.argv[1]) if len(sys.argv) > 1 else 2500
rng = random.Random(2500)
for _ in range(count):
    x, z = rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5)
    y = rng.uniform(0.2, 2.2)
    print(f"{x:.5f} {y:.5f} {z:.5f} {rng.uniform(0.03, 0.15):.5f}")
