"""A pbrt-v4 scene against the same scene in Mitsuba 3 XML: raycast renders
scenes/pbrt/spheres.pbrt (its pbrt reader), Mitsuba renders its twin
benches/mitsuba/pbrt/spheres.xml, and the images are compared as suite.py compares its
scenes (`agree`: the mean per channel within 2 %, every 16² block's mean within 3 %).

    pip install mitsuba
    cargo build --release -p raycast-cli
    python3 benches/mitsuba/pbrt_twin.py [--size 128x96] [--spp-raycast 1024] [--spp-mitsuba 4096]

Exit 1 when the images disagree. The twin states pbrt's conventions in Mitsuba's terms
(see its header): the left-handed camera, the shorter-axis field of view, the depth count.
"""
import argparse
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import suite  # noqa: E402

ROOT = suite.ROOT


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raycast", default=os.path.join(ROOT, "target", "release", "raycast"))
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "mitsuba"))
    ap.add_argument("--variant", default="scalar_rgb")
    ap.add_argument("--size", default="128x96")
    ap.add_argument("--spp-raycast", type=int, default=1024)
    ap.add_argument("--spp-mitsuba", type=int, default=4096)
    ap.add_argument("--block", type=int, default=16)
    a = ap.parse_args()
    import numpy as np
    import mitsuba as mi

    mi.set_variant(a.variant)
    os.makedirs(a.out, exist_ok=True)
    w, h = (int(x) for x in a.size.split("x"))
    out = os.path.join(a.out, "pbrt_spheres")
    t0 = time.perf_counter()
    subprocess.run([a.raycast, "render", os.path.join(ROOT, "scenes", "pbrt", "spheres.pbrt"),
                    "--width", str(w), "--height", str(h), "--spp", str(a.spp_raycast),
                    "-o", out + "_raycast.exr", "--quiet"], check=True)
    t_ours = time.perf_counter() - t0
    ours = np.array(mi.Bitmap(out + "_raycast.exr"), dtype=np.float64)[..., :3]
    xml = os.path.join(ROOT, "benches", "mitsuba", "pbrt", "spheres.xml")
    scene = mi.load_file(xml, width=w, height=h, spp=a.spp_mitsuba)
    t0 = time.perf_counter()
    theirs = np.array(mi.render(scene, spp=a.spp_mitsuba, seed=1), dtype=np.float64)
    t_theirs = time.perf_counter() - t0
    mi.Bitmap(theirs.astype(np.float32)).write(out + "_mitsuba.exr")
    means, worst, good = suite.agree(ours, theirs, a.block)
    print(f"| scene | size | spp raycast / Mitsuba | channel means, raycast / Mitsuba | "
          f"worst {a.block}² block | within 2 % / 3 % | s raycast / Mitsuba ({a.variant}) |")
    print("|---|---|---|---|---|---|---|")
    print(f"| spheres.pbrt / spheres.xml | {w}×{h} | {a.spp_raycast} / {a.spp_mitsuba} | "
          f"{' '.join(f'{m:.4f}' for m in means)} | {100 * worst:.2f} % | "
          f"{'yes' if good else 'NO'} | {t_ours:.2f} / {t_theirs:.2f} |")
    sys.exit(0 if good else 1)


if __name__ == "__main__":
    main()
