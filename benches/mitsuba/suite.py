"""Path tracing against Mitsuba 3 on a suite of scenes, each built from the same primitives
for both renderers: the raycast scene file beside a Mitsuba 3 dictionary here.

    pip install mitsuba
    python3 benches/mitsuba/suite.py --sky            # writes benches/mitsuba/suite/sky.exr
    python3 benches/mitsuba/suite.py --check          # the images agree (exit 1 if not)
    python3 benches/mitsuba/suite.py [--spp 64] [--runs 3] [--scenes spheres,bunny_sky]
    python3 benches/mitsuba/suite.py --xml            # Mitsuba XML files read by both
    python3 benches/mitsuba/suite.py --xml --time     # the same, with both renderers' speed
    python3 benches/mitsuba/suite.py --reference      # writes assets/reference/direct-mitsuba-64x48.exr

`--check` renders every scene with both at a converged sample count (small images, a box
filter in both) and compares the mean per channel (within 2 %) and every block's mean
(within 3 %), so speed is never bought with another estimator. The timing mode alternates
the two renderers, scene by scene, and prints one table: raycast's time is the whole
`raycast render` process (start, scene load, render, image write); Mitsuba's is
`mi.render` after one warm-up render (its JIT excluded), as benches/mitsuba/compare.py
measures the Cornell box.

`--xml` hands the very same Mitsuba 3 XML file to `mi.load_file` and to `raycast render`
(`XML_SCENES`: scenes/mitsuba/spheres.xml and benches/mitsuba/xml/*.xml; size, filter and
camera as the file says, the sample counts of `--spp-raycast` and `--spp-mitsuba`), and
pbrt-v4 files to raycast beside their XML twins to Mitsuba (`PBRT_TWINS`), and checks the mean
per channel and every `--block`² block's mean per channel within 2 % (blocks darker than
1 % of the image's mean in absolute terms). `--xml --time` adds the speed of both on each
(one table, the comparisons of BENCHMARKS.md).

Scenes (what each stresses):
- `cornell`: scenes/cornell.toml, Mitsuba's `mi.cornell_box()` (quads for the rectangles);
- `cornell_meshes`: the same box with every part a triangle mesh;
- `spheres`: analytic glass, mirror and matte spheres under a quad light and a sky,
  max_depth 16 (short paths: the work per bounce);
- `bunny_sky`: the 75k bunny on a floor under an importance-sampled environment map;
- `rough_materials`: scenes/rough_materials.toml, a row of GGX gold (α 0.05, 0.3), rough
  glass, plastic and rough plastic spheres under a quad light and a sky (`--check` also
  compares a few of raycast's named metals with the installed Mitsuba's); `rough_beckmann`
  the same with Beckmann microfacets;
- `fluid`: splashsurf's dam break frame ray cast from its density grid, against Mitsuba
  rendering the mesh splashsurf reconstructs of the same level set (`pip install
  pysplashsurf==0.14.1.0`).
"""
import argparse
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SUITE = os.path.join(ROOT, "benches", "mitsuba", "suite")


def rgb(v):
    return {"type": "rgb", "value": list(v) if isinstance(v, (list, tuple)) else [v] * 3}


def diffuse(v):
    return {"type": "diffuse", "reflectance": rgb(v)}


BLACK = diffuse(0.0)


def mitsuba_cornell(mi):
    s = mi.cornell_box()
    # raycast's emissive material reflects nothing.
    s["light"]["bsdf"] = BLACK
    return s


def sensor(mi, eye, target, fov, size, spp, max_depth=8):
    T = mi.ScalarTransform4f
    return {
        "type": "perspective",
        "fov": fov,
        "fov_axis": "y",  # raycast's fov_y
        "to_world": T().look_at(origin=eye, target=target, up=[0, 1, 0]),
        "film": {"type": "hdrfilm", "width": size, "height": size, "rfilter": {"type": "box"}},
        "sampler": {"type": "independent", "sample_count": spp},
    }


def floor(mi, half, reflectance):
    """Mitsuba's rectangle ([-1, 1]² in z = 0, normal +z) turned to face +y, scaled."""
    T = mi.ScalarTransform4f
    return {
        "type": "rectangle",
        "to_world": T().rotate([1, 0, 0], -90).scale([half, half, 1]),
        "bsdf": diffuse(reflectance),
    }


