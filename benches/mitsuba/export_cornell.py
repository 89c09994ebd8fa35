"""Exports Mitsuba 3's built-in `mi.cornell_box()` to the OBJ files under scenes/cornell/,
one file per shape, in world space, with the winding that keeps each face's normal as
Mitsuba orients it (rectangles: +z of their local frame; cubes: outward).

    python3 benches/mitsuba/export_cornell.py   # needs `pip install mitsuba`

The transforms and the cube meshes come from Mitsuba itself (the scalar_rgb variant), so
the geometry of scenes/cornell.toml is Mitsuba's to float precision.
"""
import os
import mitsuba as mi

mi.set_variant("scalar_rgb")
OUT = os.path.join(os.path.dirname(__file__), "..", "..", "scenes", "cornell")
os.makedirs(OUT, exist_ok=True)

box = mi.cornell_box()
RECT = [(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0)]


def write(name, verts, faces):
    path = os.path.join(OUT, name + ".obj")
    with open(path, "w") as f:
        f.write(f"# {name} of Mitsuba 3's mi.cornell_box(), exported by benches/mitsuba/export_cornell.py\n")
        for v in verts:
            f.write("v %.9g %.9g %.9g\n" % tuple(v))
        for a, b, c in faces:
            f.write(f"f {a + 1} {b + 1} {c + 1}\n")


for name, d in box.items():
    if not isinstance(d, dict) or d.get("type") not in ("rectangle", "cube"):
        continue
    t = d["to_world"]
    if d["type"] == "rectangle":
        verts = [t @ mi.ScalarPoint3f(*p) for p in RECT]
        write(name, [(v.x, v.y, v.z) for v in verts], [(0, 1, 2), (0, 2, 3)])
    else:
        shape = mi.load_dict({"type": "cube", "to_world": t})
        params = mi.traverse(shape)
        pos = list(params["vertex_positions"])
        idx = list(params["faces"])
        verts = [pos[i:i + 3] for i in range(0, len(pos), 3)]
        faces = [idx[i:i + 3] for i in range(0, len(idx), 3)]
        write(name, verts, faces)
    print("wrote", name)
