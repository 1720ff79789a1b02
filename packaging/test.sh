#!/usr/bin/env bash
# Build ARCHI and run its whole test suite exactly as CI does (.ci/run calls this). The
# quick checks come first so that a broken build or a failing unit test ends the run within
# minutes:
#
#   1. dependencies, layout, layers       packaging/setup-deps.sh, clang-format, lint.sh layers
#   2. build, warnings as errors          CMake preset ci
#   3. unit tests, 2 at a time            ctest labels `unit` and `threads`
#   4. real processes, one at a time      label `process` (core, archi-ctl, fault matrix)
#   5. the console against a real core    label `console`
#   6. Debian packages, soak              cpack, lintian, install and start; archi-soak 60 s
#   7. clang-tidy; fuzzers                libFuzzer 20 s per parser
#   8. sanitizers                         ASan + UBSan on the suite without the GUI
#                                         (UBSan on the product; the test sources at -O1
#                                         with ASan only), TSan on the tests with threads
#                                         or processes (labels `threads` and `process`)
#
# Steps 4–6 spend most of their time waiting on the machine's clock, not computing, so from
# step 4 on clang-tidy and the sanitizer and fuzzer builds run beside them at the lowest CPU
# priority (nice 19: the tests' processes, and the core's SCHED_FIFO loop above all, take the
# CPU whenever they want it); steps 7 and 8 collect them.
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

# background NAME COMMAND...: starts a step at nice 19, its output in build/steps/; collect
# NAME waits for it, shows its output and records it like a step (its time from its start).
declare -A BG_PID=() BG_START=() BG_LOG=()
background() {
  local name=$1; shift
  mkdir -p build/steps
  BG_LOG[$name]=build/steps/$(tr -c 'a-zA-Z0-9\n' - <<<"$name").log
  BG_START[$name]=$SECONDS
  setsid nice -n 19 "$@" > "${BG_LOG[$name]}" 2>&1 &   # its own process group
  BG_PID[$name]=$!
  printf '[test] ---- %s: started beside the next steps (nice 19)\n' "$name"
}
collect() {
  local name=$1 rc=0
  printf '[test] ---- %s: waiting for it\n' "$name"
  wait "${BG_PID[$name]}" || rc=$?
  unset "BG_PID[$name]"
  cat "${BG_LOG[$name]}"
  local took=$((SECONDS - BG_START[$name]))
  SUMMARY+=("$(printf '%-44s %-6s %5d s' "$name" "$([[ $rc == 0 ]] && echo ok || echo FAILED)" "$took")")
  printf '[test] ---- %s: %s in %d s (beside other steps)\n' "$name" "$([[ $rc == 0 ]] && echo ok || echo FAILED)" "$took"
  return $rc
}
# The run's end, failed or not: the summary, and a background step still running is stopped.
stop_background() {
  local pid
  for pid in "${BG_PID[@]}"; do kill -- "-$pid" 2>/dev/null || true; done
}
trap 'summary; stop_background' EXIT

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
  '! ctest --test-dir build/ci -N -LE "^(unit|threads|process|console)$" | grep -E "^ *Test +#"'
background "clang-tidy (shared/*/src, rtcore)" bash packaging/lint.sh tidy build/ci
background "sanitizer and fuzzer builds" bash packaging/reliability.sh build
step "real processes (label process)" run_ctest -L process "$@"
if [[ -n $(ctest --preset ci -N -L console | grep -E '^ *Test +#') ]]; then
  step "console against a real core (label console)" run_ctest -L console "$@"
fi
step "Debian packages (cpack, lintian, install, start)" bash packaging/check-debs.sh build/ci
step "soak: 60 s against a real core" build/ci/bin/archi-soak --seconds 60
collect "clang-tidy (shared/*/src, rtcore)"
collect "sanitizer and fuzzer builds"
step "fuzz: command, G-code, configuration (20 s each)" bash packaging/reliability.sh fuzz 20
step "sanitizers: ASan + UBSan, TSan" bash packaging/reliability.sh sanitizers "$@"
