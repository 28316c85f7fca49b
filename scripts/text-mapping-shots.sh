#!/bin/sh
# Screenshots of issue 23's fixes (a header-less text file timed and named, the mapping dialog's
# time kind, the unit banner, the topic picker's units): runs tst_text_mapping under Xvfb at
# 1600x1000 and at 1280x800 with IMUTESTER_SHOT_DIR set; each picture is the screen as
# ImageMagick's import sees it, taken by the test at its steps.
# Usage: scripts/text-mapping-shots.sh [OUTPUT_DIR]   (default build/shots/textmap)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/build/shots/textmap}
suite=$root/build/tests/tst_text_mapping
[ -x "$suite" ] || { echo "text-mapping-shots.sh: build tst_text_mapping first" >&2; exit 1; }
for size in 1600x1000 1280x800; do
  mkdir -p "$out/$size"
  IMUTESTER_SHOT_DIR="$out/$size" QT_QPA_PLATFORM=xcb \
    xvfb-run -a -s "-screen 0 ${size}x24" "$suite" >"$out/$size/suite.log" 2>&1 ||
    { echo "text-mapping-shots.sh: the suite failed at $size (see $out/$size/suite.log)" >&2; exit 1; }
done
echo "text-mapping-shots.sh: wrote $out"
