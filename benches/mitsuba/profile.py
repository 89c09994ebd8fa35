"""Where a path-traced camera sample's instructions go, per suite scene (callgrind).

    valgrind --tool=callgrind --callgrind-out-file=OUT target/release/raycast render SCENE \
        --width 64 --height 64 --spp 16 --threads 1 --integrator path -o /tmp/x.exr --quiet
    python3 benches/mitsuba/profile.py OUT [OUT ...]

The render loop is inlined into a few SIMD entry points, so functions say little; the
source file of each instruction (callgrind keeps it through inlining) says what it does.
Each file is put in one bucket below. Code from glam and the standard library, inlined
everywhere, goes by the function it was inlined into when that is not one of the SIMD entry
points (`Material::sample`, `<Geometry as SceneGeometry>::closest`, …), else into its own
bucket: arithmetic whose caller the profile cannot tell.
"""
import re
import subprocess
import sys

# Function names for code inlined from glam and std (the file says only "glam" or "core").
BY_FUNCTION = [
    ("traversal", r"Geometry|Bvh|TopLevel|walk|SceneGeometry"),
    ("shape tests", r"raycast_shapes|Sphere|Quad|Analytic|Mesh|Triangle|Csg|Fluid|Transformed"),
    ("BSDFs", r"Material|Bsdf|fresnel|Phong"),
    ("lights", r"Light|EnvMap|Environment|Emitter"),
    ("sampling", r"Sampler|sampling|Pcg|Distribution"),
    ("integrator", r"integrator|World|path::"),
]

BUCKETS = [
    ("traversal", r"raycast-mesh/src/bvh/|raycast-mesh/src/top\.rs|raycast-scene/src/geometry\.rs|raycast-core/src/aabb\.rs|raycast-render/src/geometry\.rs"),
    ("shape tests", r"raycast-shapes/|raycast-mesh/src/(triangle|mesh|packed|batch|instance)|raycast-csg/|raycast-fluid/|raycast-core/src/(intersect|transform|roots|float|hit)\.rs"),
    ("integrator", r"raycast-render/src/integrator/|raycast-render/src/world\.rs"),
    ("BSDFs", r"raycast-render/src/material\.rs"),
    ("lights", r"raycast-render/src/(emitter|light)\.rs|raycast-mesh/src/sample\.rs"),
    ("sampling", r"raycast-core/src/sampling\.rs|raycast-render/src/sampler\.rs|rand_pcg|rand_core"),
    ("camera and film", r"raycast-render/src/(camera|film|render|stream|stats)\.rs"),
    ("libm (atan2, sincos, …)", r"libm|/math/|sysdeps"),
    ("scene load and image write", r"raycast-scene/|raycast-cli/|toml|serde|exr-|png-|miniz|fdeflate|tobj|gltf|image-|flate|zune|bgeo|ply"),
]


def buckets(path):
    out = subprocess.run(["callgrind_annotate", "--inclusive=no", "--threshold=100", "--auto=no", path],
                         capture_output=True, text=True, check=True).stdout
    total = int(re.search(r"([\d,]+) \(100\.0%\)\s+PROGRAM TOTALS", out).group(1).replace(",", ""))
    sums = {name: 0 for name, _ in BUCKETS}
    sums["glam and std, caller unknown"] = 0
    sums["other (std, allocation, threads)"] = 0
    table = out.split("file:function", 1)[1]
    for line in table.splitlines():
        m = re.match(r"\s*([\d,]+) \(\s*[\d.]+%\)\s+(\S.*)", line)
        if not m or "PROGRAM TOTALS" in line:
            continue
        ir, where = int(m.group(1).replace(",", "")), m.group(2)
        file, function = (where.split(":", 1) + [""])[:2]
        if re.search(r"glam-|/rustc/|stdarch", file):
            for name, pattern in BY_FUNCTION:
                if "Vectorize" not in function.split("::")[0] and re.search(pattern, function):
                    sums[name] += ir
                    break
            else:
                sums["glam and std, caller unknown"] += ir
            continue
        for name, pattern in BUCKETS:
            if re.search(pattern, file):
                sums[name] += ir
                break
        else:
            sums["other (std, allocation, threads)"] += ir
    return total, sums


def main():
    samples = 64 * 64 * 16
    rows = [(p, *buckets(p)) for p in sys.argv[1:]]
    names = list(rows[0][2])
    print("| bucket | " + " | ".join(re.sub(r".*/|\.out$", "", p) for p, _, _ in rows) + " |")
    print("|---|" + "---|" * len(rows))
    for n in names:
        print(f"| {n} | " + " | ".join(f"{s[n] / samples:.0f} ({100 * s[n] / t:.0f} %)" for _, t, s in rows) + " |")
    print("| **total per camera sample** | " + " | ".join(f"**{t / samples:.0f}**" for _, t, _ in rows) + " |")


if __name__ == "__main__":
    main()
