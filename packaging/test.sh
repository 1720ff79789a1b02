#!/usr/bin/env bash
# Build ARCHI and run its whole test suite exactly as CI does (.ci/run calls this). The
# quick checks come first so that a broken build or a failing unit test ends the run within
# minutes:
#
#   1. dependencies, layout, layers       packaging/setup-deps.sh, clang-format, lint.sh layers
#   2. build, warnings as errors          CMake preset ci (clang)
#   3. unit tests, 2 at a time; tidy     ctest labels `unit` and `threads`; clang-tidy
#   4. real processes, one at a time      labels `process` and `reliability` (core, archi-ctl,
#                                         fault matrix); the 30 s soak of `reliability` is for
#                                         ASan (sanitizers-full), step 6 soaks this build
#   5. the console against a real core    label `console`
#   6. Debian packages, soak              cpack, lintian, install and start; archi-soak 60 s
#   7. fuzzers                            libFuzzer, the three parsers side by side for 20 s,
#                                         built in the asan tree that step 8 completes
#   8. sanitizers                         ASan + UBSan (UBSan on the product; the test sources
#                                         at -O1 with ASan only), then TSan, on the label
#                                         threads; the real processes under ASan are
#                                         `packaging/reliability.sh sanitizers-full`'s
#
# Nothing builds beside the steps that run the core: on these virtual machines a compiler at
# nice 19 still costs the SCHED_FIFO loop grid instants (a recording test counted 6,970 ticks
# in 4 s, not 8,000, with the sanitizer builds beside it).
#
# Each step prints how long it took, and a summary closes the run, failed or not.
#
#   ./packaging/test.sh               everything
#   ./packaging/test.sh -R kinematics extra arguments go to every ctest call
set -euo pipefail
cd "$(dirname "$0")/.."

# No display on CI or over ssh; the ctest presets set this too, but test binaries run by
# hand from this shell should behave the same.
export QT_QPA_PLATFORM=${QT_QPA_PLATFORM:-offscreen}

SUMMARY=()
RUN_START=$SECONDS
summary() {
  local rc=$?
  printf '[test] summary (%d cores, load %s), %d s in all:\n' "$(nproc)" \
    "$(cut -d' ' -f1-3 /proc/loadavg)" $((SECONDS - RUN_START))
  local line
  for line in "${SUMMARY[@]}"; do printf '[test]   %s\n' "$line"; done
  (( rc == 0 )) || printf '[test] FAILED (exit %d)\n' "$rc"
}

# step NAME COMMAND...: runs one step, timed; a failure ends the run.
step() {
  local name=$1; shift
  local start=$SECONDS rc=0
  printf '[test] ---- %s\n' "$name"
  "$@" || rc=$?
  SUMMARY+=("$(printf '%-44s %-6s %5d s' "$name" "$([[ $rc == 0 ]] && echo ok || echo FAILED)" $((SECONDS - start)))")
  printf '[test] ---- %s: %s in %d s\n' "$name" "$([[ $rc == 0 ]] && echo ok || echo FAILED)" $((SECONDS - start))
  return $rc
}

trap summary EXIT

configure_and_build() {
  [[ -f CMakePresets.json ]] || { echo "[test] ERROR: no CMakePresets.json in $PWD" >&2; return 1; }
  cmake --preset ci && cmake --build --preset ci
}
run_ctest() { ctest --preset ci --output-on-failure --no-tests=error "$@"; }

step "dependencies (apt, Qwt)" bash packaging/setup-deps.sh
step "layout (clang-format)" bash packaging/lint.sh format
step "layers (shared/ includes what it links)" bash packaging/lint.sh layers
step "build (preset ci, warnings as errors)" configure_and_build
step "unit tests (labels unit, threads)" run_ctest -L '^(unit|threads)$' -j2 "$@"
step "every test has a label" bash -c \
  '! ctest --test-dir build/ci -N -LE "^(unit|threads|process|reliability|console)$" | grep -E "^ *Test +#"'
step "clang-tidy (shared/*/src, rtcore)" bash packaging/lint.sh tidy build/ci
step "real processes (labels process, reliability)" run_ctest -L '^(process|reliability)$' \
  -E '^Soak\.ThirtySecondsUnderTheSanitizer$' "$@"
if [[ -n $(ctest --preset ci -N -L console | grep -E '^ *Test +#') ]]; then
  step "console against a real core (label console)" run_ctest -L console "$@"
fi
step "Debian packages (cpack, lintian, install, start)" bash packaging/check-debs.sh build/ci
step "soak: 60 s against a real core" build/ci/bin/archi-soak --seconds 60
step "fuzz: command, G-code, configuration (20 s each)" bash packaging/reliability.sh fuzz 20
step "sanitizers: ASan + UBSan, TSan" bash packaging/reliability.sh sanitizers "$@"
