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

    valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file=OUT ...
    python3 benches/mitsuba/profile.py --callers BINARY OUT

splits that bucket by the code it was inlined into: each instruction's address goes to
`addr2line -i` (the inlining chain in the binary's line tables), and the innermost frame
that is not glam or std names its caller. Rows: instructions per camera sample, the share of
the whole program, whether the instruction lies in a BVH kernel (`Avx2::vectorize`, the
walk's entry point) or in the render loop (`Avx2Fma::vectorize`), and the caller's file.
"""
import collections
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


LIBRARY = r"glam-|/rustc/|stdarch"


def unknown_instructions(path):
    """Instructions of glam and std inlined into the SIMD entry points, by (function, address),
    read from a callgrind file written with --dump-instr=yes."""
    names, cost, total = {}, collections.Counter(), 0
    fl = fi = fn = None
    addr, after_call = 0, False

    def name(kind, text):
        m = re.match(r"\((\d+)\)(?: (.*))?", text)
        if not m:
            return text
        if m.group(2) is not None:
            names[(kind, m.group(1))] = m.group(2)
        return names.get((kind, m.group(1)), text)

    for line in open(path):
        line = line.rstrip("\n")
        if line.startswith("fl="):
            fl, fi = name("fl", line[3:]), None
        elif line.startswith(("fi=", "fe=")):
            fi = name("fl", line[3:])
        elif line.startswith("fn="):
            fn = name("fn", line[3:])
        elif line.startswith(("cfi=", "cfl=")):
            name("fl", line[4:])
        elif line.startswith("cfn="):
            name("fn", line[4:])
        elif line.startswith("calls="):
            after_call = True
        elif line and line[0] in "0123456789+-*":
            parts = line.split()
            a = parts[0]
            addr = (int(a, 16) if a.startswith("0x") else addr + int(a[1:]) if a[0] == "+"
                    else addr - int(a[1:]) if a[0] == "-" else addr if a == "*" else int(a))
            if after_call:  # the inclusive cost of a call, not an instruction of this function
                after_call = False
                continue
            ir = int(parts[2]) if len(parts) > 2 else 0
            total += ir
            if re.search(LIBRARY, fi or fl or "") and "vectorize" in (fn or ""):
                cost[(fn, addr)] += ir
    return total, cost


def callers(binary, path, samples):
    total, cost = unknown_instructions(path)
    addrs = sorted({a for _, a in cost})
    out = subprocess.run(["addr2line", "-a", "-i", "-f", "-C", "-e", binary] + [hex(a) for a in addrs],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    chains, cur, i = {}, None, 0
    while i < len(out):
        if out[i].startswith("0x"):
            cur = int(out[i], 16)
            chains[cur] = []
            i += 1
        else:
            chains[cur].append(out[i + 1])
            i += 2
    by = collections.Counter()
    for (fn, a), ir in cost.items():
        where = next((loc for loc in chains.get(a, []) if not re.search(LIBRARY, loc)), "?")
        kernel = "render loop" if "Fma" in fn else "BVH kernel"
        by[(kernel, re.sub(r":.*", "", re.sub(r".*/crates/", "", where)))] += ir
    print(f"{path}: glam and std inlined into the SIMD entry points, {sum(cost.values()) / samples:.0f} "
          f"instructions per camera sample ({100 * sum(cost.values()) / total:.0f} %), by caller")
    for (kernel, file), ir in by.most_common(20):
        print(f"{ir / samples:8.0f} {100 * ir / total:5.1f} %  {kernel:11s} {file}")


def main():
    samples = 64 * 64 * 16
    if sys.argv[1] == "--callers":
        for p in sys.argv[3:]:
            callers(sys.argv[2], p, samples)
        return
    rows = [(p, *buckets(p)) for p in sys.argv[1:]]
    names = list(rows[0][2])
    print("| bucket | " + " | ".join(re.sub(r".*/|\.out$", "", p) for p, _, _ in rows) + " |")
    print("|---|" + "---|" * len(rows))
    for n in names:
        print(f"| {n} | " + " | ".join(f"{s[n] / samples:.0f} ({100 * s[n] / t:.0f} %)" for _, t, s in rows) + " |")
    print("| **total per camera sample** | " + " | ".join(f"**{t / samples:.0f}**" for _, t, _ in rows) + " |")


if __name__ == "__main__":
    main()