def mitsuba_spheres(mi, size, spp):
    T = mi.ScalarTransform4f

    def sphere(c, r, bsdf):
        return {"type": "sphere", "center": c, "radius": r, "bsdf": bsdf}

    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 16, "rr_depth": 5},
        "sensor": sensor(mi, [0, 2, 8], [0, 0.7, 0], 35.0, size, spp),
        "sky": {"type": "constant", "radiance": rgb([0.4, 0.45, 0.5])},
        "glass": sphere([-1.3, 0.7, 0], 0.7,
                        {"type": "dielectric", "int_ior": 1.5, "ext_ior": 1.0}),
        "mirror": sphere([0.4, 0.6, -0.9], 0.6,
                         {"type": "conductor", "material": "none",
                          "specular_reflectance": rgb(0.9)}),
        "red": sphere([1.5, 0.4, 0.6], 0.4, diffuse([0.7, 0.15, 0.1])),
        "blue": sphere([-0.1, 0.3, 1.3], 0.3, diffuse([0.1, 0.2, 0.7])),
        "floor": floor(mi, 10, 0.6),
        # Facing down: +z turned by +90° about x is −y.
        "light": {
            "type": "rectangle",
            "to_world": T().translate([0, 5, 0]).rotate([1, 0, 0], 90),
            "bsdf": BLACK,
            "emitter": {"type": "area", "radiance": rgb(10.0)},
        },
    }


def mitsuba_bunny_sky(mi, size, spp):
    T = mi.ScalarTransform4f
    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 8, "rr_depth": 5},
        "sensor": sensor(mi, [0, 1.6, 4.5], [0, 0.8, 0], 35.0, size, spp),
        # Mitsuba's map puts u = 0 along −z; raycast's puts the image centre there.
        "sky": {"type": "envmap", "filename": os.path.join(SUITE, "sky.exr"),
                "to_world": T().rotate([0, 1, 0], 180)},
        "bunny": {
            "type": "obj",
            "filename": os.path.join(ROOT, "assets", "bunny75k.obj"),
            "face_normals": True,  # the file has no normals: raycast shades it flat
            "to_world": T().translate([0, 0.987, 0]).scale(2.0),
            "bsdf": diffuse([0.75, 0.6, 0.45]),
        },
        "floor": floor(mi, 5, 0.5),
    }


def fluid_mesh(path):
    """splashsurf's surface of the dam break frame, as raycast's fluid.toml describes it:
    r = 0.025, compact support 4r, marching cubes at 0.5r, iso 0.6 (pysplashsurf 0.14.1.0
    takes the smoothing length and cube size in multiples of r), written as a binary PLY."""
    import gzip
    import struct

    import numpy as np
    import pysplashsurf as pss

    d = gzip.open(os.path.join(ROOT, "assets", "fluid",
                               "dam_break_frame_23_24389_particles.bgeo")).read()
    n = struct.unpack(">i", d[9:13])[0]
    x = np.frombuffer(d[41:41 + 16 * n], dtype=">f4").reshape(n, 4)[:, :3].astype(np.float64)
    rec = pss.reconstruct_surface(x, particle_radius=0.025, rest_density=1000.0,
                                  smoothing_length=2.0, cube_size=0.5,
                                  iso_surface_threshold=0.6, multi_threading=True)
    v = np.asarray(rec.mesh.vertices, dtype="<f4")
    f = np.asarray(rec.mesh.triangles, dtype="<i4")
    with open(path, "wb") as out:
        out.write((f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\n"
                   "property float x\nproperty float y\nproperty float z\n"
                   f"element face {len(f)}\nproperty list uchar int vertex_indices\n"
                   "end_header\n").encode())
        out.write(v.tobytes())
        rows = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", 3)])
        rows["n"], rows["i"] = 3, f
        out.write(rows.tobytes())
    return path


