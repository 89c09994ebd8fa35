"""Renders the reference image of scenes/cornell.toml with Mitsuba 3, once, to commit.

The scene is Mitsuba's own `mi.cornell_box()` (which scenes/cornell.toml was exported from,
benches/mitsuba/export_cornell.py) with two changes that make it the same scene as the TOML
file: the light's surface reflects nothing (in raycast it only emits), and the film uses a
box filter (raycast's default), so a block of pixels integrates the same part of the image
plane in both renderers. The path integrator keeps Mitsuba's defaults (max_depth 8,
rr_depth 5), as the TOML file states them.

    pip install mitsuba
    python3 benches/mitsuba/cornell_reference.py [--size 64] [--spp 8192]

writes assets/reference/cornell-mitsuba-64.exr (linear RGB, float32). The root test
tests/cornell_reference.rs compares raycast's render of scenes/cornell.toml with it block by
block.
"""
import argparse
import os

import mitsuba as mi

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--spp", type=int, default=8192)
    ap.add_argument("--variant", default="scalar_rgb")
    a = ap.parse_args()
    mi.set_variant(a.variant)
    scene = mi.cornell_box()
    scene["light"]["bsdf"] = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0, 0.0, 0.0]}}
    film = scene["sensor"]["film"]
    film["width"] = film["height"] = a.size
    film["rfilter"] = {"type": "box"}
    scene["sensor"]["sampler"] = {"type": "independent", "sample_count": a.spp}
    img = mi.render(mi.load_dict(scene), spp=a.spp, seed=1)
    out = os.path.join(ROOT, "assets", "reference", f"cornell-mitsuba-{a.size}.exr")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    mi.Bitmap(img).write(out)
    print("wrote", out, f"({a.size}x{a.size}, {a.spp} spp, {a.variant})")


if __name__ == "__main__":
    main()
