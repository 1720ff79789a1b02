#!/usr/bin/env bash
# ARCHI's reliability runs, beyond the CI suite's optimised build:
#
#   packaging/reliability.sh sanitizers       CI's plan: preset asan (ASan + UBSan) on the
#                                             labels threads and reliability, preset tsan
#                                             (ThreadSanitizer) on the label threads
#   packaging/reliability.sh sanitizers-full  every test without the GUI under ASan + UBSan
#                                             (unit too), threads, process and reliability
#                                             under TSan
#   packaging/reliability.sh fuzz [SECONDS]   each libFuzzer target for SECONDS (30), side by
#                                             side, built in the asan tree (clang)
#   packaging/reliability.sh soak [SECONDS]   archi-soak for SECONDS (120), build/reliability
#   packaging/reliability.sh all              sanitizers-full + fuzz 30 + soak 120, a summary
#
# Any finding fails the run (exit non-zero). Extra arguments after `sanitizers` go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD

step() { printf '[reliability] %s\n' "$*"; }
die() { printf '[reliability] ERROR: %s\n' "$*" >&2; exit 1; }

export QT_QPA_PLATFORM=${QT_QPA_PLATFORM:-offscreen}

# The sanitizer options are in the test presets (CMakePresets.json). The single-threaded maths
# has no race for TSan to find, so TSan never runs the `unit` label. CI runs ASan + UBSan on the
# labels threads (the protocol, the core tick by tick, the planning thread) and reliability
# (real processes: faults, bad input, ownership, stopping, strategy changes, a 30 s soak of
# random programs, moves and e-stops), where the product's code meets what it does not expect,
# and TSan on threads: the threads a core runs (loop, planner, main) and the protocol's two
# ends are all in one process there, where TSan sees both sides. In a real process TSan sees
# the core's own threads only, never the other end of the shared memory, and that run took
# 3 of CI's minutes with its build.
# The `unit` label (the maths and parsers one call at a time; the parsers are fuzzed under ASan
# too) took 4 of CI's 58 minutes under ASan, its build as long again, and the `process` label
# runs the core on ordinary paths (14 minutes under both): `sanitizers-full` runs them all,
# before a release.
build() {  # build PRESET TARGET...: configures the preset's tree and builds the targets
  local preset=$1; shift
  cmake --preset "$preset" > /dev/null
  cmake --build --preset "$preset" --target "$@"
}

sanitizers() {
  step "asan: build (AddressSanitizer + UndefinedBehaviorSanitizer; labels threads, reliability)"
  build asan archi_tests_threads archi_tests_reliability
  step "asan: test the label threads, then reliability (preset asan-realtime)"
  ctest --preset asan --output-on-failure --no-tests=error -j2 -L '^threads$' "$@"
  ctest --preset asan-realtime --output-on-failure --no-tests=error -L '^reliability$' "$@"
  step "tsan: build (ThreadSanitizer; label threads)"
  build tsan archi_tests_threads
  step "tsan: test the label threads"
  ctest --preset tsan --output-on-failure --no-tests=error -j2 -L '^threads$' "$@"
}

sanitizers_full() {
  step "asan: build, test (AddressSanitizer + UndefinedBehaviorSanitizer, no GUI)"
  build asan all
  ctest --preset asan --output-on-failure --no-tests=error -j2 -L '^(unit|threads)$' "$@"
  ctest --preset asan-realtime --output-on-failure --no-tests=error -L '^(process|reliability)$' "$@"
  step "tsan: build, test (ThreadSanitizer, the labels threads, process and reliability)"
  build tsan archi_tests_threads archi_tests_process archi_tests_reliability
  ctest --preset tsan --output-on-failure --no-tests=error -L '^(threads|process|reliability)$' "$@"
}

fuzz() {
  local seconds=${1:-30}
  [[ $seconds =~ ^[0-9]+$ ]] || die "fuzz SECONDS must be a whole number, got '$seconds'"
  step "fuzz: build (preset asan: clang, ASan + UBSan, the parsers instrumented for libFuzzer)"
  build asan fuzz_config fuzz_command fuzz_gcode
  # The three run side by side (each is one process), so the step takes SECONDS, not 3×.
  local names=(config command gcode) name pids=() out="$ROOT/build/asan/fuzz"
  for name in "${names[@]}"; do
    local work="$out/corpus-$name"      # grows; the seeds stay as committed
    mkdir -p "$work" "$out/artifacts-$name/"
    step "fuzz_$name for ${seconds} s (seeds tests/fuzz/corpus/$name)"
    "$ROOT/build/asan/bin/fuzz_$name" -max_total_time="$seconds" -print_final_stats=1 \
      -artifact_prefix="$out/artifacts-$name/" "$work" "$ROOT/tests/fuzz/corpus/$name" \
      > "$out/fuzz_$name.log" 2>&1 &
    pids+=($!)
  done
  local failed=0 i
  for i in "${!names[@]}"; do
    name=${names[i]}
    if ! wait "${pids[i]}"; then
      tail -n 40 "$out/fuzz_$name.log" >&2
      step "fuzz_$name FAILED: reproducer in $out/artifacts-$name/"
      failed=1
    else
      grep -E '^stat::number_of_executed_units|^stat::peak_rss' "$out/fuzz_$name.log" |
        sed "s/^/[reliability]   fuzz_$name /" || true
    fi
  done
  return $failed
}

soak() {
  local seconds=${1:-120}
  step "soak: build archi-soak (build/reliability)"
  cmake -S "$ROOT" -B "$ROOT/build/reliability" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DARCHI_WERROR=ON -DARCHI_BUILD_CONSOLE=OFF > /dev/null
  cmake --build "$ROOT/build/reliability" -j2 --target archi-soak archi-rtcore
  step "soak for ${seconds} s"
  "$ROOT/build/reliability/bin/archi-soak" --seconds "$seconds"
}

timed() {  # timed NAME COMMAND...: runs it, records "NAME ok|FAILED in Ns"
  local name=$1; shift
  local start=$SECONDS rc=0
  "$@" || rc=$?
  SUMMARY+=("$(printf '%-12s %-6s %5d s' "$name" "$([[ $rc == 0 ]] && echo ok || echo FAILED)" $((SECONDS - start)))")
  return $rc
}

case ${1:-} in
  sanitizers) shift; sanitizers "$@" ;;
  sanitizers-full) shift; sanitizers_full "$@" ;;
  fuzz) fuzz "${2:-30}" ;;
  soak) soak "${2:-120}" ;;
  all)
    SUMMARY=()
    rc=0
    timed sanitizers sanitizers_full || rc=1
    timed fuzz fuzz 30 || rc=1
    timed soak soak 120 || rc=1
    step "summary ($(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg))"
    for line in "${SUMMARY[@]}"; do step "  $line"; done
    exit $rc
    ;;
  *) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