def mitsuba_fluid(mi, size, spp):
    T = mi.ScalarTransform4f
    mesh = os.path.join(ROOT, "target", "mitsuba", "dam_break.ply")
    if not os.path.exists(mesh):
        os.makedirs(os.path.dirname(mesh), exist_ok=True)
        fluid_mesh(mesh)
    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 8, "rr_depth": 5},
        "sensor": sensor(mi, [3.6, 3.4, 6.4], [0, 0.7, 0], 40.0, size, spp),
        "sky": {"type": "constant", "radiance": rgb([0.5, 0.55, 0.6])},
        # Smooth vertex normals (Mitsuba's default for a mesh without them), against
        # raycast's normals from the density field's gradient; two-sided, as raycast's
        # Lambert is, whichever way splashsurf winds the triangles.
        "water": {"type": "ply", "filename": mesh,
                  "bsdf": {"type": "twosided", "bsdf": diffuse([0.2, 0.42, 0.75])}},
        "floor": floor(mi, 10, [0.55, 0.52, 0.48]),
        "light": {
            "type": "rectangle",
            "to_world": T().translate([2, 6, 2]).rotate([1, 0, 0], 90),
            "bsdf": BLACK,
            "emitter": {"type": "area", "radiance": rgb(8.0)},
        },
    }


def mitsuba_rough_materials(mi, size, spp):
    """scenes/rough_materials.toml: Mitsuba 3's `roughconductor` (gold), `roughdielectric`,
    `plastic` and `roughplastic`, GGX throughout (Mitsuba's default is Beckmann)."""
    T = mi.ScalarTransform4f

    def sphere(x, bsdf):
        return {"type": "sphere", "center": [x, 0.55, 0], "radius": 0.55, "bsdf": bsdf}

    def gold(alpha):
        return {"type": "roughconductor", "material": "Au", "alpha": alpha,
                "distribution": "ggx"}

    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 12, "rr_depth": 5},
        "sensor": sensor(mi, [0, 2.2, 7], [0, 0.5, 0], 45.0, size, spp),
        "sky": {"type": "constant", "radiance": rgb([0.4, 0.45, 0.5])},
        "polished": sphere(-2.4, gold(0.05)),
        "brushed": sphere(-1.2, gold(0.3)),
        "frosted": sphere(0.0, {"type": "roughdielectric", "int_ior": 1.5, "ext_ior": 1.0,
                                "alpha": 0.2, "distribution": "ggx"}),
        "plastic": sphere(1.2, {"type": "plastic", "int_ior": 1.49, "ext_ior": 1.0,
                                "diffuse_reflectance": rgb([0.6, 0.15, 0.1])}),
        "rough_plastic": sphere(2.4, {"type": "roughplastic", "int_ior": 1.49, "ext_ior": 1.0,
                                      "alpha": 0.2, "distribution": "ggx",
                                      "diffuse_reflectance": rgb([0.1, 0.3, 0.6])}),
        "floor": floor(mi, 10, 0.5),
        "light": {
            "type": "rectangle",
            "to_world": T().translate([0, 5, 0]).rotate([1, 0, 0], 90),
            "bsdf": BLACK,
            "emitter": {"type": "area", "radiance": rgb(10.0)},
        },
    }


def mitsuba_rough_beckmann(mi, size, spp):
    """`rough_materials` with Beckmann microfacets (suite/rough_beckmann.toml)."""
    s = mitsuba_rough_materials(mi, size, spp)
    for k in ("polished", "brushed", "frosted", "rough_plastic"):
        s[k]["bsdf"]["distribution"] = "beckmann"
    return s


def check_metals(mi, names=("Au", "Ag", "Cu", "Al", "Cr", "CuO", "TiN", "W")):
    """The named metals of crates/raycast-render/src/material/conductor.rs (`METALS`) against
    the installed Mitsuba's RGB conversion of its spectra (what the table says it holds)."""
    import re

    import numpy as np

    src = open(os.path.join(ROOT, "crates", "raycast-render", "src", "material",
                            "conductor.rs")).read()
    table = {m[0]: ([float(x) for x in m[1].split(",")], [float(x) for x in m[2].split(",")])
             for m in re.findall(r'\(\s*"([^"]+)",\s*\[([^\]]+)\],\s*\[([^\]]+)\],?\s*\)', src)}
    ok = True
    for name in names:
        p = mi.traverse(mi.load_dict({"type": "conductor", "material": name}))
        theirs = tuple([float(x) for x in np.array(p[key], dtype=np.float64).ravel()]
                       for key in ("eta.value", "k.value"))
        worst = max(abs(a - b) / max(abs(b), 1e-6)
                    for o, t in zip(table[name], theirs) for a, b in zip(o, t))
        ok &= worst < 1e-5
        print(f"metal {name}: raycast η {table[name][0]}, k {table[name][1]}; "
              f"worst relative difference from Mitsuba {worst:.1e}")
    return ok


