"""Reference densities from splashsurf's own implementation (pysplashsurf 0.14.1.0, the
Python binding of splashsurf_lib), for the fluid crate's agreement test.

Run from the repository root:
    python3 -m venv /tmp/pss && /tmp/pss/bin/pip install pysplashsurf==0.14.1.0
    /tmp/pss/bin/python assets/fluid/splashsurf_reference.py > assets/fluid/splashsurf_reference.txt

`smoothing_length` and `cube_size` are passed in multiples of the particle radius, as this
version takes them (its docstring says absolute units; absolute values gave densities of
2e7, the self-contribution of a kernel of support 4r·r).

For each frame (r = 0.025, compact support 4r, rest density 1000): splashsurf's SPH
particle densities for every 97th particle, and the SPH interpolation of the constant 1
(the "colour field" sum_j m/rho_j W, splashsurf's level-set function) at 300 points of the
lattice 0.0125 * Z^3 near particles. Lines: `frame rho i value` and `frame field gx gy gz value`.
"""
import gzip, struct
import numpy as np
import pysplashsurf as pss

R = 0.025
REST = 1000.0

def vtk(path):
    d = open(path, "rb").read()
    i = d.index(b"POINTS")
    line_end = d.index(b"\n", i)
    n = int(d[i:line_end].split()[1])
    return np.frombuffer(d[line_end + 1:line_end + 1 + 12 * n], dtype=">f4").reshape(n, 3).astype(np.float64)

def bgeo(path):
    d = gzip.open(path).read()
    n = struct.unpack(">i", d[9:13])[0]
    return np.frombuffer(d[41:41 + 16 * n], dtype=">f4").reshape(n, 4)[:, :3].astype(np.float64)

frames = [
    ("bunny", vtk("assets/fluid/bunny_frame_14_7705_particles.vtk")),
    ("dam_break", bgeo("assets/fluid/dam_break_frame_23_24389_particles.bgeo")),
    ("cube", vtk("assets/fluid/cube_2366_particles.vtk")),
]
for name, x in frames:
    rec = pss.reconstruct_surface(x, particle_radius=R, rest_density=REST, smoothing_length=2.0,
                                  cube_size=0.5, iso_surface_threshold=0.6, multi_threading=False)
    rho = np.asarray(rec.particle_densities)
    for i in range(0, len(x), 97):
        print(f"{name} rho {i} {rho[i]:.9e}")
    mass = (2.0 * R) ** 3 * REST
    interp = pss.SphInterpolator(x, rho, mass, 4.0 * R)
    rng = np.random.default_rng(11)
    pick = x[rng.integers(0, len(x), 300)] + rng.uniform(-3 * R, 3 * R, (300, 3))
    g = np.round(pick / (0.5 * R)).astype(np.int64)
    pts = g * (0.5 * R)
    vals = np.asarray(interp.interpolate_quantity(np.ones(len(x)), pts))
    for gi, v in zip(g, vals):
        print(f"{name} field {gi[0]} {gi[1]} {gi[2]} {float(v):.9e}")
