#!/usr/bin/env bash
# Ecosystem test 2: edgefly-foxglove-bridge beside a short closed-loop flight (the loopback launch
# file; the bridge joins its discovery server as any extra participant would), read live by
# @foxglove/ws-protocol's own client (foxglove_check.mjs): advertise, subscribe, decode odometry
# and MPC commands, unsubscribe. Then four broken streams (through a test-only proxy) that the same
# check must reject.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
cd "$root"
export PATH="$bin:$PATH"
command -v node >/dev/null || { echo "SKIP: node not found (scripts/setup --tools installs it)"; exit 77; }
[ -d test/ecosystem/node_modules/@foxglove/ws-protocol ] && [ -d test/ecosystem/node_modules/ws ] ||
  { echo "SKIP: test/ecosystem/node_modules incomplete (scripts/setup --tools runs npm ci there)"; exit 77; }
run="it-foxglove-$$"
ds_port=11922
ws_port=18765
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT
timeout 120 edgefly-launch bringup/launch/loopback.launch.yaml --color never \
  --var TRAJECTORY=circle --var DURATION=40 --var RUN_NAME="$run" --var DS_PORT="$ds_port" > "/tmp/$run.launch.log" 2>&1 &
launch=$!
pids+=("$launch")
# The bridge: the same discovery server and transports as the flight's processes.
ROS_DISCOVERY_SERVER="127.0.0.1:$ds_port" FASTRTPS_DEFAULT_PROFILES_FILE="$root/bringup/dds/udp-only.xml" \
  timeout 100 edgefly-foxglove-bridge --config bringup/uav1/foxglove_bridge.yaml --set ws.port="$ws_port" \
  --metrics-port 0 --duration 60 &
pids+=("$!")
url="ws://127.0.0.1:$ws_port"
status=0
node test/ecosystem/foxglove_check.mjs --url "$url" --seconds 5 --wait-s 60 || status=1
for mode in schema-name encoding truncated subscription-id; do
  node test/ecosystem/foxglove_check.mjs --url "$url" --seconds 1 --wait-s 20 --broken "$mode" || status=1
done
# The flight itself must have been good too (its recorder ends the launch).
if ! wait "$launch"; then
  echo "FAIL: the flight failed (log: /tmp/$run.launch.log)"; tail -20 "/tmp/$run.launch.log"; status=1
fi
exit "$status"
