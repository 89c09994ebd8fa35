"""raycast against splashsurf on seeded SPH frames of millions of particles, side by side.

For each frame (made by the repository's seeded generator when missing:
`cargo run --release -p raycast-fluid --example tank_frame -- N FILE`, r = 0.01), both tools
get the same particles, the same cubic-spline kernel of compact support 4r, a cell (raycast)
and a marching-cubes cube (splashsurf) of 1.0r, and iso 0.6:

- raycast: the whole process `raycast render SCENE -o IMAGE --quiet` (read the PLY, SPH
  volumes, the density grid, a 512² `cast` image, its write), timed from outside;
- splashsurf: pysplashsurf's `reconstruct_surface` (neighbourhood search, SPH densities,
  density mapping, marching cubes: the mesh, without post-processing), multi-threaded, timed
  inside the Python process after the particles are loaded, as its best case.

Each run is its own process under `/usr/bin/time -v`, for its maximum resident set size
(splashsurf's includes its Python interpreter and numpy, as a user of the binding pays).
Runs alternate between the two tools; the table gives medians.

    pip install pysplashsurf==0.14.1.0
    cargo build --release -p raycast-cli -p raycast-fluid --examples
    python3 benches/splashsurf/compare.py [--frames 2000000,10000000] [--runs 3] [--dir /tmp/raycast-fluid-frames]

pysplashsurf 0.14.1.0 takes `smoothing_length` and `cube_size` in multiples of the particle
radius (its docstring says absolute units; absolute values give densities of the kernel's
self-contribution alone): support 4r is `smoothing_length = 2.0`, a cube of 1.0r is
`cube_size = 1.0`.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
R = 0.01

SPLASHSURF = r"""
import re, sys, time
import numpy as np
import pysplashsurf as pss
path, r, cube = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
head = open(path, "rb").read(4096)
end = head.index(b"end_header\n") + len(b"end_header\n")
n = int(re.search(rb"element vertex (\d+)", head[:end]).group(1))
x = np.fromfile(path, dtype="<f4", count=3 * n, offset=end).reshape(n, 3)
t = time.perf_counter()
rec = pss.reconstruct_surface(x, particle_radius=r, rest_density=1000.0, smoothing_length=2.0,
                              cube_size=cube, iso_surface_threshold=0.6, multi_threading=True)
dt = time.perf_counter() - t
mesh = rec.mesh
print(f"seconds {dt:.6f} triangles {len(mesh.triangles)}")
"""


def scene(ply, n):
    # The generator's tank: nx = round(cbrt(1.9 n)) lattice steps of 2r wide, half as deep.
    nx = round((1.9 * n) ** (1.0 / 3.0))
    w = nx * 2 * R
    c = w / 2
    return f"""[camera]
kind = "perspective"
eye = [{c + 1.26 * w:.4f}, {0.34 * w + 2.3:.4f}, {c + 1.62 * w:.4f}]
look_at = [{c:.4f}, {0.19 * w:.4f}, {c:.4f}]
up = [0.0, 1.0, 0.0]
fov_y = 45.0
[film]
width = 512
height = 512
spp = 1
[render]
integrator = "cast"
[[object]]
shape = "fluid"
particles = "{os.path.basename(ply)}"
radius = {R}
cell_size = 1.0
kernel_radius = 4.0
iso = 0.6
"""


def timed(cmd):
    """Runs `cmd` under /usr/bin/time -v: (wall seconds, max RSS in MB, stdout)."""
    p = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{cmd[0]} failed ({p.returncode}):\n{p.stderr}")
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", p.stderr).group(1)
    secs = 0.0
    for part in wall.split(":"):
        secs = 60 * secs + float(part)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    return secs, rss / 1000.0, p.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", default="2000000,10000000")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--dir", default="/tmp/raycast-fluid-frames")
    ap.add_argument("--raycast", default=os.path.join(ROOT, "target/release/raycast"))
    ap.add_argument("--generator", default=os.path.join(ROOT, "target/release/examples/tank_frame"))
    a = ap.parse_args()
    os.makedirs(a.dir, exist_ok=True)
    rows = []
    for n in [int(s) for s in a.frames.split(",")]:
        ply = os.path.join(a.dir, f"tank_{n}.ply")
        if not os.path.exists(ply):
            subprocess.run([a.generator, str(n), ply], check=True)
        toml = os.path.join(a.dir, f"tank_{n}.toml")
        with open(toml, "w") as f:
            f.write(scene(ply, n))
        png = os.path.join(a.dir, f"tank_{n}.png")
        ours, theirs = [], []
        for _ in range(a.runs):
            wall, rss, _ = timed([a.raycast, "render", toml, "-o", png, "--quiet"])
            ours.append((wall, rss))
            _, rss_s, out = timed([sys.executable, "-c", SPLASHSURF, ply, str(R), "1.0"])
            m = re.search(r"seconds (\S+) triangles (\d+)", out)
            theirs.append((float(m.group(1)), rss_s, int(m.group(2))))
            print(f"{n}: raycast {wall:.2f} s {rss:.0f} MB | splashsurf {float(m.group(1)):.2f} s "
                  f"{rss_s:.0f} MB ({m.group(2)} triangles)", file=sys.stderr)
        med = lambda xs: statistics.median(xs)
        rows.append((n, med([w for w, _ in ours]), med([r for _, r in ours]),
                     med([t for t, _, _ in theirs]), med([r for _, r, _ in theirs])))
    print("| particles | raycast render, whole process | splashsurf mesh, after load | "
          "time ratio | raycast max RSS | splashsurf max RSS | RSS ratio |")
    print("|---|---|---|---|---|---|---|")
    for n, w, r, ws, rs in rows:
        print(f"| {n:,} | {w:.2f} s | {ws:.2f} s | {ws / w:.2f}× faster | {r:.0f} MB | "
              f"{rs:.0f} MB | {r / rs:.2f} |")


if __name__ == "__main__":
    main()
