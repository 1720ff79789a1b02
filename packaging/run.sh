#!/usr/bin/env bash
# Set up, build and start ARCHI: the operator console, which starts a core with the simulated
# plant when none runs and stops it on exit.
#
#   ./packaging/run.sh [console arguments...]
#
# Without a display (ssh, CI) the console cannot open a window: the script then runs the
# paper's move in the console under a virtual X server, saves a screenshot and says where.
# The program runs in the caller's directory, so relative paths in the arguments hold.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

bash "$root/packaging/setup-deps.sh"
(
  cd "$root"
  cmake --preset dev
  cmake --build --preset dev
)

console=$root/build/dev/bin/archi-console
if [[ -n ${DISPLAY:-} || -n ${WAYLAND_DISPLAY:-} ]]; then
  exec "$console" "$@"
fi
shot=$root/build/dev/console-demo.png
echo "[run] no display: running the paper's move in the console under Xvfb; screenshot: $shot"
xvfb-run -a -s "-screen 0 1600x1000x24" "$console" --demo --screenshot "$shot" "$@"
"$root/build/dev/bin/archi-sim" --move paper --strategy all
echo "[run] screenshot of the console after the paper's move: $shot"
