#!/usr/bin/env bash
# ARCHI's reliability runs, beyond the CI suite (which already runs tests/reliability):
#
#   packaging/reliability.sh sanitizers      presets asan (ASan + UBSan) and tsan
#                                            (ThreadSanitizer), both without the GUI
#   packaging/reliability.sh fuzz [SECONDS]  preset fuzz; each libFuzzer target SECONDS (30)
#   packaging/reliability.sh soak [SECONDS]  archi-soak for SECONDS (120), build/reliability
#   packaging/reliability.sh all             sanitizers + fuzz 30 + soak 120, with a summary
#
# Any finding fails the run (exit non-zero). Extra arguments after `sanitizers` go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD

step() { printf '[reliability] %s\n' "$*"; }
die() { printf '[reliability] ERROR: %s\n' "$*" >&2; exit 1; }

export QT_QPA_PLATFORM=${QT_QPA_PLATFORM:-offscreen}

# The sanitizer options are in the test presets (CMakePresets.json). ASan + UBSan run the
# whole suite without the GUI; TSan only the tests with more than one thread or process
# (labels `threads` and `process`): the single-threaded maths has no race for it to find.
build_asan() {
  cmake --preset asan > /dev/null
  cmake --build --preset asan
}
build_tsan() {
  cmake --preset tsan > /dev/null
  cmake --build --preset tsan --target archi_tests_threads archi_tests_process
}
build_fuzz() {
  cmake --preset fuzz > /dev/null
  cmake --build --preset fuzz --target fuzz_config fuzz_command fuzz_gcode
}

sanitizers() {
  step "asan: build, test (AddressSanitizer + UndefinedBehaviorSanitizer, no GUI)"
  build_asan
  ctest --preset asan --output-on-failure --no-tests=error -j2 "$@"   # process tests: RUN_SERIAL
  step "tsan: build, test (ThreadSanitizer, the tests labelled threads and process)"
  build_tsan
  ctest --preset tsan --output-on-failure --no-tests=error -L '^(threads|process)$' "$@"
}

fuzz() {
  local seconds=${1:-30}
  [[ $seconds =~ ^[0-9]+$ ]] || die "fuzz SECONDS must be a whole number, got '$seconds'"
  step "fuzz: build (preset fuzz, clang)"
  build_fuzz
  local failed=0
  for name in config command gcode; do
    local work="$ROOT/build/fuzz/corpus-$name"      # grows; the seeds stay as committed
    local artifacts="$ROOT/build/fuzz/artifacts-$name/"
    mkdir -p "$work" "$artifacts"
    step "fuzz_$name for ${seconds} s (seeds tests/fuzz/corpus/$name)"
    if ! "$ROOT/build/fuzz/bin/fuzz_$name" -max_total_time="$seconds" -print_final_stats=1 \
           -artifact_prefix="$artifacts" "$work" "$ROOT/tests/fuzz/corpus/$name" \
           > "$ROOT/build/fuzz/fuzz_$name.log" 2>&1; then
      tail -n 40 "$ROOT/build/fuzz/fuzz_$name.log" >&2
      step "fuzz_$name FAILED: reproducer in $artifacts"
      failed=1
    else
      grep -E '^stat::number_of_executed_units|^stat::peak_rss' "$ROOT/build/fuzz/fuzz_$name.log" |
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
  fuzz) fuzz "${2:-30}" ;;
  soak) soak "${2:-120}" ;;
  all)
    SUMMARY=()
    rc=0
    timed sanitizers sanitizers || rc=1
    timed fuzz fuzz 30 || rc=1
    timed soak soak 120 || rc=1
    step "summary ($(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg))"
    for line in "${SUMMARY[@]}"; do step "  $line"; done
    exit $rc
    ;;
  *) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
