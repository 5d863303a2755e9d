#!/usr/bin/env bash
# What flight.mcap costs: alternating loopback flights with the recorder's MCAP file on and off
# (bringup/launch/loopback.launch.yaml, RECORDER_EXTRA=mcap.enabled=true|false), same trajectory
# and duration, in one window. Per flight: the loop's RTT median and the MPC process's CPU (the
# recorder's summary.json), and the recorder process's own CPU (utime + stime from /proc over the
# flight). Prints each flight and the medians per mode; writes mcap_overhead.json beside the runs.
#   test/ecosystem/mcap_overhead.sh [--pairs 3] [--duration 20]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
pairs=3 duration=20
while [ $# -gt 0 ]; do
  case "$1" in
    --pairs) pairs="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "mcap_overhead: unknown option '$1'" >&2; exit 2 ;;
  esac
done
cd "$root"
export PATH="$bin:$PATH" EDGEFLY_DDS_INTERFACES="${EDGEFLY_DDS_INTERFACES-127.0.0.1}"
tag="mcap-overhead-$(date +%Y%m%d-%H%M%S)"
tck=$(getconf CLK_TCK)
results=()
fly() {  # fly MODE INDEX
  local mode=$1 i=$2 run="$tag-$1-$2" pid="" t0="" c0="" t1="" c1=""
  edgefly-launch bringup/launch/loopback.launch.yaml --color never --var TRAJECTORY=helix --var DURATION="$duration" \
    --var RUN_NAME="$run" --var DS_PORT=11923 --var RECORDER_EXTRA="mcap.enabled=$mode" > "/tmp/$run.log" 2>&1 &
  local launch=$!
  # The recorder's CPU from its first second to its last one (it ends the flight).
  while kill -0 "$launch" 2>/dev/null; do
    if [ -z "$pid" ]; then pid=$(pgrep -n -f -- "edgefly-recorder --config" || true); fi
    if [ -n "$pid" ] && [ -r "/proc/$pid/stat" ]; then
      local now cpu
      now=$(date +%s.%N)
      cpu=$(awk '{print $14 + $15}' "/proc/$pid/stat" 2>/dev/null || true)
      if [ -n "$cpu" ]; then
        if [ -z "$t0" ]; then t0=$now c0=$cpu; fi
        t1=$now c1=$cpu
      fi
    fi
    sleep 1
  done
  wait "$launch" || { echo "flight $run failed (log /tmp/$run.log)" >&2; exit 1; }
  results+=("$(python3 - "runs/$run" "$mode" "$t0" "$c0" "$t1" "$c1" "$tck" <<'PY'
import json, os, sys
run, mode, t0, c0, t1, c1, tck = sys.argv[1:]
s = json.load(open(f"{run}/summary.json"))
rec = 100.0 * (float(c1) - float(c0)) / float(tck) / (float(t1) - float(t0))
mcap = os.path.getsize(f"{run}/flight.mcap") if os.path.exists(f"{run}/flight.mcap") else 0
print(json.dumps({"run": run, "mcap": mode == "true", "rtt_median_ms": s["timing"]["rtt_ms"]["median"],
                  "rtt_p99_ms": s["timing"]["rtt_ms"]["p99"], "mpc_cpu_pct": s["cpu"]["edgefly-mpc"]["total_pct"],
                  "recorder_cpu_pct": rec, "mcap_bytes": mcap, "duration_s": s["duration_s"],
                  "host_cpu_pct": s["cpu"]["host"]["total_pct"], "loadavg_1min": float(open("/proc/loadavg").read().split()[0])}))
PY
)")
  echo "${results[-1]}"
}
for i in $(seq 1 "$pairs"); do
  fly true "$i"
  fly false "$i"
done
printf '%s\n' "${results[@]}" | python3 -c '
import json, statistics, sys
rows = [json.loads(l) for l in sys.stdin if l.strip()]
med = {}
for on in (True, False):
    r = [x for x in rows if x["mcap"] == on]
    m = {k: statistics.median(x[k] for x in r) for k in ("rtt_median_ms", "rtt_p99_ms", "mpc_cpu_pct", "recorder_cpu_pct", "mcap_bytes")}
    m["flights"] = len(r)
    med["on" if on else "off"] = m
json.dump({"flights": rows, "median": med}, open(sys.argv[1], "w"), indent=2)
print("medians over %d alternating pairs (%s):" % (med["on"]["flights"], sys.argv[1]))
print("  %-10s %14s %11s %10s %15s %15s" % ("", "RTT median ms", "RTT p99 ms", "MPC CPU %", "recorder CPU %", "flight.mcap MB"))
for k in ("on", "off"):
    x = med[k]
    print("  mcap %-5s %14.3f %11.3f %10.2f %15.2f %15.2f" % (k, x["rtt_median_ms"], x["rtt_p99_ms"], x["mpc_cpu_pct"], x["recorder_cpu_pct"], x["mcap_bytes"] / 1e6))
' "runs/$tag.json"
