#!/usr/bin/env python3
"""Instructions per ray, instruction by instruction, from the two callgrind outputs that
`callgrind_per_ray.sh` keeps (KEEP=DIR: DIR/r1.cg and DIR/r3.cg, written with
--dump-instr=yes): each instruction's count in the --repeats 3 run less its count in the
--repeats 1 run, over twice the ray count, printed beside the binary's disassembly with the
innermost source line of each instruction (objdump -l). Summing the lines of a stretch of
the walk's code gives what that part costs a ray; the count of one instruction is how often
it runs a ray (the eight-lane compare of the slab test: node visits).

Usage: callgrind_diff.py BINARY DIR RAYS [MIN_IR_PER_RAY] [FUNCTION_SUBSTRING]
(RAYS: the ray count; instructions below MIN_IR_PER_RAY, default 0.05, are left out;
FUNCTION_SUBSTRING keeps the functions whose name contains it.) Totals per function first.
"""
import collections
import re
import subprocess
import sys


def parse(path):
    """Self cost per instruction address, and each address's function name."""
    cost, fn_of, names = collections.Counter(), {}, {}
    fn, last, skip = None, [0, 0], False
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if not line:
                continue
            if line[0].isdigit() or line[0] in "+-*":
                parts = line.split()
                for i, p in enumerate(parts[:2]):
                    if p == "*":
                        continue
                    last[i] = last[i] + int(p, 0) if p[0] in "+-" else int(p, 0)
                if skip:  # the inclusive cost of a call, not this instruction's own
                    skip = False
                    continue
                if len(parts) > 2:
                    cost[last[0]] += int(parts[2])
                    fn_of[last[0]] = fn
                continue
            m = re.match(r"(\w+)=(.*)", line)
            if not m:
                continue
            key, val = m.groups()
            c = re.match(r"\((\d+)\)(?: (.*))?", val)
            if key in ("fn", "cfn") and c and c.group(2):
                names[c.group(1)] = c.group(2)
            if key == "fn":
                fn = names.get(c.group(1)) if c else val
            elif key == "calls":
                skip = True
    return cost, fn_of


def main():
    binary, keep, rays = sys.argv[1], sys.argv[2], int(sys.argv[3])
    floor = float(sys.argv[4]) if len(sys.argv) > 4 else 0.05
    want = sys.argv[5] if len(sys.argv) > 5 else ""
    one, _ = parse(f"{keep}/r1.cg")
    three, fn_of = parse(f"{keep}/r3.cg")
    per_ray = {a: (three[a] - one.get(a, 0)) / rays / 2 for a in three}
    totals = collections.Counter()
    for a, v in per_ray.items():
        totals[str(fn_of.get(a))] += v
    print(f"total {sum(per_ray.values()):.1f} Ir/ray")
    for name, v in totals.most_common(8):
        print(f"{v:9.1f}  {name[:120]}")
    hot = sorted(a for a, v in per_ray.items() if v >= floor and want in str(fn_of.get(a)))
    if not hot:
        return
    dis = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", "-l", binary,
         f"--start-address={hot[0]:#x}", f"--stop-address={hot[-1] + 16:#x}"],
        capture_output=True, text=True, check=True).stdout
    src = ""
    for line in dis.splitlines():
        s = line.strip()
        if s.startswith("/"):
            src = s.rsplit("/", 1)[-1]
            continue
        m = re.match(r"([0-9a-f]+):\s+(.*)", s)
        if m:
            a = int(m.group(1), 16)
            if per_ray.get(a, 0) >= floor and want in str(fn_of.get(a)):
                print(f"{per_ray[a]:7.2f}  {src:24.24s} {a:x}  {m.group(2)}")


if __name__ == "__main__":
    main()
