#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/fuzz_*.cpp) with clang and runs each for a bounded
# time on a copy of its committed seed corpus.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET (default 30)] [BUILD_DIR (default build-fuzz)]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-30}"
build="${2:-$root/build-fuzz}"
# -O1 -g1, as OSS-Fuzz builds its targets: a third less compile time than -O2 -g, for a bounded run.
CC="${CC:-clang}" CXX="${CXX:-clang++}" cmake -S "$root" -B "$build" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DIMUTESTER_FUZZ=ON \
  -DIMUTESTER_BUILD_GUI=OFF >/dev/null
targets=()
for source in "$root"/tests/fuzz/fuzz_*.cpp; do
  targets+=("$(basename "$source" .cpp)")
done
# All at once: each core module is compiled once, for all the targets that need it.
cmake --build "$build" --target "${targets[@]}" --parallel "$(nproc)"
status=0
for source in "$root"/tests/fuzz/fuzz_*.cpp; do
  name="$(basename "$source" .cpp)"
  seeds="$root/tests/fuzz/corpus/${name#fuzz_}"
  work="$build/fuzz/corpus-${name#fuzz_}"
  mkdir -p "$work"
  echo "== $name: ${seconds} s"
  # New inputs go to the work corpus; the committed seeds are only read.
  if ! "$build/fuzz/$name" -max_total_time="$seconds" -max_len=4096 -timeout=10 \
      -artifact_prefix="$build/fuzz/$name-" "$work" "$seeds"; then
    echo "$name: found a failure (see $build/fuzz/$name-*)" >&2
    status=1
  fi
done
exit $status
