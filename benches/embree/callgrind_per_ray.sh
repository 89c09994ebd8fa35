#!/usr/bin/env bash
# Instructions per ray of `raycast bench trace` (or of the tinybvh harness,
# benches/tinybvh/trace.cpp) under callgrind (load-independent): runs it with --repeats 1 and
# --repeats 3 and divides the difference by 2 × the ray count, so loading and the build
# cancel. Use a small ray file (e.g. the first 100 000 rays:
# head -c 3200000 full.bin > small.bin). Usage: callgrind_per_ray.sh BINARY RAYS [closest|any]
# (MESH=path/to.obj for another mesh than the 75k bunny, e.g. scenes/cornell/large-box.obj;
# TRACER=tinybvh when BINARY is the tinybvh harness; KEEP=DIR keeps the two callgrind outputs
# as DIR/r1.cg and DIR/r3.cg for callgrind_diff.py or callgrind_annotate; ARGS adds options to raycast's command,
# e.g. ARGS="--accuracy fast").
set -euo pipefail
cd "$(dirname "$0")/../.."
B=$1; R=$2; Q=${3:-closest}; M=${MESH:-assets/bunny75k.obj}
n=$(( $(stat -c %s "$R") / 32 ))
out=$(mktemp)
for rep in 1 3; do
  cg="$out.$rep.cg"
  [ -n "${KEEP:-}" ] && mkdir -p "$KEEP" && cg="$KEEP/r$rep.cg"
  if [[ ${TRACER:-raycast} == tinybvh ]]; then
    cmd=("$B" "$M" "$R" --query "$Q" --repeats "$rep")
  else
    cmd=("$B" bench trace "$M" --rays "$R" --query "$Q" --repeats "$rep" ${ARGS:-})
  fi
  valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file="$cg" "${cmd[@]}" >/dev/null 2>"$out"
  grep "Collected" "$out" | awk '{print $4}' | tr -d ,
done | paste -sd' ' | awk -v n="$n" '{printf "Ir/ray %.1f\n", ($2-$1)/2/n}'
rm -f "$out" "$out".*.cg