# name: (raycast scene, Mitsuba scene builder (mi, size, spp) -> dict)
SCENES = {
    "cornell": (os.path.join(ROOT, "scenes", "cornell.toml"), None),
    "cornell_meshes": (os.path.join(ROOT, "benches", "mitsuba", "cornell-meshes.toml"), None),
    "spheres": (os.path.join(SUITE, "spheres.toml"), mitsuba_spheres),
    "bunny_sky": (os.path.join(SUITE, "bunny_sky.toml"), mitsuba_bunny_sky),
    "fluid": (os.path.join(SUITE, "fluid.toml"), mitsuba_fluid),
    "rough_materials": (os.path.join(ROOT, "scenes", "rough_materials.toml"),
                        mitsuba_rough_materials),
    "rough_beckmann": (os.path.join(SUITE, "rough_beckmann.toml"), mitsuba_rough_beckmann),
}


def mitsuba_scene(mi, name, size, spp):
    build = SCENES[name][1]
    if build is not None:
        return build(mi, size, spp)
    s = mitsuba_cornell(mi)
    film = s["sensor"]["film"]
    film["width"] = film["height"] = size
    film["rfilter"] = {"type": "box"}
    s["sensor"]["sampler"] = {"type": "independent", "sample_count": spp}
    return s


def write_sky(path, width=256, height=128):
    """A sky: blue overhead, pale at the horizon, a brown ground below it, and a small sun
    up and to the right of −z (so the map's orientation shows in the shadows)."""
    import numpy as np
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    v = (np.arange(height) + 0.5) / height
    u = (np.arange(width) + 0.5) / width
    theta = v * np.pi
    phi = (u - 0.5) * 2 * np.pi
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    d = np.stack([st * np.sin(phi)[None, :], ct * np.ones_like(phi)[None, :],
                  -st * np.cos(phi)[None, :]], axis=-1)
    up = np.clip(d[..., 1], 0, 1)[..., None]
    sky = (1 - up) * np.array([0.9, 0.9, 0.85]) + up * np.array([0.25, 0.45, 0.9])
    ground = np.array([0.3, 0.25, 0.2])
    img = np.where(d[..., 1:2] >= 0, sky, ground)
    sun = np.array([0.5, 0.6, -0.62])
    sun /= np.linalg.norm(sun)
    img = img + (d @ sun > np.cos(np.radians(4)))[..., None] * np.array([400.0, 380.0, 340.0])
    mi.Bitmap(img.astype(np.float32)).write(path)
    return path


def smooth_sky(d):
    """Radiance of a sky without sharp edges (so two maps of it in different layouts agree
    to well under a texel): blue overhead fading to a pale horizon, a darker ground, and a
    broad sun up and to the left of −z (the map's orientation shows in the shading)."""
    import numpy as np
    up = d[..., 1:2]
    sky = np.array([0.9, 0.85, 0.8]) + np.clip(up, 0, 1) * np.array([-0.6, -0.35, 0.1])
    ground = np.array([0.35, 0.3, 0.25]) * (1 + 0.5 * np.clip(up, -1, 0))
    t = np.clip((up + 0.05) / 0.1, 0, 1)  # a soft horizon
    img = t * sky + (1 - t) * ground
    sun = np.array([-0.5, 0.6, -0.6])
    sun /= np.linalg.norm(sun)
    return img + 6.0 * np.exp((d @ sun - 1) / 0.03)[..., None] * np.array([1.0, 0.9, 0.7])


def equal_area_square_to_sphere(u, v):
    """pbrt-v4's `EqualAreaSquareToSphere` (Clarberg 2008) on arrays of `u`, `v` in [0, 1]:
    the square's centre is +z, its corners −z."""
    import numpy as np
    uu, vv = 2 * u - 1, 2 * v - 1
    au, av = np.abs(uu), np.abs(vv)
    signed = 1 - (au + av)
    r = 1 - np.abs(signed)
    phi = np.where(r == 0, 1.0, (av - au) / np.where(r == 0, 1, r) + 1) * np.pi / 4
    z = np.copysign(1 - r * r, signed)
    rho = r * np.sqrt(np.maximum(2 - r * r, 0))
    return np.stack([np.copysign(np.cos(phi), uu) * rho, np.copysign(np.sin(phi), vv) * rho, z],
                    axis=-1)


