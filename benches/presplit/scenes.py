#!/usr/bin/env python3
"""Writes the two long-thin-triangle meshes of the pre-splitting figures in BENCHMARKS.md.

- `bunny_room.obj`: assets/bunny75k.obj standing on a floor and before a back wall, each
  one quad (two triangles) three times the bunny's extent, the whole turned 35° about the
  vertical: a handful of large triangles, not aligned with the axes, among small uniform
  ones, the case of a typical scene. (Axis-aligned, obvhs's preset splits none of them: a
  cut of a box flat in one axis saves too little area.)
- `needles.obj`: 50,000 needles, each one triangle 0.002 wide and 0.01 to 0.5 long
  (log-uniform), at seeded random places and directions in the unit cube (grass, hair,
  wire fences): the long ones' boxes are large against the average. (With one length,
  none is large against the average, and the preset splits none.)

Usage: benches/presplit/scenes.py OUT_DIR
"""
import math
import os
import random
import sys

out = sys.argv[1] if len(sys.argv) > 1 else "/tmp"
root = os.path.join(os.path.dirname(__file__), "..", "..")

verts, faces = [], []
with open(os.path.join(root, "assets", "bunny75k.obj")) as f:
    for line in f:
        p = line.split()
        if p and p[0] == "v":
            verts.append(tuple(map(float, p[1:4])))
        elif p and p[0] == "f":
            faces.append(tuple(int(x.split("/")[0]) for x in p[1:4]))
lo = [min(v[k] for v in verts) for k in range(3)]
hi = [max(v[k] for v in verts) for k in range(3)]
c = [(a + b) / 2 for a, b in zip(lo, hi)]
r = 1.5 * max(b - a for a, b in zip(lo, hi))
n = len(verts)
# Floor at the bunny's lowest y, wall behind it (at -z), both 2r across.
y0, z0 = lo[1], lo[2] - 0.05 * r
quad = [
    (c[0] - r, y0, c[2] - r), (c[0] + r, y0, c[2] - r), (c[0] + r, y0, c[2] + r), (c[0] - r, y0, c[2] + r),
    (c[0] - r, y0, z0), (c[0] + r, y0, z0), (c[0] + r, y0 + 2 * r, z0), (c[0] - r, y0 + 2 * r, z0),
]
ca, sa = math.cos(math.radians(35)), math.sin(math.radians(35))
turn = lambda v: (c[0] + ca * (v[0] - c[0]) + sa * (v[2] - c[2]), v[1], c[2] - sa * (v[0] - c[0]) + ca * (v[2] - c[2]))
with open(os.path.join(out, "bunny_room.obj"), "w") as f:
    f.write("# assets/bunny75k.obj on a floor before a wall (benches/presplit/scenes.py)\n")
    for v in verts + quad:
        f.write("v %.6f %.6f %.6f\n" % turn(v))
    for t in faces:
        f.write("f %d %d %d\n" % t)
    for b in (n, n + 4):
        f.write("f %d %d %d\nf %d %d %d\n" % (b + 1, b + 3, b + 2, b + 1, b + 4, b + 3))

rng = random.Random(1)
with open(os.path.join(out, "needles.obj"), "w") as f:
    f.write("# 50,000 seeded needles in the unit cube (benches/presplit/scenes.py)\n")
    for i in range(50000):
        p = [rng.random() for _ in range(3)]
        z, phi = rng.uniform(-1, 1), rng.uniform(0, 2 * math.pi)
        s = math.sqrt(1 - z * z)
        d = (s * math.cos(phi), s * math.sin(phi), z)
        # A unit vector across the needle.
        a = (1.0, 0.0, 0.0) if abs(d[0]) < 0.9 else (0.0, 1.0, 0.0)
        w = (d[1] * a[2] - d[2] * a[1], d[2] * a[0] - d[0] * a[2], d[0] * a[1] - d[1] * a[0])
        wl = math.sqrt(sum(x * x for x in w))
        w = [x / wl * 0.001 for x in w]
        q0 = [p[k] - w[k] for k in range(3)]
        q1 = [p[k] + w[k] for k in range(3)]
        length = 0.01 * 50 ** rng.random()
        q2 = [p[k] + length * d[k] for k in range(3)]
        for q in (q0, q1, q2):
            f.write("v %.6f %.6f %.6f\n" % tuple(q))
        f.write("f %d %d %d\n" % (3 * i + 1, 3 * i + 2, 3 * i + 3))
