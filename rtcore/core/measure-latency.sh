#!/usr/bin/env bash
# Wake-up latency of archi-rtcore against cyclictest (Debian rt-tests) on this machine, at the
# same SCHED_FIFO priority and the same 500 µs interval, one after the other for SECONDS
# each; then what a client sees over the core's run: command round trips (archi-ctl ping)
# and telemetry delivered against produced (archi-ctl record, reading at 50 Hz).
#
#   rtcore/core/measure-latency.sh [SECONDS] [PRIORITY]     (default 60 s, priority 80)
#
# Run as root (SCHED_FIFO, mlockall). ARCHI_BINARY_DIR selects the build (default build/rtcore).
set -euo pipefail
seconds=${1:-60}
priority=${2:-80}
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${ARCHI_BINARY_DIR:-$root/build/rtcore}/bin
command -v cyclictest >/dev/null || { echo "cyclictest not found: apt-get install rt-tests" >&2; exit 1; }
[[ -x $bin/archi-rtcore && -x $bin/archi-ctl ]] || { echo "build archi-rtcore and archi-ctl in $bin first" >&2; exit 1; }
(( seconds >= 10 )) || { echo "SECONDS must be at least 10" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shm=archi-measure-$$

echo "cyclictest: priority $priority, 500 us, ${seconds} s ..."
cyclictest --mlockall --priority="$priority" --interval=500 --duration="${seconds}s" \
  --histogram=1000 --quiet >"$work/cyclictest.txt"

echo "archi-rtcore: priority $priority, ${seconds} s, simulated plant, a client reading telemetry ..."
"$bin/archi-rtcore" --shm-name "$shm" --priority "$priority" --duration "$seconds" \
  --stats-json "$work/core.json" 2>"$work/core.log" &
core=$!
for _ in $(seq 100); do "$bin/archi-ctl" --shm-name "$shm" status >/dev/null 2>&1 && break; sleep 0.05; done
record_s=$((seconds - 4))
"$bin/archi-ctl" --shm-name "$shm" record --seconds "$record_s" --csv "$work/telemetry.csv" >"$work/record.txt" &
recorder=$!
"$bin/archi-ctl" --shm-name "$shm" enable >/dev/null
pings=$(( (seconds - 6) * 250 ))
echo -n "at normal priority (a console): " >"$work/ping.txt"
"$bin/archi-ctl" --shm-name "$shm" ping --count "$pings" >>"$work/ping.txt"
echo -n "at SCHED_FIFO $((priority - 1)) (the core's side alone): " >>"$work/ping.txt"
chrt -f $((priority - 1)) "$bin/archi-ctl" --shm-name "$shm" ping --count "$pings" >>"$work/ping.txt"
wait "$recorder"
wait "$core"

python3 - "$work/cyclictest.txt" "$work/core.json" <<'PY'
import json, sys
bins, overflow = {}, 0
for line in open(sys.argv[1]):
    parts = line.split()
    if len(parts) == 2 and parts[0].isdigit():
        bins[int(parts[0])] = bins.get(int(parts[0]), 0) + int(parts[1])
    elif line.startswith("# Histogram Overflows"):
        overflow = sum(int(x) for x in line.split(":")[1].split())
    elif line.startswith("# Max Latencies"):
        cmax = max(int(x) for x in line.split(":")[1].split())
n = sum(bins.values()) + overflow
def pct(p):
    rank, c = max(1, int(p * n)), 0
    for b in sorted(bins):
        c += bins[b]
        if c >= rank:
            return min(b + 1, cmax)
    return 1001.0  # in the overflow bin: at least 1 ms
cyc = {"p50": pct(0.5), "p99": pct(0.99), "p99.9": pct(0.999), "max": cmax}
core = json.load(open(sys.argv[2]))
w = core["wake_latency"]
arc = {"p50": w["p50_us"], "p99": w["p99_us"], "p99.9": w["p999_us"], "max": w["max_us"]}
def show(v):
    return ">1000" if v > 1000 else f"{v:.1f}"
print(f"\nwake-up latency (us)   {'cyclictest':>11} {'archi-rtcore':>13} {'ratio':>7}")
for k in ("p50", "p99", "p99.9", "max"):
    ratio = arc[k] / cyc[k] if cyc[k] else float("nan")
    if k == "max":
        print(f"  {k:<20} {cyc[k]:>11.1f} {arc[k]:>13.1f} {ratio:>7.2f}")
    else:
        print(f"  {k:<20} {show(cyc[k]):>11} {show(arc[k]):>13} {ratio:>7.2f}")
print(f"  samples              {n:>11} {core['ticks']:>13}")
print(f"  past 1 ms            {overflow:>11} {dict(core['wake_latency_histogram_us']).get(1000, 0):>13}")
c = core["compute"]
print(f"archi-rtcore compute (us): p50 {c['p50_us']} p99 {c['p99_us']} p99.9 {c['p999_us']} max {c['max_us']:.1f}; "
      f"overruns {core['overruns']} of {core['ticks']} ticks; {core['realtime_text']}")
PY
cat "$work/ping.txt" "$work/record.txt"