def write_pbrt_skies(folder, n=256):
    """`smooth_sky` twice, for benches/mitsuba/pbrt/sky.pbrt and its twin sky.xml:
    `sky-equal-area.exr` (n × n, pbrt-v4's image infinite light layout, texel (x, y) at
    uv ((x + ½)/n, (y + ½)/n), row 0 at the top, in the light's frame, which the .pbrt file's
    `Rotate -90 1 0 0` turns so that its +z is the world's +y) and `sky-lat-long.exr`
    (2n × n, Mitsuba's `envmap`: u = atan2(x, −z)/2π, v = acos(y)/π, in the world)."""
    import numpy as np
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    c = (np.arange(n) + 0.5) / n
    d_light = equal_area_square_to_sphere(c[None, :], c[:, None])
    # Rotate -90 about x: (x, y, z) of the light's frame is (x, z, −y) in the world.
    d = np.stack([d_light[..., 0], d_light[..., 2], -d_light[..., 1]], axis=-1)
    mi.Bitmap(smooth_sky(d).astype(np.float32)).write(os.path.join(folder, "sky-equal-area.exr"))
    u, v = (np.arange(2 * n) + 0.5) / (2 * n), c
    theta, phi = v[:, None] * np.pi, u[None, :] * 2 * np.pi
    d = np.stack([np.sin(theta) * np.sin(phi), np.cos(theta) * np.ones_like(phi),
                  -np.sin(theta) * np.cos(phi)], axis=-1)
    mi.Bitmap(smooth_sky(d).astype(np.float32)).write(os.path.join(folder, "sky-lat-long.exr"))


