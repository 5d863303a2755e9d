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
  results+=("$(python3 test/tools/verdicts.py mcap-overhead-row "runs/$run" "$mode" "$t0" "$c0" "$t1" "$c1" "$tck")")
  echo "${results[-1]}"
}
for i in $(seq 1 "$pairs"); do
  fly true "$i"
  fly false "$i"
done
printf '%s\n' "${results[@]}" | python3 test/tools/verdicts.py mcap-overhead-medians "runs/$tag.json"
