#!/usr/bin/env bash
# The console's CPU use measured from outside the process: starts COMMAND (a console that
# follows moves, e.g. archi-console-bench --follow-moves 60), lets it warm up, then reads
# utime + stime of its process from /proc/PID/stat at the start and end of the window.
#
#   tests/bench/console_cpu.sh [--warmup S] [--seconds S] -- COMMAND [ARGS...]
#
# Prints "cpu: P % of one core (U s user+system over W s)" and the command's standard output;
# its standard error (the core's log) goes to $CONSOLE_CPU_LOG (default /dev/null).
# QT_QPA_PLATFORM defaults to offscreen (the tests' platform); run it under xvfb-run for an
# X server's cost as well.
set -euo pipefail
warmup=10
seconds=30
while [[ $# -gt 0 ]]; do
  case $1 in
    --warmup) warmup=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "console_cpu.sh: unknown option $1 (give --warmup S, --seconds S, -- COMMAND)" >&2; exit 2 ;;
  esac
done
[[ $# -gt 0 ]] || { echo "console_cpu.sh: no command after --" >&2; exit 2; }
export QT_QPA_PLATFORM=${QT_QPA_PLATFORM:-offscreen}

"$@" 2>"${CONSOLE_CPU_LOG:-/dev/null}" &
pid=$!
trap 'kill "$pid" 2>/dev/null || true' EXIT
ticks() {  # utime + stime (fields 14, 15; the command name in field 2 may hold spaces)
  local stat
  stat=$(<"/proc/$pid/stat")
  stat=${stat##*) }
  read -r -a f <<<"$stat"
  echo $((f[11] + f[12]))
}
sleep "$warmup"
kill -0 "$pid" 2>/dev/null || { echo "console_cpu.sh: the command ended during the warm-up" >&2; exit 1; }
t0=$(ticks)
w0=$(date +%s.%N)
sleep "$seconds"
kill -0 "$pid" 2>/dev/null || { echo "console_cpu.sh: the command ended before the window did" >&2; exit 1; }
t1=$(ticks)
w1=$(date +%s.%N)
hz=$(getconf CLK_TCK)
awk -v a="$t0" -v b="$t1" -v hz="$hz" -v w0="$w0" -v w1="$w1" 'BEGIN {
  cpu = (b - a) / hz; wall = w1 - w0;
  printf "cpu: %.1f %% of one core (%.2f s user+system over %.1f s)\n", 100 * cpu / wall, cpu, wall }'
wait "$pid" || true
trap - EXIT