def block_means(img, block):
    import numpy as np
    h, w, _ = img.shape
    return img.reshape(h // block, block, w // block, block, 3).mean(axis=(1, 3))


def agree(ours, theirs, block):
    """The channel means' ratios (raycast / Mitsuba), the worst relative difference of a
    `block`² block's mean, and whether they agree: each mean within 2 %, every block
    within 3 %."""
    import numpy as np
    means = ours.mean(axis=(0, 1)) / theirs.mean(axis=(0, 1))
    b_ours, b_theirs = block_means(ours, block), block_means(theirs, block)
    rel = np.abs(b_ours / np.maximum(b_theirs, 1e-12) - 1)
    worst = float(rel.max())
    return means, worst, bool(np.all(np.abs(means - 1) <= 0.02) and worst <= 0.03)


def check(a):
    import numpy as np
    import mitsuba as mi

    mi.set_variant(a.variant)
    ok = check_metals(mi) if "rough_materials" in a.scenes else True
    print(f"| scene | channel means, raycast / Mitsuba | worst {a.block}² block | within 2 % / 3 % |")
    print("|---|---|---|---|")
    for name in a.scenes:
        out = os.path.join(a.out, f"check_{name}")
        subprocess.run([a.raycast, "render", SCENES[name][0], "--width", str(a.size),
                        "--height", str(a.size), "--spp", str(a.spp_raycast), "--filter", "box",
                        "-o", out + "_raycast.exr", "--quiet"], check=True)
        ours = np.array(mi.Bitmap(out + "_raycast.exr"), dtype=np.float64)[..., :3]
        scene = mi.load_dict(mitsuba_scene(mi, name, a.size, a.spp_mitsuba))
        theirs = np.array(mi.render(scene, spp=a.spp_mitsuba, seed=1), dtype=np.float64)
        mi.Bitmap(theirs.astype(np.float32)).write(out + "_mitsuba.exr")
        means, worst, good = agree(ours, theirs, a.block)
        ok &= good
        print(f"| {name} | {' '.join(f'{m:.4f}' for m in means)} | {100 * worst:.2f} % | "
              f"{'yes' if good else 'NO'} |")
    return ok


# Mitsuba 3 XML files rendered by both from the same file (what each holds).
XML_SCENES = {
    # Dielectric and diffuse spheres, a rectangle area light, a constant sky, `$name`
    # defaults, `<ref>`s; the TOML twin beside it renders the same pixels in raycast.
    "xml_spheres": os.path.join(ROOT, "scenes", "mitsuba", "spheres.xml"),
    # A PLY mesh with its vertex normals, an envmap turned by to_world, a horizontal fov.
    "xml_bunny_env": os.path.join(ROOT, "benches", "mitsuba", "xml", "bunny_env.xml"),
    # Cube, open cylinder (p0, p1), disk and sphere by to_world; point and directional
    # lights; a diagonal fov on a wide film.
    "xml_shapes_lights": os.path.join(ROOT, "benches", "mitsuba", "xml", "shapes_lights.xml"),
    # Mitsuba's `direct` integrator against raycast's path tracer at max_depth 2; the
    # default sampler (independent, 4) and a floor with the default BSDF (diffuse 0.5).
    "xml_direct": os.path.join(ROOT, "benches", "mitsuba", "xml", "direct.xml"),
    # An orthographic camera scaled by its to_world; water glass (a named IOR), a cube, a
    # point light and a sky.
    "xml_ortho": os.path.join(ROOT, "benches", "mitsuba", "xml", "ortho.xml"),
    # A spot light's linear fade over a wide band.
    "xml_spot": os.path.join(ROOT, "benches", "mitsuba", "xml", "spot.xml"),
    # Metals: roughconductor GGX (named Au) and Beckmann (Cu), eta/k given, a smooth
    # conductor with specular_reflectance, material none.
    "xml_conductors": os.path.join(ROOT, "benches", "mitsuba", "xml", "conductors.xml"),
    # roughdielectric, plastic, roughplastic (also nonlinear), a twosided roughplastic
    # panel and a one-sided diffuse one seen from behind.
    "xml_plastics": os.path.join(ROOT, "benches", "mitsuba", "xml", "plastics.xml"),
}


# pbrt-v4 scenes beside their Mitsuba 3 XML twins (benches/mitsuba/pbrt_twin.py): raycast
# reads the .pbrt file, Mitsuba the XML, both at this size (the twin's `$width`, `$height`).
PBRT_TWINS = {
    "pbrt_spheres": (os.path.join(ROOT, "scenes", "pbrt", "spheres.pbrt"),
                     os.path.join(ROOT, "benches", "mitsuba", "pbrt", "spheres.xml"), (128, 96)),
    # pbrt-v4's image infinite light (an equal-area square map) and a two-sided area light,
    # against Mitsuba's envmap of the same sky in its lat-long layout and two one-sided
    # rectangles back to back (`write_pbrt_skies` writes both maps).
    "pbrt_sky": (os.path.join(ROOT, "benches", "mitsuba", "pbrt", "sky.pbrt"),
                 os.path.join(ROOT, "benches", "mitsuba", "pbrt", "sky.xml"), (96, 64)),
}


def agree_xml(ours, theirs, block):
    """The channel means' ratios (raycast / Mitsuba), the worst difference of a `block`²
    block's mean per channel, and whether both are within 2 %. Blocks darker than 1 % of the
    image's mean (the black sky, the unlit floor beyond a spot's cone) are compared in
    absolute terms, as tests/cornell_reference.rs does."""
    import numpy as np
    means = ours.mean(axis=(0, 1)) / theirs.mean(axis=(0, 1))
    b_ours, b_theirs = block_means(ours, block), block_means(theirs, block)
    scale = np.maximum(b_theirs, 0.01 * theirs.mean(axis=(0, 1)))
    worst = float((np.abs(b_ours - b_theirs) / scale).max())
    return means, worst, bool(np.all(np.abs(means - 1) <= 0.02) and worst <= 0.02)


def mitsuba_render(mi, scene, spp, seed):
    """Mitsuba's render of `scene` as a float64 RGB array and its wall time (the kernels
    evaluated and the thread synchronised before the clock stops)."""
    import numpy as np
    import drjit as dr
    t = time.perf_counter()
    img = mi.render(scene, spp=spp, seed=seed)
    dr.eval(img)
    dr.sync_thread()
    elapsed = time.perf_counter() - t
    return np.array(img, dtype=np.float64)[..., :3], elapsed


def check_xml(a):
    """Every scene of `a.xml` (XML_SCENES and PBRT_TWINS names) rendered by both, compared
    by `agree_xml`; with `a.time` also the speed of both at the same sample count
    (`--spp-raycast`): `a.runs` alternated runs each, medians; raycast's whole process,
    Mitsuba's `mi.render` after a warm-up render at that count (its JIT excluded)."""
    import numpy as np
    import mitsuba as mi

    pbrt_dir = os.path.join(ROOT, "benches", "mitsuba", "pbrt")
    if "pbrt_sky" in a.xml and not os.path.exists(os.path.join(pbrt_dir, "sky-equal-area.exr")):
        write_pbrt_skies(pbrt_dir)
    mi.set_variant(a.variant)
    ok = True
    head = (f"| scene | size | channel means, raycast / Mitsuba | worst {a.block}² block channel "
            "| within 2 % |")
    rule = "|---|---|---|---|---|"
    if a.time:
        head += " raycast s | Mitsuba s | M samples/s raycast / Mitsuba | raycast / Mitsuba speed |"
        rule += "---|---|---|---|"
    load0 = open("/proc/loadavg").read().split()[0]
    rows = []
    for name in a.xml:
        out = os.path.join(a.out, f"check_{name}")
        if name in PBRT_TWINS:
            ours_file, theirs_file, (w, h) = PBRT_TWINS[name]
            size_args = ["--width", str(w), "--height", str(h)]
            params = {"width": w, "height": h}
        else:
            ours_file = theirs_file = XML_SCENES[name]
            size_args, params = [], {}

        def ours_render(spp, path):
            t = time.perf_counter()
            subprocess.run([a.raycast, "render", ours_file, *size_args, "--spp", str(spp),
                            "-o", path, "--quiet"], check=True)
            return time.perf_counter() - t

        ours_render(a.spp_raycast, out + "_raycast.exr")
        ours = np.array(mi.Bitmap(out + "_raycast.exr"), dtype=np.float64)[..., :3]
        scene = mi.load_file(theirs_file, **params)
        theirs, _ = mitsuba_render(mi, scene, a.spp_mitsuba, 1)
        mi.Bitmap(theirs.astype(np.float32)).write(out + "_mitsuba.exr")
        assert ours.shape == theirs.shape, (ours.shape, theirs.shape)
        means, worst, good = agree_xml(ours, theirs, a.block)
        ok &= good
        row = (f"| {name} | {ours.shape[1]}×{ours.shape[0]} | "
               f"{' '.join(f'{m:.4f}' for m in means)} | {100 * worst:.2f} % | "
               f"{'yes' if good else 'NO'} |")
        if a.time:
            samples = ours.shape[0] * ours.shape[1] * a.spp_raycast
            mitsuba_render(mi, scene, a.spp_raycast, 2)  # the warm-up at the timed count
            t_ours, t_theirs = [], []
            for k in range(a.runs):
                t_ours.append(ours_render(a.spp_raycast, out + "_time.exr"))
                t_theirs.append(mitsuba_render(mi, scene, a.spp_raycast, 3 + k)[1])
            o, t = statistics.median(t_ours), statistics.median(t_theirs)
            row += (f" {o:.3f} | {t:.3f} | {samples / o / 1e6:.1f} / {samples / t / 1e6:.1f} | "
                    f"**{t / o:.2f}** |")
        rows.append(row)
        print(row, file=sys.stderr, flush=True)
    load1 = open("/proc/loadavg").read().split()[0]
    print(f"raycast {a.spp_raycast} spp against Mitsuba {a.spp_mitsuba} for the images; "
          f"Mitsuba 3 {mi.__version__} {a.variant}; {simd_width()}; {os.cpu_count()} cores")
    if a.time:
        print(f"speed: both at {a.spp_raycast} spp, all cores, median of {a.runs} alternated "
              f"runs; load average {load0} before, {load1} after (a shared machine: the "
              "ratios are what matter)")
    print(head)
    print(rule)
    for row in rows:
        print(row)
    return ok


def write_xml_reference(variant):
    """Mitsuba's render of benches/mitsuba/xml/direct.xml that tests/mitsuba_reference.rs
    compares raycast's render of the same file with (16,384 spp, seed 7)."""
    import numpy as np
    import mitsuba as mi

    mi.set_variant(variant)
    img = mi.render(mi.load_file(XML_SCENES["xml_direct"]), spp=16384, seed=7)
    path = os.path.join(ROOT, "assets", "reference", "direct-mitsuba-64x48.exr")
    mi.Bitmap(np.array(img, dtype=np.float32)[..., :3]).write(path)
    return path


def simd_width():
    flags = open("/proc/cpuinfo").read()
    return "AVX-512" if "avx512f" in flags else "AVX2" if "avx2" in flags else "SSE"


def timing(a):
    samples = a.size * a.size * a.spp
    rows = []
    for name in a.scenes:
        code = (
            "import sys, json, time; sys.path.insert(0, %r); import suite as s;"
            "import mitsuba as mi; import drjit as dr; mi.set_variant(%r);"
            "sc = mi.load_dict(s.mitsuba_scene(mi, %r, %d, %d)); ts = []\n"
            "for k in range(2):\n"
            "    t = time.perf_counter(); img = mi.render(sc, spp=%d); dr.eval(img); dr.sync_thread()\n"
            "    ts.append(time.perf_counter() - t)\n"
            "print(json.dumps(ts[1:]))"
        ) % (os.path.dirname(__file__), a.variant, name, a.size, a.spp, a.spp)
        ours, theirs = [], []
        for _ in range(a.runs):
            t = time.perf_counter()
            subprocess.run([a.raycast, "render", SCENES[name][0], "--width", str(a.size),
                            "--height", str(a.size), "--spp", str(a.spp), "--integrator",
                            a.integrator, "-o", os.path.join(a.out, f"time_{name}.exr"), "--quiet"],
                           check=True)
            ours.append(time.perf_counter() - t)
            out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                                 text=True).stdout
            theirs += eval(out.strip().splitlines()[-1])
        rows.append((name, statistics.median(ours), statistics.median(theirs)))
    load = open("/proc/loadavg").read().split()[0]
    print(f"{a.size}×{a.size}, {a.spp} spp, {a.integrator}, both cores, median of {a.runs} alternated runs; "
          f"{simd_width()}, load average {load}; Mitsuba 3 {a.variant}")
    print("| scene | raycast s | raycast M samples/s | Mitsuba s | Mitsuba M samples/s | raycast / Mitsuba |")
    print("|---|---|---|---|---|---|")
    for name, o, t in rows:
        print(f"| {name} | {o:.3f} | {samples / o / 1e6:.2f} | {t:.3f} | {samples / t / 1e6:.2f} | "
              f"**{t / o:.2f}** |")


