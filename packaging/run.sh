#!/usr/bin/env bash
# Build the developer configuration and start ARCHI: the console if it has
# been built, otherwise the headless simulator on the reference move.
#
#   ./packaging/run.sh [program arguments...]
#
# The program runs in the caller's directory, so relative paths in the
# arguments mean what the caller expects.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

bash "$root/packaging/setup-deps.sh"
(
  cd "$root"
  cmake --preset dev
  cmake --build --preset dev
)

console=$root/build/dev/bin/archi-console
if [[ -x $console ]]; then
  exec "$console" "$@"
fi
exec "$root/build/dev/bin/archi-sim" --move paper --strategy all "$@"
