#!/usr/bin/env python3
"""Writes COUNT small OBJ bumps (disks of 8.. squares a side, two triangles each) into DIR as
bumpNN.obj: quick assets for the batch tests and benchmarks. Usage: make_bumps.py COUNT DIR"""
import sys

count, folder = int(sys.argv[1]), sys.argv[2]
for k in range(count):
    n, h = 8 + k % 15, 0.3 + 0.05 * (k % 15)
    with open(f"{folder}/bump{k:02d}.obj", "w") as f:
        for j in range(n + 1):
            for i in range(n + 1):
                x, y = i / n - 0.5, j / n - 0.5
                f.write(f"v {x} {y} {h * (0.25 - x * x - y * y)}\n")
        for j in range(n):
            for i in range(n):
                a = j * (n + 1) + i + 1
                f.write(f"f {a} {a + 1} {a + n + 2}\nf {a} {a + n + 2} {a + n + 1}\n")