def main():
    # Mitsuba's LLVM variants look for libLLVM here when the variable is unset.
    llvm = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"
    if os.path.exists(llvm):
        os.environ.setdefault("DRJIT_LIBLLVM_PATH", llvm)
    ap = argparse.ArgumentParser()
    ap.add_argument("--raycast", default=os.path.join(ROOT, "target", "release", "raycast"))
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "mitsuba"))
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--sky", action="store_true", help="write suite/sky.exr and stop")
    ap.add_argument("--check", action="store_true", help="compare the images, do not time")
    ap.add_argument("--size", type=int, default=None)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--integrator", default="path",
                    help="raycast's integrator when timing: path (in waves), or path_scalar (one path at a time, the same image)")
    ap.add_argument("--spp-raycast", type=int, default=1024)
    ap.add_argument("--spp-mitsuba", type=int, default=4096)
    ap.add_argument("--block", type=int, default=16)
    ap.add_argument("--reference", action="store_true",
                    help="write the XML reference render tests/mitsuba_reference.rs reads")
    ap.add_argument("--xml", nargs="?", const=",".join([*XML_SCENES, *PBRT_TWINS]),
                    default=None,
                    help="check the XML scenes and the pbrt twins (all, or a comma-separated "
                         "list)")
    ap.add_argument("--time", action="store_true",
                    help="with --xml: also time both renderers on each scene")
    a = ap.parse_args()
    a.scenes = a.scenes.split(",")
    os.makedirs(a.out, exist_ok=True)
    sky = os.path.join(SUITE, "sky.exr")
    if a.sky or not os.path.exists(sky):
        print("wrote", write_sky(sky))
        if a.sky:
            return
    if a.reference:
        print("wrote", write_xml_reference(a.variant))
        return
    if a.xml is not None:
        a.xml = a.xml.split(",")
        sys.exit(0 if check_xml(a) else 1)
    if a.check:
        a.size = a.size or 64
        sys.exit(0 if check(a) else 1)
    a.size = a.size or 256
    timing(a)


if __name__ == "__main__":
    main()
