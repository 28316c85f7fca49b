#!/usr/bin/env bash
# Installs what is missing, builds (the "release" preset of CMakePresets.json, into build/) and
# starts IMUTester; on the simulated board when no board is plugged in. Extra arguments go to
# the app.
set -euo pipefail
root="$(cd "$(dirname "$0")" && pwd)"
"$root/scripts/install-deps.sh"
cd "$root"
cmake --preset release >/dev/null
cmake --build --preset release
exec "$root/build/bin/imutester" "$@"
