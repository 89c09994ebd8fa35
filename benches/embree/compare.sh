#!/usr/bin/env bash
# Runs raycast, Embree 4.4 (embreex) and tinybvh 1.6.7 (BVH8_CPU, benches/tinybvh/) on the
# same ray files and prints markdown tables of the figures and their ratios.
# Usage: benches/embree/compare.sh [RAYCAST_BINARY]
# (build it first: cargo build --release -p raycast-cli). Needs `pip install embreex==4.4.0.post1`
# and a C++ compiler: the tinybvh harness (TINYBVH, default target/tinybvh/trace) is built by
# benches/tinybvh/build.sh when missing.
#
# Fairness (see trace.py and benches/tinybvh/trace.cpp): Embree's closest hit runs as
# query="DISTANCE" (the binding copies only tfar), any hit as "OCCLUDED"; Embree runs with its
# default scene flags and, in a second column, with RTC_SCENE_FLAG_ROBUST. tinybvh runs
# BVH8_CPU::Intersect / IsOccluded on rays converted to its convention (start at 0, unit
# direction). Single-thread rows pin every tracer to one core (`taskset -c 0`). Each row runs
# ROUNDS rounds, alternating raycast / Embree / Embree robust / tinybvh within a round, and
# reports the median over rounds of each one's median of REPEATS.
set -euo pipefail
cd "$(dirname "$0")/../.."
R=${1:-target/release/raycast}
T=${TINYBVH:-target/tinybvh/trace}
[ -x "$T" ] || benches/tinybvh/build.sh >&2
D=${RAYS_DIR:-/tmp/raycast-rays}
REPEATS=${REPEATS:-3}
ROUNDS=${ROUNDS:-5}
TIGHT_FOV=${TIGHT_FOV:-30}
PIN=${PIN:-taskset -c 0}
TABLES=${TABLES:-trace build threads}
mkdir -p "$D"
# The machine: its widest vector unit, and what each tracer runs on it. raycast picks its
# kernels at run time (raycast_core::simd: the eight-lane AVX2 slab test where the CPU has
# AVX2, SSE otherwise; the leaf test is four-lane SSE); the tinybvh harness is compiled with
# -mavx2 -mfma (BVH8_CPU: an eight-lane AVX2 node test, a four-lane SSE leaf test); Embree
# picks the widest ISA its library holds and the CPU has.
flags=$(grep -m1 '^flags' /proc/cpuinfo || true)
simd=SSE2
for isa in avx2:AVX2 avx512f:AVX-512; do if [[ " $flags " == *" ${isa%%:*} "* ]]; then simd=${isa#*:}; fi; done
echo "machine: $(nproc) cores, widest SIMD $simd; raycast: AVX2 8-lane node test, SSE 4-lane leaf test$([[ $simd == SSE2 ]] && echo ' (no AVX2 here: SSE node test)'); tinybvh: BVH8_CPU, AVX2 8-lane node test, SSE 4-lane leaf test; $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
field() { grep "^$1" | awk '{print $2}'; }
median() { python3 -c "import statistics,sys; print(f'{statistics.median(map(float, sys.argv[1:])):.3f}')" "$@"; }
ratio() { python3 -c "print(f'{$1/$2:.2f}')"; }
# MESHES: which meshes (default both): the 75k bunny and its two-level subdivision (1.2M).
meshes=()
for m in "bunny75k 0" "bunny1m 2"; do
  [[ " ${MESHES:-bunny75k bunny1m} " == *" ${m% *} "* ]] && meshes+=("$m")
done
for m in "${meshes[@]}"; do
  set -- $m
  for k in primary incoherent shadow; do
    [ -f "$D/$1_$k.bin" ] || "$R" bench rays assets/bunny75k.obj --subdivide "$2" --kind "$k" -o "$D/$1_$k.bin" >/dev/null
  done
  # A tight primary framing: the same camera with a narrower field of view (more hits).
  [ -f "$D/$1_tight$TIGHT_FOV.bin" ] || "$R" bench rays assets/bunny75k.obj --subdivide "$2" --kind primary --fov "$TIGHT_FOV" -o "$D/$1_tight$TIGHT_FOV.bin" >/dev/null
done
if [[ $TABLES == *trace* ]]; then
echo "| mesh | rays | query | hits % | raycast Mrays/s | Embree Mrays/s | ratio | Embree robust Mrays/s | ratio (robust) | tinybvh Mrays/s | ratio (tinybvh) | hits (raycast / Embree / robust / tinybvh) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for m in "${meshes[@]}"; do
  for kq in "primary closest" "tight$TIGHT_FOV closest" "incoherent closest" "shadow any"; do
    set -- $m $kq
    f="$D/$1_$3.bin"
    a=(); b=(); c=(); t=()
    for _ in $(seq "$ROUNDS"); do
      ours=$($PIN "$R" bench trace assets/bunny75k.obj --subdivide "$2" --rays "$f" --query "$4" --repeats "$REPEATS")
      theirs=$($PIN python3 benches/embree/trace.py assets/bunny75k.obj "$f" --subdivide "$2" --query "$4" --repeats "$REPEATS")
      rob=$($PIN python3 benches/embree/trace.py assets/bunny75k.obj "$f" --subdivide "$2" --query "$4" --repeats "$REPEATS" --robust)
      tiny=$($PIN "$T" assets/bunny75k.obj "$f" --subdivide "$2" --query "$4" --repeats "$REPEATS")
      a+=("$(echo "$ours" | field Mrays/s)"); b+=("$(echo "$theirs" | field Mrays/s)"); c+=("$(echo "$rob" | field Mrays/s)")
      t+=("$(echo "$tiny" | field Mrays/s)")
    done
    ma=$(median "${a[@]}"); mb=$(median "${b[@]}"); mc=$(median "${c[@]}"); mt=$(median "${t[@]}")
    h=$(echo "$ours" | field hits); n=$(( $(stat -c %s "$f") / 32 ))
    echo "| $1 | $3 | $4 | $(python3 -c "print(f'{100*$h/$n:.0f}')") | $ma | $mb | $(ratio "$ma" "$mb") | $mc | $(ratio "$ma" "$mc") | $mt | $(ratio "$ma" "$mt") | $h / $(echo "$theirs" | field hits) / $(echo "$rob" | field hits) / $(echo "$tiny" | field hits) |"
  done
done
echo
fi
if [[ $TABLES == *build* ]]; then
# Builds on all cores: the fastest of BUILDS (default 3) for each (the first build of a
# process also pays for thread start-up and fresh pages); traversal on the incoherent rays.
# tinybvh's row is BVH8_CPU::Build (BuildAVX, threaded from 50000 triangles); its bytes/tri
# counts the BVH8_CPU nodes and leaves.
BUILDS=${BUILDS:-3}
echo "| mesh | builder | build ms (best of $BUILDS) | incoherent closest Mrays/s | build ratio (Embree ms / ours) | bytes/tri |"
echo "|---|---|---|---|---|---|"
for m in "${meshes[@]}"; do
  set -- $m
  theirs=$(python3 benches/embree/trace.py assets/bunny75k.obj "$D/$1_incoherent.bin" --subdivide "$2" --repeats "$REPEATS" --build-repeats "$BUILDS")
  eb=$(echo "$theirs" | field build)
  echo "| $1 | Embree (default) | $eb | $(echo "$theirs" | field Mrays/s) | 1.00 | - |"
  tiny=$("$T" assets/bunny75k.obj "$D/$1_incoherent.bin" --subdivide "$2" --repeats "$REPEATS" --build-repeats "$BUILDS")
  tb=$(echo "$tiny" | field build)
  echo "| $1 | tinybvh BVH8_CPU | $tb | $(echo "$tiny" | field Mrays/s) | $(ratio "$eb" "$tb") | $(echo "$tiny" | field bytes/tri) |"
  for row in ${BUILD_ROWS:-binned:wide binned_fast:wide medium:wide}; do
    IFS=: read -r p l <<< "$row"
    ours=$("$R" bench trace assets/bunny75k.obj --subdivide "$2" --rays "$D/$1_incoherent.bin" --preset "$p" --layout "$l" --repeats "$REPEATS" --build-repeats "$BUILDS")
    ob=$(echo "$ours" | field build)
    echo "| $1 | $p/$l | $ob | $(echo "$ours" | field Mrays/s) | $(ratio "$eb" "$ob") | $(echo "$ours" | field bytes/tri) |"
  done
done
echo
fi
if [[ $TABLES == *threads* ]]; then
# Two-core scaling: tracing with 1 and 2 threads (raycast only: embreex and the tinybvh
# harness trace in one thread), and builds on one core (`taskset -c 0`: rayon and TBB both
# size their pools to the affinity mask; tinybvh's std::threads share the one core) against
# both cores, the fastest of BUILDS for each.
BUILDS=${BUILDS:-3}
echo "| mesh | what | 1 core | 2 cores | scaling |"
echo "|---|---|---|---|---|"
for m in "${meshes[@]}"; do
  set -- $m
  for k in primary incoherent; do
    x=$("$R" bench trace assets/bunny75k.obj --subdivide "$2" --rays "$D/$1_$k.bin" --threads 1 --repeats "$REPEATS" | field Mrays/s)
    y=$("$R" bench trace assets/bunny75k.obj --subdivide "$2" --rays "$D/$1_$k.bin" --threads 2 --repeats "$REPEATS" | field Mrays/s)
    echo "| $1 | raycast trace $k (Mrays/s) | $x | $y | $(ratio "$y" "$x")× |"
  done
  x=$(taskset -c 0 "$R" bench trace assets/bunny75k.obj --subdivide "$2" --rays "$D/$1_shadow.bin" --query any --repeats 1 --build-repeats "$BUILDS" | field build)
  y=$("$R" bench trace assets/bunny75k.obj --subdivide "$2" --rays "$D/$1_shadow.bin" --query any --repeats 1 --build-repeats "$BUILDS" | field build)
  echo "| $1 | raycast build binned (ms) | $x | $y | $(ratio "$x" "$y")× |"
  x=$(taskset -c 0 python3 benches/embree/trace.py assets/bunny75k.obj "$D/$1_shadow.bin" --subdivide "$2" --query any --repeats 1 --build-repeats "$BUILDS" | field build)
  y=$(python3 benches/embree/trace.py assets/bunny75k.obj "$D/$1_shadow.bin" --subdivide "$2" --query any --repeats 1 --build-repeats "$BUILDS" | field build)
  echo "| $1 | Embree build (ms) | $x | $y | $(ratio "$x" "$y")× |"
  x=$(taskset -c 0 "$T" assets/bunny75k.obj "$D/$1_shadow.bin" --subdivide "$2" --query any --repeats 1 --build-repeats "$BUILDS" | field build)
  y=$("$T" assets/bunny75k.obj "$D/$1_shadow.bin" --subdivide "$2" --query any --repeats 1 --build-repeats "$BUILDS" | field build)
  echo "| $1 | tinybvh build (ms) | $x | $y | $(ratio "$x" "$y")× |"
done
fi
echo
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
