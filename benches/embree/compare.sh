#!/usr/bin/env bash
# Runs raycast and Embree (embreex) on the same ray files and prints markdown tables of
# the figures and their ratios. Usage: benches/embree/compare.sh [RAYCAST_BINARY]
# (build it first: cargo build --release -p raycast-cli). Needs `pip install embreex`.
set -euo pipefail
cd "$(dirname "$0")/../.."
R=${1:-target/release/raycast}
D=${RAYS_DIR:-/tmp/raycast-rays}
REPEATS=${REPEATS:-3}
mkdir -p "$D"
# STAT=median (default) or STAT=max: the best repeat, the steadier figure on a shared machine.
STAT=${STAT:-median}
# ROUNDS: each trace row runs both tracers this many times, alternating, and keeps each
# one's best figure (so a slow phase of a shared machine hits both alike).
ROUNDS=${ROUNDS:-1}
TABLES=${TABLES:-trace build threads}
field() { grep "^$1" | awk '{print $2}'; }
rate() { if [ "$STAT" = max ]; then grep '^Mrays/s' | sed 's/.*max \([0-9.]*\).*/\1/'; else field Mrays/s; fi; }
meshes=("bunny75k 0" "bunny1m 2")
for m in "${meshes[@]}"; do
  set -- $m
  for k in primary incoherent shadow; do
    [ -f "$D/$1_$k.bin" ] || "$R" bench rays assets/bunny75k.obj --subdivide "$2" --kind "$k" -o "$D/$1_$k.bin" >/dev/null
  done
done
if [[ $TABLES == *trace* ]]; then
echo "| mesh | rays | query | raycast Mrays/s | Embree Mrays/s | ratio | hits (raycast / Embree) |"
echo "|---|---|---|---|---|---|---|"
for m in "${meshes[@]}"; do
  set -- $m
  for kq in "primary closest" "incoherent closest" "shadow any"; do
    set -- $m $kq
    a=0; b=0
    for _ in $(seq "$ROUNDS"); do
      ours=$("$R" bench trace assets/bunny75k.obj --subdivide "$2" --rays "$D/$1_$3.bin" --query "$4" --repeats "$REPEATS")
      theirs=$(python3 benches/embree/trace.py assets/bunny75k.obj "$D/$1_$3.bin" --subdivide "$2" --query "$4" --repeats "$REPEATS")
      a=$(python3 -c "print(max($a, $(echo "$ours" | rate)))"); b=$(python3 -c "print(max($b, $(echo "$theirs" | rate)))")
    done
    echo "| $1 | $3 | $4 | $a | $b | $(python3 -c "print(f'{$a/$b:.2f}')") | $(echo "$ours" | field hits) / $(echo "$theirs" | field hits) |"
  done
done
echo
fi
if [[ $TABLES == *build* ]]; then
# Builds: the fastest of BUILDS (default 3) for both (the first build of a process also
# pays for thread start-up and fresh pages); traversal on the incoherent rays.
BUILDS=${BUILDS:-3}
echo "| mesh | builder | build ms (best of $BUILDS) | incoherent closest Mrays/s | build ratio (Embree ms / ours) | bytes/tri |"
echo "|---|---|---|---|---|---|"
for m in "${meshes[@]}"; do
  set -- $m
  theirs=$(python3 benches/embree/trace.py assets/bunny75k.obj "$D/$1_incoherent.bin" --subdivide "$2" --repeats "$REPEATS" --build-repeats "$BUILDS")
  eb=$(echo "$theirs" | field build)
  echo "| $1 | Embree (default) | $eb | $(echo "$theirs" | rate) | 1.00 | - |"
  rows="binned:wide binned:wide-compact binned:bvh2 fastest:wide very_fast:wide fast:wide medium:wide slow:wide very_slow:wide"
  rows="$rows medium:wide:optimal medium:wide-compact fast:bvh2 medium:bvh2"
  for row in $rows; do
    IFS=: read -r p l w <<< "$row"
    extra=(); [ -n "$w" ] && extra=(--wide "$w")
    ours=$("$R" bench trace assets/bunny75k.obj --subdivide "$2" --rays "$D/$1_incoherent.bin" --preset "$p" --layout "$l" "${extra[@]}" --repeats "$REPEATS" --build-repeats "$BUILDS")
    ob=$(echo "$ours" | field build)
    echo "| $1 | $p/$l${w:+/$w} | $ob | $(echo "$ours" | rate) | $(python3 -c "print(f'{$eb/$ob:.2f}')") | $(echo "$ours" | field bytes/tri) |"
  done
done
echo
fi
if [[ $TABLES == *threads* ]]; then
echo "| mesh | rays | 1 thread Mrays/s | 2 threads Mrays/s | scaling |"
echo "|---|---|---|---|---|"
for k in primary incoherent; do
  a=$("$R" bench trace assets/bunny75k.obj --rays "$D/bunny75k_$k.bin" --threads 1 --repeats "$REPEATS" | field Mrays/s)
  b=$("$R" bench trace assets/bunny75k.obj --rays "$D/bunny75k_$k.bin" --threads 2 --repeats "$REPEATS" | field Mrays/s)
  echo "| bunny75k | $k | $a | $b | $(python3 -c "print(f'{$b/$a:.2f}')")× |"
done
fi
