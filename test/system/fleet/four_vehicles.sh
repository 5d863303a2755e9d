#!/usr/bin/env bash
# System test (issue: fleet): four vehicles fly at once. scripts/fleet-launch generates the launch
# file (discovery server, edgefly-fleet-sim with 4 vehicles + relays + references on the robot side,
# edgefly-mpc-fleet with their 4 NMPCs on the edge side, closed over real DDS on loopback);
# edgefly-launch runs it for 25 s. Asserts, for every vehicle uav1..uav4 (its summary.json): the
# vehicle flew its MPC's plans throughout (final state NOMINAL, never FALLBACK or LAND, no gap
# between accepted commands over 200 ms), RMS error after the ramp-in <= 0.10 m, a complete timing
# chain, >= 1000 accepted commands, and four distinct altitudes. A COAST (the relay playing the plan
# it holds, no fresh command for 50 ms) is allowed within that gap: a clean-clone CI run saw all four
# vehicles COAST at one moment, a stall of the whole VM (docs/fleet.md).
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
ds_port="${FLEET_DS_PORT:-11932}"
run="fleet-four-$$"
cd "$root"
export PATH="$bin:$PATH"
if ss -ltnuH 2>/dev/null | awk '{print $5}' | grep -q ":${ds_port}\$"; then
  echo "four_vehicles: port $ds_port in use (set FLEET_DS_PORT)"; exit 1
fi
launch="$(mktemp -d)/fleet4.launch.yaml"
python3 scripts/fleet-launch --vehicles 4 --ds-port "$ds_port" --workers 2 -o "$launch"
timeout 100 edgefly-launch "$launch" --color never --var DURATION=25 --var RUN_NAME="$run"
failed=0
for k in 1 2 3 4; do
  echo "uav$k:"
  python3 test/tools/check_run.py "runs/$run/uav$k" --rms-max 0.10 --chain-min 0.99 \
    --final-state NOMINAL --states-exclude FALLBACK,LAND --gap-max-ms 200 --min-commands 1000 || failed=1
done
# The fleet really is four different vehicles: four altitudes (0.25 m apart by default).
python3 - "runs/$run" <<'PY' || failed=1
import json, sys
s = [json.load(open(f"{sys.argv[1]}/uav{k}/summary.json")) for k in range(1, 5)]
alts = [v["layout"]["altitude_m"] for v in s]
gaps = [round(v["relay"]["max_command_gap_ms"], 1) for v in s]
ok_alt = len(set(round(a, 3) for a in alts)) == 4
print(f"  {'ok  ' if ok_alt else 'FAIL'} distinct altitudes: {alts}")
print(f"  note longest gap between accepted commands [ms]: {gaps}")
sys.exit(0 if ok_alt else 1)
PY
exit $failed
