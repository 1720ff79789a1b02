#!/usr/bin/env bash
# Build ARCHI and run its whole test suite exactly as CI does (.ci/run calls
# this): dependencies, then the `ci` CMake preset (warnings are errors),
# build, ctest, the Debian packages, the fuzzers, the soak run, then the suite without the GUI
# again under AddressSanitizer + UBSan and under ThreadSanitizer. Run from anywhere:
#
#   ./packaging/test.sh
#
# Extra arguments go to ctest, e.g. `./packaging/test.sh -R kinematics`.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '[test] %s\n' "$*"; }

bash packaging/setup-deps.sh
[[ -f CMakePresets.json ]] || { echo "[test] ERROR: no CMakePresets.json in $PWD" >&2; exit 1; }

# No display on CI or over ssh; the ctest preset sets this too, but test
# binaries run by hand from this shell should behave the same.
export QT_QPA_PLATFORM=${QT_QPA_PLATFORM:-offscreen}

step "configure (preset ci)"
cmake --preset ci
step "build (preset ci)"
cmake --build --preset ci
step "test (preset ci)"
ctest --preset ci --output-on-failure --no-tests=error "$@"

step "Debian packages (cpack, lintian, install and start)"
bash packaging/check-debs.sh build/ci

step "fuzz: the command, G-code and configuration parsers, 30 s each (libFuzzer)"
bash packaging/reliability.sh fuzz 30
step "soak: 120 s of programs, moves, strategy changes and e-stops against a real core"
build/ci/bin/archi-soak --seconds 120
step "sanitizers: the suite without the GUI under ASan + UBSan and under TSan"
bash packaging/reliability.sh sanitizers "$@"
