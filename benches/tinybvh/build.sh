#!/usr/bin/env bash
# Builds the tinybvh harness (trace.cpp) with the system C++ compiler into target/tinybvh/trace.
# Usage: benches/tinybvh/build.sh [--native]
# The default flags are `-O3 -mavx2 -mfma` (tinybvh's BVH8_CPU needs AVX2 and FMA; the same
# binary runs on any AVX2 machine). `--native` adds `-march=native` (this machine's full ISA,
# e.g. AVX-512 encodings of the same intrinsics) as a separate, documented variant; it writes
# target/tinybvh/trace-native so the two can be compared. CXX picks the compiler (default g++).
set -euo pipefail
cd "$(dirname "$0")/../.."
CXX=${CXX:-g++}
if ! "$CXX" --version >/dev/null 2>&1; then
  echo "error: no C++ compiler \`$CXX\` (install one: apt-get install -y g++)" >&2
  exit 1
fi
flags=(-std=c++17 -O3 -mavx2 -mfma -pthread)
out=target/tinybvh/trace
if [[ ${1:-} == --native ]]; then
  flags+=(-march=native)
  out=target/tinybvh/trace-native
elif [[ -n ${1:-} ]]; then
  echo "error: unknown option \`$1\` (expected --native or nothing)" >&2
  exit 1
fi
mkdir -p target/tinybvh
"$CXX" "${flags[@]}" -o "$out" benches/tinybvh/trace.cpp
echo "built $out ($("$CXX" --version | head -1); ${flags[*]})"
