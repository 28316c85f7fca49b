#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/fuzz_*.cpp; the "fuzz" preset of CMakePresets.json:
# clang, build-fuzz/) and runs each for a bounded time on a copy of its committed seed corpus.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET (default 30)]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-30}"
cd "$root"
cmake --workflow --preset fuzz >/dev/null
status=0
for source in tests/fuzz/fuzz_*.cpp; do
  name="$(basename "$source" .cpp)"
  seeds="$root/tests/fuzz/corpus/${name#fuzz_}"
  work="$root/build-fuzz/fuzz/corpus-${name#fuzz_}"
  mkdir -p "$work"
  echo "== $name: ${seconds} s"
  # New inputs go to the work corpus; the committed seeds are only read.
  if ! "build-fuzz/fuzz/$name" -max_total_time="$seconds" -max_len=4096 -timeout=10 \
      -artifact_prefix="$root/build-fuzz/fuzz/$name-" "$work" "$seeds"; then
    echo "$name: found a failure (see build-fuzz/fuzz/$name-*)" >&2
    status=1
  fi
done
exit $status
