#!/usr/bin/env bash
# Two raycast binaries alternated on one core: medians of Mrays/s and their ratio.
# Usage: benches/embree/ab.sh A B RAYS SUBDIVIDE QUERY ROUNDS
# (e.g. ab.sh /tmp/raycast-old target/release/raycast /tmp/raycast-rays/bunny75k_incoherent.bin 0 closest 5)
set -euo pipefail
cd "$(dirname "$0")/../.."
A=$1; B=$2; R=$3; S=$4; Q=$5; N=$6
a=(); b=()
for _ in $(seq "$N"); do
  a+=("$(taskset -c 0 "$A" bench trace assets/bunny75k.obj --subdivide "$S" --rays "$R" --query "$Q" --repeats 3 | awk '/^Mrays/{print $2}')")
  b+=("$(taskset -c 0 "$B" bench trace assets/bunny75k.obj --subdivide "$S" --rays "$R" --query "$Q" --repeats 3 | awk '/^Mrays/{print $2}')")
done
python3 -c "
import statistics, sys
a = list(map(float, sys.argv[1].split())); b = list(map(float, sys.argv[2].split()))
ma, mb = statistics.median(a), statistics.median(b)
print(f'A {ma:.3f} B {mb:.3f} B/A {mb/ma:.3f}  A={a} B={b}')" "${a[*]}" "${b[*]}"
