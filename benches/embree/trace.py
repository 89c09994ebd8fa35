#!/usr/bin/env python3
"""Trace a raycast ray file with Embree 4 (through embreex), single-threaded.

Usage: python3 benches/embree/trace.py MESH.obj RAYS.bin [--query closest|any] [--robust]
                                        [--subdivide N] [--repeats R] [--build-repeats B]

The ray file is raw little-endian f32, 8 per ray: ox oy oz tmin dx dy dz tmax (tmax may be
inf), as written by `raycast bench rays`. `--subdivide N` applies the same midpoint split as
`raycast_mesh::subdivide` (same f32 arithmetic, so the same vertices). Prints build ms (the
scene commit, at Embree's default quality, on all cores; the fastest of --build-repeats), Mrays/s (median of repeats), hit count and mean t.
embreex's `run` loops over rtcIntersect1/rtcOccluded1 in one thread: single-ray throughput.
Closest hit runs as query="DISTANCE": rtcIntersect1 computes the full hit record either way,
but "INTERSECT" with output=1 makes the binding copy seven arrays per ray (tfar, u, v, Ng,
primID, geomID), which is binding overhead, not Embree's work; "DISTANCE" copies only tfar.
Any hit runs as "OCCLUDED" (rtcOccluded1). `--robust` sets RTC_SCENE_FLAG_ROBUST (Embree's
watertight-leaning mode); the default is Embree's default scene flags.
Embree ignores tmin here (it is 0 in every raycast ray set).
"""
import argparse
import time

import numpy as np
from embreex import rtcore_scene as rtcs
from embreex.mesh_construction import TriangleMesh


def load_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                verts.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                idx = []
                for p in parts[1:]:
                    i = int(p.split("/")[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                for k in range(1, len(idx) - 1):
                    faces.append([idx[0], idx[k], idx[k + 1]])
    return np.array(verts, dtype=np.float32), np.array(faces, dtype=np.int64)


def subdivide(v, f, levels):
    for _ in range(levels):
        v = list(v)
        mid = {}
        out = []

        def m(p, q):
            key = (min(p, q), max(p, q))
            if key not in mid:
                v.append((v[p] + v[q]) * np.float32(0.5))
                mid[key] = len(v) - 1
            return mid[key]

        for a, b, c in f:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            out += [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
        v, f = np.array(v, dtype=np.float32), np.array(out, dtype=np.int64)
    return v, f


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mesh")
    ap.add_argument("rays")
    ap.add_argument("--query", choices=["closest", "any"], default="closest")
    ap.add_argument("--subdivide", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--build-repeats", type=int, default=1)
    ap.add_argument("--robust", action="store_true", help="RTC_SCENE_FLAG_ROBUST")
    a = ap.parse_args()

    v, f = load_obj(a.mesh)
    v, f = subdivide(v, f, a.subdivide)
    rays = np.fromfile(a.rays, dtype="<f4").reshape(-1, 8)
    org = np.ascontiguousarray(rays[:, 0:3])
    dirs = np.ascontiguousarray(rays[:, 4:7])
    tmax = np.ascontiguousarray(rays[:, 7])
    tmax = np.where(np.isinf(tmax), np.float32(3.0e38), tmax).astype(np.float32)

    # Each build is a fresh scene committed by its first run; the fastest build is reported.
    build_ms = float("inf")
    for _ in range(a.build_repeats):
        scene = rtcs.EmbreeScene(robust=a.robust)
        TriangleMesh(scene, v, f.astype(np.int32))
        t0 = time.perf_counter()
        scene.run(org[:1], dirs[:1])  # the first run commits (builds) the scene
        build_ms = min(build_ms, (time.perf_counter() - t0) * 1e3)

    query = "DISTANCE" if a.query == "closest" else "OCCLUDED"
    rates = []
    res = None
    for _ in range(a.repeats + 1):
        t0 = time.perf_counter()
        res = scene.run(org, dirs, dists=tmax.copy(), query=query)
        rates.append(len(rays) / (time.perf_counter() - t0) / 1e6)
    rates = sorted(rates[1:])
    if a.query == "closest":
        # DISTANCE returns each ray's tfar: shortened below the ray's tmax exactly on a hit.
        hit = np.asarray(res) < tmax
        n_hit = int(hit.sum())
        mean_t = float(np.asarray(res)[hit].astype(np.float64).mean()) if n_hit else float("nan")
    else:
        n_hit = int((np.asarray(res) != -1).sum()) if res is not None else 0
        mean_t = float("nan")
    print(f"mesh        {a.mesh} ({len(f)} triangles)")
    flags = "robust" if a.robust else "default flags"
    print(f"build       {build_ms:.1f} ms (Embree default quality, {flags})")
    print(f"rays        {len(rays)} ({a.query}, 1 thread, {a.repeats} repeats)")
    print(f"Mrays/s     {rates[len(rates) // 2]:.3f} (median; min {rates[0]:.3f}, max {rates[-1]:.3f})")
    print(f"hits        {n_hit}")
    print(f"mean t      {mean_t:.6f}")


if __name__ == "__main__":
    main()
