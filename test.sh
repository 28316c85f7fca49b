#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite:
#   1. the release build (GCC, warnings are errors) and every test;
#   2. a second build with AddressSanitizer and UndefinedBehaviorSanitizer (clang, -O1, assertions
#      on, warnings are errors), and its tests; the GUI library is left out of this build (Qt
#      itself is not instrumented, and the GUI suites run in stage 1);
#   3. the libFuzzer targets, each for a bounded time on its committed seed corpus.
# The stages overlap where the machine would otherwise wait: stage 2 builds, at low priority,
# while stage 1's suites run (most of their time goes to waiting on the simulated board's clock);
# stage 3 builds and fuzzes, at low priority, from the end of stage 1 beside stage 2. The background steps write
# logs (build/stage2-build.log, build/stage3-fuzz.log), summed up when they are waited for.
# IMUTESTER_QUICK=1 runs stage 1 only; IMUTESTER_FUZZ_SECONDS sets stage 3's time per target.
set -euo pipefail
root="$(cd "$(dirname "$0")" && pwd)"
"$root/scripts/install-deps.sh"
jobs="$(nproc)"
# Suites run one more at a time than there are cores: the long ones mostly wait on the simulated
# board's clock (their COST starts them first, PROCESSORS keeps the busy soak test's cores free).
suites=$(( jobs + 1 ))
start=$(date +%s)
elapsed() { echo "$(( $(date +%s) - start )) s"; }

# Background steps run in their own process group, so that an early exit stops them whole.
background=()
stop_background() {
  local pid
  for pid in "${background[@]}"; do
    kill -- "-$pid" 2>/dev/null || kill "$pid" 2>/dev/null || true
  done
}
trap stop_background EXIT
# in_background LOG COMMAND...: starts COMMAND at low priority, its output in LOG; sets $last_pid.
in_background() {
  local log="$1"
  shift
  setsid --wait nice -n 19 "$@" >"$log" 2>&1 &
  last_pid=$!
  background+=("$last_pid")
}
# wait_for PID LOG WHAT: waits; on failure shows the end of LOG and fails the script.
wait_for() {
  if ! wait "$1"; then
    echo "== $3 FAILED; the end of $2:" >&2
    tail -n 80 "$2" >&2
    exit 1
  fi
}

echo "== stage 1: release build and tests"
"$root/scripts/build.sh" "$root/build" -DIMUTESTER_WERROR=ON
echo "== stage 1 built after $(elapsed)"
summary="$root/build/ctest-summary.txt"
# The plain closing line: stage 1's counts (stages 2 and 3 fail the script on any failure).
closing_line() {
  local total failed
  total=$(sed -n 's/.* tests failed out of \([0-9]*\).*/\1/p' "$summary" | tail -n 1)
  failed=$(sed -n 's/.*, \([0-9]*\) tests failed out of.*/\1/p' "$summary" | tail -n 1)
  echo "tests: $(( ${total:-0} - ${failed:-0} )) passed, ${failed:-0} failed"
}

if [ "${IMUTESTER_QUICK:-0}" != "1" ]; then
  echo "== stage 2 builds in the background (log: build/stage2-build.log)"
  stage2_log="$root/build/stage2-build.log"
  in_background "$stage2_log" env CC="${IMUTESTER_SANITIZE_CC:-clang}" \
    CXX="${IMUTESTER_SANITIZE_CXX:-clang++}" "$root/scripts/build.sh" "$root/build-asan" \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
    -DIMUTESTER_WERROR=ON -DIMUTESTER_SANITIZE=ON -DIMUTESTER_BUILD_GUI=OFF
  stage2_pid=$last_pid
fi

if ! (cd "$root/build" && ctest --output-on-failure --parallel "$suites" --timeout 600) |
    tee "$summary"; then
  closing_line
  exit 1
fi
echo "== stage 1 done after $(elapsed)"

if [ "${IMUTESTER_QUICK:-0}" = "1" ]; then
  closing_line
  exit 0
fi

# Stage 3 starts now, beside the rest of stage 2's build, not during stage 1's suites: beside
# two background builds and a fuzzer, the simulated board's fastest suites lost lines.
echo "== stage 3 builds and fuzzes in the background (log: build/stage3-fuzz.log)"
stage3_log="$root/build/stage3-fuzz.log"
in_background "$stage3_log" "$root/scripts/fuzz.sh" "${IMUTESTER_FUZZ_SECONDS:-10}" \
  "$root/build-fuzz"
stage3_pid=$last_pid

echo "== stage 2: AddressSanitizer + UndefinedBehaviorSanitizer"
wait_for "$stage2_pid" "$stage2_log" "stage 2 build"
grep -m 1 'CXX compiler identification' "$stage2_log" || true
echo "== stage 2 built after $(elapsed)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
(cd "$root/build-asan" && ctest --output-on-failure --parallel "$suites" --timeout 900 \
  --label-exclude 'packaging|emu') # emu: the emulated board runs in uninstrumented libsimavr
echo "== stage 2 done after $(elapsed)"

echo "== stage 3: fuzzing"
wait_for "$stage3_pid" "$stage3_log" "stage 3"
# One line per target: its name and libFuzzer's closing count of runs.
grep -E '^== fuzz_|^Done [0-9]+ runs' "$stage3_log" || true
echo "== all stages done after $(elapsed)"
closing_line
