#!/usr/bin/env bash
# Instructions per ray of `raycast bench trace` under callgrind (load-independent): runs it
# with --repeats 1 and --repeats 3 and divides the difference by 2 × the ray count, so
# loading and the build cancel. Use a small ray file (e.g. the first 100 000 rays:
# head -c 3200000 full.bin > small.bin). Usage: callgrind_per_ray.sh BINARY RAYS [closest|any]
# (MESH=path/to.obj for another mesh than the 75k bunny, e.g. scenes/cornell/large-box.obj).
set -euo pipefail
cd "$(dirname "$0")/../.."
B=$1; R=$2; Q=${3:-closest}; M=${MESH:-assets/bunny75k.obj}
n=$(( $(stat -c %s "$R") / 32 ))
out=$(mktemp)
for rep in 1 3; do
  valgrind --tool=callgrind --callgrind-out-file="$out.cg" "$B" bench trace "$M" --rays "$R" --query "$Q" --repeats "$rep" >/dev/null 2>"$out"
  grep "Collected" "$out" | awk '{print $4}' | tr -d ,
done | paste -sd' ' | awk -v n="$n" '{printf "Ir/ray %.1f\n", ($2-$1)/2/n}'
rm -f "$out" "$out.cg"
