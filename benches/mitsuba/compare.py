"""Mitsuba 3 against raycast on the Cornell box, side by side in one run.

Mitsuba renders its built-in `mi.cornell_box()` (256×256, `path`, max_depth 8, its
independent sampler and Gaussian filter); raycast renders scenes/cornell.toml (or each `--scene`), the same box
exported from Mitsuba (benches/mitsuba/export_cornell.py), at the same size, depth and
samples per pixel, with `raycast render --integrator path`. Runs alternate between the two
(the machine is shared), each is repeated, and the median wall time gives camera samples/s
= 256·256·spp / time. Mitsuba's llvm variant is timed after one warm-up render so its JIT
compilation is not counted (its kernel cache would hide it on later runs anyway).

    pip install mitsuba
    apt-get install libllvm19   # for llvm_ad_rgb
    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so \
        python3 benches/mitsuba/compare.py [--spp 64] [--runs 5] [--raycast target/release/raycast]
"""
import argparse
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def mitsuba_runner(variant, spp):
    import mitsuba as mi

    mi.set_variant(variant)
    scene_dict = mi.cornell_box()
    scene_dict["sensor"]["sampler"]["sample_count"] = spp
    scene = mi.load_dict(scene_dict)

    def run():
        t = time.perf_counter()
        img = mi.render(scene, spp=spp)
        # Force evaluation (the llvm variant is lazy).
        import drjit as dr

        dr.eval(img)
        dr.sync_thread()
        return time.perf_counter() - t, img

    return run


def raycast_runner(binary, spp, out, scene):
    def run():
        t = time.perf_counter()
        subprocess.run(
            [binary, "render", scene,
             "--width", "256", "--height", "256", "--spp", str(spp),
             "--integrator", "path", "-o", out, "--quiet"],
            check=True)
        return time.perf_counter() - t, None

    return run


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--raycast", default=os.path.join(ROOT, "target", "release", "raycast"))
    ap.add_argument("--variants", default="llvm_ad_rgb,scalar_rgb")
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "mitsuba"))
    ap.add_argument("--scene", action="append",
                    help="raycast scene(s) to time (default scenes/cornell.toml; "
                         "benches/mitsuba/cornell-meshes.toml is the all-mesh box)")
    a = ap.parse_args()
    scenes = a.scene or [os.path.join(ROOT, "scenes", "cornell.toml")]
    os.makedirs(a.out, exist_ok=True)
    samples = 256 * 256 * a.spp
    results = {}
    for variant in a.variants.split(","):
        # Each Mitsuba variant runs in its own process (a process holds one variant).
        code = (
            "import sys, json; sys.path.insert(0, %r);"
            "import compare as c; r = c.mitsuba_runner(%r, %d); r();"
            "import mitsuba as mi; ts = []\n"
            "for _ in range(%d):\n"
            "    t, img = r(); ts.append(t)\n"
            "mi.util.write_bitmap(%r, img)\n"
            "print(json.dumps(ts))"
        ) % (os.path.dirname(__file__), variant, a.spp, 1,
             os.path.join(a.out, f"mitsuba_{variant}.exr"))
        names = ["raycast " + os.path.basename(sc) for sc in scenes]
        times = {"mitsuba " + variant: []}
        times.update({n: results.get(n, []) for n in names})
        runners = [raycast_runner(a.raycast, a.spp, os.path.join(a.out, n.split()[1] + ".exr"), sc)
                   for n, sc in zip(names, scenes)]
        for _ in range(a.runs):
            out = subprocess.run([sys.executable, "-c", code], check=True,
                                 capture_output=True, text=True).stdout
            times["mitsuba " + variant] += eval(out.strip().splitlines()[-1])
            for n, run in zip(names, runners):
                times[n].append(run()[0])
        results.update(times)
    print(f"Cornell box 256×256, {a.spp} spp, path, max_depth 8 — median of {a.runs} alternating runs")
    for name, ts in results.items():
        med = statistics.median(ts)
        print(f"{name:36s} {med:7.3f} s  {samples / med / 1e6:6.2f} M camera samples/s   (runs: {', '.join('%.3f' % t for t in ts)})")


if __name__ == "__main__":
    main()
