#!/usr/bin/env python3
"""Writes the paper's torus case as an OFF tet mesh: a regular grid over [-1,1]^3, each
cell split into six tets along its main diagonal, with the scalar
f = (R - sqrt(x^2 + y^2))^2 + z^2 - r^2 (R = 0.6, r = 0.25; the torus is f = 0).

usage: generate_torus_off.py N out.off   (N points per axis)"""
import math
import sys


def main():
    n = int(sys.argv[1])
    out = sys.argv[2]
    R, r = 0.6, 0.25
    pts = []
    for k in range(n):
        for j in range(n):
            for i in range(n):
                x, y, z = (-1 + 2 * i / (n - 1), -1 + 2 * j / (n - 1), -1 + 2 * k / (n - 1))
                f = (R - math.hypot(x, y)) ** 2 + z * z - r * r
                pts.append((x, y, z, f))
    vid = lambda i, j, k: i + n * (j + n * k)
    six = [(0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)]
    tets = []
    for k in range(n - 1):
        for j in range(n - 1):
            for i in range(n - 1):
                p = [vid(i, j, k), vid(i + 1, j, k), vid(i + 1, j + 1, k), vid(i, j + 1, k),
                     vid(i, j, k + 1), vid(i + 1, j, k + 1), vid(i + 1, j + 1, k + 1), vid(i, j + 1, k + 1)]
                tets += [tuple(p[c] for c in t) for t in six]
    with open(out, "w") as f:
        f.write(f"{len(pts)} {len(tets)}\n")
        for x, y, z, s in pts:
            f.write(f"{x:.9g} {y:.9g} {z:.9g} {s:.9g}\n")
        for t in tets:
            f.write("%d %d %d %d\n" % t)


if __name__ == "__main__":
    main()
