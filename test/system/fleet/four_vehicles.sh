#!/usr/bin/env bash
# System test (issue: fleet): four vehicles fly at once. scripts/fleet-launch generates the launch
# file (discovery server, edgefly-fleet-sim with 4 vehicles + relays + references on the robot side,
# edgefly-mpc-fleet with their 4 NMPCs on the edge side, closed over real DDS on loopback);
# edgefly-launch runs it for 25 s. Asserts, for every vehicle uav1..uav4 (its summary.json): the
# vehicle flew its MPC's plans throughout (final state NOMINAL, never FALLBACK or LAND, no gap
# between accepted commands over 200 ms), RMS error after the ramp-in <= 0.10 m, a complete timing
# chain, >= 1000 accepted commands, four distinct altitudes, and every vehicle's MPC predicting with
# its relay's feedback (the status: what the vehicle flew) in >= 90 % of its solves. A COAST (the
# relay playing the plan it holds, no fresh command for 50 ms) is allowed within that gap: a clean-clone CI run saw all four
# vehicles COAST at one moment, a stall of the whole VM (docs/fleet.md); a gap over 200 ms is judged
# against the host-stall monitor (STALL, exit 3, when a measured stall explains it).
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
ds_port="${FLEET_DS_PORT:-11932}"
run="fleet-four-$$"
cd "$root"
export PATH="$bin:$PATH"
# shellcheck source=test/tools/verdict.sh
source test/tools/verdict.sh
if ss -ltnuH 2>/dev/null | awk '{print $5}' | grep -q ":${ds_port}\$"; then
  echo "four_vehicles: port $ds_port in use (set FLEET_DS_PORT)"; exit 1
fi
launch="$(mktemp -d)/fleet4.launch.yaml"
python3 scripts/fleet-launch --vehicles 4 --ds-port "$ds_port" --workers 2 -o "$launch"
run_or_fail edgefly-launch timeout 100 edgefly-launch "$launch" --color never --var DURATION=25 --var RUN_NAME="$run"
# Every vehicle's checks (check_run.py), then four distinct altitudes; exit 0 / 1 / 3 (STALL).
exec python3 test/tools/check_fleet.py "runs/$run" --vehicles 4 --relay-feedback --rms-max 0.10 --chain-min 0.99 \
  --final-state NOMINAL --states-exclude FALLBACK,LAND --gap-max-ms 200 --min-commands 1000
