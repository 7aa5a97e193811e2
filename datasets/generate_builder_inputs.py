#!/usr/bin/env python3
"""Inputs of the builders: closed triangle surfaces for `photic build tetgen` (OFF, in
datasets/surfaces/) and scattered samples for `photic build points` (CSV, in datasets/samples/).

  sphere.off  icosphere (3 subdivisions, 1280 triangles), radius 0.6, centred at 0
  torus.off   48 x 24 parametric torus, R 0.6, r 0.25 (the analytic `torus` field's surface)
  bumpy.off   icosphere (4 subdivisions, 5120 triangles) pushed out to the analytic
              `bumpy_sphere` radius 0.6 (1 + 0.12 sin^4(theta) sin(4 theta) cos(5 phi))

  samples/blobs.csv  2000 random points in [-1,1]^3 (seeded), value = three Gaussian blobs

Triangles are counter-clockwise seen from outside. Deterministic: run it again to get the
same files, byte for byte.
"""
import math
import os
import random
import sys


def icosphere(levels):
    t = (1 + 5 ** 0.5) / 2
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
             (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    verts = [normalize(v) for v in verts]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(levels):
        midpoint = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                pa, pb = verts[a], verts[b]
                verts.append(normalize(tuple((pa[k] + pb[k]) / 2 for k in range(3))))
                midpoint[key] = len(verts) - 1
            return midpoint[key]

        new = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    return verts, faces


def normalize(v):
    n = math.sqrt(sum(x * x for x in v))
    return tuple(x / n for x in v)


def torus(R, r, nu, nv):
    verts = []
    for i in range(nu):
        u = 2 * math.pi * i / nu
        for j in range(nv):
            v = 2 * math.pi * j / nv
            verts.append(((R + r * math.cos(v)) * math.cos(u), (R + r * math.cos(v)) * math.sin(u), r * math.sin(v)))
    faces = []
    for i in range(nu):
        for j in range(nv):
            a, b = i * nv + j, ((i + 1) % nu) * nv + j
            c, d = ((i + 1) % nu) * nv + (j + 1) % nv, i * nv + (j + 1) % nv
            faces += [(a, b, c), (a, c, d)]
    return verts, faces


def bumpy_radius(p):
    x, y, z = p
    theta = math.acos(max(-1.0, min(1.0, z)))
    phi = math.atan2(y, x)
    return 0.6 * (1 + 0.12 * math.sin(theta) ** 4 * math.sin(4 * theta) * math.cos(5 * phi))


def number(x):
    s = ("%.6f" % x).rstrip("0").rstrip(".")  # 6 decimals, no trailing zeros
    return "0" if s in ("", "-0") else s


def write_off(path, verts, faces):
    with open(path, "w", newline="\n") as f:
        f.write("OFF\n%d %d 0\n" % (len(verts), len(faces)))
        for v in verts:
            f.write("%s %s %s\n" % tuple(number(x) for x in v))
        for a, b, c in faces:
            f.write("3 %d %d %d\n" % (a, b, c))


def blobs(n, seed):
    rng = random.Random(seed)
    centres = [((-0.4, -0.3, 0.0), 0.35), ((0.45, 0.2, 0.25), 0.3), ((0.0, 0.45, -0.4), 0.25)]
    rows = []
    for _ in range(n):
        p = tuple(rng.uniform(-1, 1) for _ in range(3))
        v = sum(math.exp(-sum((p[k] - c[k]) ** 2 for k in range(3)) / (2 * s * s)) for c, s in centres)
        rows.append(p + (v,))
    # The cube's corners, so that the convex hull is the whole cube.
    for corner in [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]:
        rows.append(corner + (0.0,))
    return rows


def main():
    root = os.path.dirname(os.path.abspath(__file__))
    if len(sys.argv) > 1:
        root = sys.argv[1]
    out = os.path.join(root, "surfaces")
    os.makedirs(out, exist_ok=True)
    verts, faces = icosphere(3)
    write_off(os.path.join(out, "sphere.off"), [tuple(0.6 * x for x in v) for v in verts], faces)
    write_off(os.path.join(out, "torus.off"), *torus(0.6, 0.25, 48, 24))
    verts, faces = icosphere(4)
    write_off(os.path.join(out, "bumpy.off"), [tuple(bumpy_radius(v) * x for x in v) for v in verts], faces)
    os.makedirs(os.path.join(root, "samples"), exist_ok=True)
    with open(os.path.join(root, "samples", "blobs.csv"), "w", newline="\n") as f:
        f.write("x,y,z,density\n")
        for row in blobs(2000, 11):
            f.write(",".join(number(x) for x in row) + "\n")


if __name__ == "__main__":
    main()
