#!/usr/bin/env bash
# Measures, on the emulated board, which polling rates the firmware sustains at each baud rate:
# for every baud rate and polling rate, SECONDS (default 2) of device time recorded with
# imutester-cli, and the polls that reached the host (rows) against those that did not (missing). Figures go to
# docs/protocol.md ("The firmware's figures").
#   firmware/measure-rates.sh [BUILD_DIR] [SECONDS]
# Environment: BAUDS, RATES (the lists to run), EMU_ARGS (more imutester-emu options), COMMANDS
# (sent before RATE, e.g. "PROTO 2;" for protocol v2 frames or "FRESH ON;" for the fresh flags).
# The CPU's idle share is imutester-emu's (cycles the emulated CPU spent in SLEEP).
set -euo pipefail
build="${1:-build}"
seconds="${2:-2}"
bin="$build/bin"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
printf '%-8s %-7s %-6s %-8s %-9s %-22s %s\n' baud poll_hz rows missing rate_hz \
  "I2C per poll (emulated)" "CPU idle"
for baud in ${BAUDS:-115200 250000 500000 1000000}; do
  for rate in ${RATES:-100 150 200 250 300 400 500 600 800 900 1000 1200 1500}; do
    "$bin/imutester-emu" --link "$tmp/board" --speed 0 --baud "$baud" --stats ${EMU_ARGS:-} \
      >"$tmp/emu.out" 2>"$tmp/emu.err" &
    emu=$!
    while [ ! -e "$tmp/board" ]; do
      kill -0 "$emu" 2>/dev/null || { cat "$tmp/emu.err" >&2; exit 1; }
      sleep 0.05
    done
    "$bin/imutester-cli" record --port "$tmp/board" --duration "$seconds" \
      --output "$tmp/run.csv" --format json --commands "${COMMANDS:-}RATE $rate" >"$tmp/summary.json"
    kill -TERM "$emu"
    wait "$emu" || true
    python3 - "$baud" "$rate" "$tmp/summary.json" "$tmp/emu.err" <<'PY'
import json, re, sys
baud, rate, summary, err = sys.argv[1:5]
s = json.load(open(summary))
text = open(err).read()
bus = re.search(r'([0-9.]+) us of bus time per poll', text)
idle = re.search(r'CPU idle ([0-9.]+) %', text)
print(f"{baud:<8} {rate:<7} {s['rows']:<6} {s['missing']:<8} {s['rate_hz']:<9.3f} "
      f"{(bus.group(1) + ' us') if bus else '?':<22} {(idle.group(1) + ' %') if idle else '?'}")
PY
  done
done
