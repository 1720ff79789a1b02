#!/usr/bin/env bash
# ARCHI's reliability runs, beyond the CI suite's optimised build:
#
#   packaging/reliability.sh sanitizers       CI's plan: preset asan (ASan + UBSan) and preset
#                                             tsan (ThreadSanitizer) on the label threads
#   packaging/reliability.sh sanitizers-full  every test without the GUI under ASan + UBSan
#                                             (unit, threads, process, reliability), threads,
#                                             process and reliability under TSan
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
# has no race for TSan to find, so TSan never runs the `unit` label. CI runs ASan + UBSan and
# TSan on the label threads: the protocol's two ends, the core tick by tick (every command,
# stop and fault path of its state machine, streaming, strategy changes) and the planning
# thread, all in one process, where TSan sees both sides of the shared memory (in a real
# process it sees the core's own threads only). The parsers that take outside input are fuzzed
# under ASan + UBSan (`fuzz`). The real processes under ASan (the labels process and
# reliability: faults, bad input, ownership, stopping, a 30 s soak, 111 s and their build about
# 40 s more) and the `unit` label are `sanitizers-full`'s, before a release: CI keeps within
# 25 minutes on a new 2-core machine without them, and runs both labels on the optimised build.
build() {  # build PRESET TARGET...: configures the preset's tree and builds the targets
  local preset=$1; shift
  cmake --preset "$preset" > /dev/null
  cmake --build --preset "$preset" --target "$@"
}

sanitizers() {
  step "asan: build (AddressSanitizer + UndefinedBehaviorSanitizer; label threads)"
  build asan archi_tests_threads
  step "asan: test the label threads"
  ctest --preset asan --output-on-failure --no-tests=error -j2 -L '^threads$' "$@"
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
