#!/usr/bin/env bash
# Integration tests of the whole loop over real DDS between separate processes on loopback.
#   closed_loop.sh circle    MPC + robot side fly the circle; RMS error after the ramp-in <= 0.10 m,
#                            complete timing chain, relay NOMINAL throughout
#   closed_loop.sh failsafe  hover at 2 m, then the MPC hangs (SIGSTOP): the relay must go
#                            COAST -> FALLBACK -> LAND and land within 1 m horizontal drift
#   closed_loop.sh robot     the robot side fed by the test-only fake MPC (see the case below)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
mode="${1:?usage: closed_loop.sh circle|failsafe|robot}"
run="it-$mode-$$"
cd "$root"
export PATH="$bin:$PATH"
cleanup() { pkill -CONT -x edgefly-mpc 2>/dev/null || true; }
trap cleanup EXIT
case "$mode" in
  circle)
    timeout 150 edgefly-launch bringup/launch/loopback.launch.yaml --color never \
      --var TRAJECTORY=circle --var DURATION=28 --var RUN_NAME="$run" --var DS_PORT=11911
    python3 test/tools/check_run.py "runs/$run" --rms-max 0.10 --chain-min 0.99 --rtt-p99-max 20 \
      --final-state NOMINAL --states-exclude FALLBACK,LAND
    # Diagnostics are decimated (diagnostics_every 10) unless a solve is not OK or an input was
    # rejected; their cumulative solve counter still accounts for every command that flew.
    python3 - "runs/$run" <<'PY'
import csv, json, sys
run = sys.argv[1]
cmds = list(csv.DictReader(open(f"{run}/command.csv")))
diags = list(csv.DictReader(open(f"{run}/mpc_diagnostics.csv")))
solves = json.load(open(f"{run}/summary.json"))["mpc"]["solves"]
events = sum(1 for r in diags if r["status"] != "0")
ok = len(cmds) > 1000 and len(diags) <= len(cmds) / 8 + events + 5 and len(diags) >= len(cmds) / 12 \
     and abs(solves - len(cmds)) <= 0.02 * len(cmds) + 10
print(f"  {'ok  ' if ok else 'FAIL'} {len(diags)} diagnostics samples ({events} not OK) for {len(cmds)} commands; "
      f"solves from their counters: {solves}")
sys.exit(0 if ok else 1)
PY
    ;;
  failsafe)
    # fallback 3 s, then LAND at 0.5 m/s from 2 m: ~4 s more; 10 s of hover before the fault.
    timeout 150 edgefly-launch bringup/launch/fault.launch.yaml --color never \
      --var TRAJECTORY=hover --var FAULT_AT=10 --var DURATION=24 --var RUN_NAME="$run" --var DS_PORT=11912
    python3 test/tools/check_run.py "runs/$run" --states-include NOMINAL,COAST,FALLBACK,LAND --landed --drift-max 1.0
    ;;
  robot)
    # Robot side alone, fed by the test-only fake MPC: hold 2 m within 5 cm, then the fake MPC falls
    # silent at 14 s: COAST -> FALLBACK -> LAND within the configured times, landing within 1 m drift.
    timeout 150 edgefly-launch bringup/launch/robot-fake-mpc.launch.yaml --color never \
      --var SILENT_AFTER=14 --var DURATION=26 --var RUN_NAME="$run" --var DS_PORT=11913
    python3 test/tools/check_run.py "runs/$run" --states-include NOMINAL,COAST,FALLBACK,LAND --landed --drift-max 1.0
    python3 - "runs/$run" <<'PY'
import csv, sys
run = sys.argv[1]
odom = list(csv.DictReader(open(f"{run}/odometry.csv")))
status = list(csv.DictReader(open(f"{run}/relay_status.csv")))
t_fb = next(float(r["t_s"]) for r in status if r["state"] == "FALLBACK")
# The COAST the fault began with: the episode just before FALLBACK (a host stall can make an earlier,
# brief COAST during the hover; that one is not the fault).
t_coast, prev = None, None
for r in status:
    t, st = float(r["t_s"]), r["state"]
    if t >= t_fb:
        break
    if st == "COAST" and prev != "COAST":
        t_coast = t
    prev = st
if t_coast is None:
    print("  FAIL no COAST before the first FALLBACK")
    sys.exit(1)
t_land = next(float(r["t_s"]) for r in status if r["state"] == "LAND")
t0 = float(odom[0]["t_s"])
hold = [abs(float(r["z_m"]) - 2.0) for r in odom if t0 + 8.0 <= float(r["t_s"]) < t_coast]
worst = max(hold)
ok = worst <= 0.05 and 0.0 < t_fb - t_coast <= 0.6 and 2.5 <= t_land - t_fb <= 3.6
print(f"  {'ok  ' if worst <= 0.05 else 'FAIL'} hover altitude error before the fault: {worst:.4f} m (<= 0.05, {len(hold)} samples)")
print(f"  COAST -> FALLBACK after {t_fb - t_coast:.2f} s (coast_max 0.5 s), FALLBACK -> LAND after {t_land - t_fb:.2f} s (fallback_timeout 3 s)")
sys.exit(0 if ok else 1)
PY
    ;;
  *) echo "closed_loop.sh: unknown mode '$mode'" >&2; exit 2 ;;
esac
