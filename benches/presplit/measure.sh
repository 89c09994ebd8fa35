#!/usr/bin/env bash
# Pre-splitting (`--preset high_quality`) against the default (`binned`): wall-time A/B
# rounds and callgrind instruction counts, on the 75k and 1.2M bunnies and the two meshes of
# benches/presplit/scenes.py. Usage: benches/presplit/measure.sh target/release/raycast
#   ROUNDS (3): alternated rounds of `bench trace --repeats 3` under `taskset -c 0`.
#   CG (1): also run callgrind on CG_RAYS (32768) rays per set (75k-size meshes only).
# Prints one line per run; BENCHMARKS.md takes medians and ratios from them.
set -euo pipefail
R=${1:-target/release/raycast}
D=${OUT:-/tmp/split-bench}
ROUNDS=${ROUNDS:-3}
CG=${CG:-1}
CG_RAYS=${CG_RAYS:-32768}
mkdir -p "$D"
[ -f "$D/needles.obj" ] || python3 "$(dirname "$0")/scenes.py" "$D"
# name mesh subdivide
MESHES=("bunny75k assets/bunny75k.obj 0" "bunny1m assets/bunny75k.obj 2" "room $D/bunny_room.obj 0" "needles $D/needles.obj 0")
SETS=(primary tight30 incoherent shadow)
rays() { # name mesh sub set count out
  local kind=$4 fov=()
  [ "$kind" = tight30 ] && { kind=primary; fov=(--fov 30); }
  [ -f "$6" ] || "$R" bench rays "$2" --subdivide "$3" --kind "$kind" "${fov[@]}" --count "$5" -o "$6" >/dev/null
}
field() { awk -v k="$1" '$1 == k { print $2 }'; }
for m in "${MESHES[@]}"; do
  read -r name mesh sub <<<"$m"
  for s in "${SETS[@]}"; do rays "$name" "$mesh" "$sub" "$s" $((1 << 20)) "$D/${name}_$s.bin"; done
done
for round in $(seq "$ROUNDS"); do
  for m in "${MESHES[@]}"; do
    read -r name mesh sub <<<"$m"
    for s in "${SETS[@]}"; do
      q=closest; [ "$s" = shadow ] && q=any
      for p in binned high_quality; do
        out=$(taskset -c 0 "$R" bench trace "$mesh" --subdivide "$sub" --rays "$D/${name}_$s.bin" \
          --query "$q" --preset "$p" --repeats 3 --threads 1 --build-repeats 1)
        echo "wall $round $name $s $p Mrays/s $(echo "$out" | field Mrays/s) build_ms $(echo "$out" | awk '$1 == "build" { print $2 }') hits $(echo "$out" | field hits) refs $(echo "$out" | field references)"
      done
    done
  done
done
[ "$CG" = 1 ] || exit 0
cg() { # total instructions of one run
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null | awk '/Collected/ { print $4 }'
}
for m in "${MESHES[@]}"; do
  read -r name mesh sub <<<"$m"
  [ "$name" = bunny1m ] && continue
  for s in "${SETS[@]}"; do rays "$name" "$mesh" "$sub" "$s" "$CG_RAYS" "$D/${name}_${s}_cg.bin"; done
  head -c 32 "$D/${name}_primary_cg.bin" >"$D/${name}_one_cg.bin"
  for p in binned high_quality; do
    base=(bench trace "$mesh" --subdivide "$sub" --preset "$p" --threads 1 --repeats 1)
    one=$(cg "$R" "${base[@]}" --rays "$D/${name}_one_cg.bin" --build-repeats 1)
    two=$(cg "$R" "${base[@]}" --rays "$D/${name}_one_cg.bin" --build-repeats 2)
    echo "cg $name build $p Ir $((two - one))"
    for s in "${SETS[@]}"; do
      q=closest; [ "$s" = shadow ] && q=any
      all=$(cg "$R" "${base[@]}" --rays "$D/${name}_${s}_cg.bin" --query "$q" --build-repeats 1)
      echo "cg $name $s $p Ir/ray $(( (all - one) / (2 * CG_RAYS) ))"
    done
  done
done
