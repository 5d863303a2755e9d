#!/usr/bin/env bash
# Integration tests of the whole loop over real DDS between separate processes on loopback.
#   closed_loop.sh circle    MPC + robot side fly the circle; RMS error after the ramp-in <= 0.10 m,
#                            complete timing chain, RTT p99 <= 20 ms, relay NOMINAL throughout, and
#                            the MPC's diagnostics decimated (every 10th solve) with every solve counted,
#                            and the relay's status taken by the MPC as what the vehicle flew
#   closed_loop.sh failsafe  hover at 2 m, then this flight's MPC hangs (SIGSTOP, by pid): from the
#                            fault's own stamp the relay must go COAST -> FALLBACK -> LAND, in that order,
#                            each within its configured time (failsafe.* of bringup/uav1/command_relay.yaml),
#                            and land within 1 m horizontal drift
#   closed_loop.sh robot     the robot side fed by the test-only fake MPC (see the case below)
# Verdicts by test/tools/check_run.py; exit 0 pass, 1 FAIL, 3 STALL (test/tools/timed_test.py).
# EDGEFLY_CHECK_ARGS: extra check_run.py flags, to see a verdict fail on purpose (e.g. "--rtt-p99-max 0.3").
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
mode="${1:?usage: closed_loop.sh circle|failsafe|robot}"
run="it-$mode-$$"
cd "$root"
export PATH="$bin:$PATH" EDGEFLY_BIN="$bin"
# shellcheck source=test/tools/verdict.sh
source test/tools/verdict.sh
# The relay publishes its status every tick in the failsafe flights, so each transition is seen within 10 ms.
status_hz=100
case "$mode" in
  circle)
    run_or_fail edgefly-launch timeout 150 edgefly-launch bringup/launch/loopback.launch.yaml --color never \
      --var TRAJECTORY=circle --var DURATION=28 --var RUN_NAME="$run" --var DS_PORT=11911
    # The relay's applied-input feedback reached the MPC over DDS (its last log line).
    python3 test/tools/verdicts.py mpc-feedback "runs/$run/logs/mpc.log" || exit 1
    exec python3 test/tools/check_run.py "runs/$run" --rms-max 0.10 --chain-min 0.99 --rtt-p99-max 20 \
      --final-state NOMINAL --states-exclude FALLBACK,LAND --diagnostics-every 10 ${EDGEFLY_CHECK_ARGS:-}
    ;;
  failsafe)
    # fallback 3 s, then LAND at 0.5 m/s from 2 m: ~4 s more; 10 s of hover before the fault.
    run_or_fail edgefly-launch timeout 150 edgefly-launch bringup/launch/fault.launch.yaml --color never \
      --var TRAJECTORY=hover --var FAULT_AT=10 --var DURATION=24 --var RUN_NAME="$run" --var DS_PORT=11912 \
      --var STATUS_RATE_HZ=$status_hz
    exec python3 test/tools/check_run.py "runs/$run" --states-include NOMINAL,COAST,FALLBACK,LAND --landed \
      --drift-max 1.0 --failsafe --fault-log "runs/$run/logs/fault.log" \
      --relay-config bringup/uav1/command_relay.yaml --relay-set status_rate_hz=$status_hz ${EDGEFLY_CHECK_ARGS:-}
    ;;
  robot)
    # Robot side alone, fed by the test-only fake MPC: hold 2 m within 5 cm, then the fake MPC falls
    # silent at 14 s: COAST -> FALLBACK -> LAND within the configured times from the moment it went
    # silent (its own stamp), landing within 1 m drift.
    run_or_fail edgefly-launch timeout 150 edgefly-launch bringup/launch/robot-fake-mpc.launch.yaml --color never \
      --var SILENT_AFTER=14 --var DURATION=26 --var RUN_NAME="$run" --var DS_PORT=11913 --var STATUS_RATE_HZ=$status_hz
    exec python3 test/tools/check_run.py "runs/$run" --states-include NOMINAL,COAST,FALLBACK,LAND --landed \
      --drift-max 1.0 --failsafe --fault-log "runs/$run/logs/fake_mpc.log" --hold-z 2.0 --hold-tol 0.05 --hold-from-s 8 \
      --relay-config bringup/uav1/command_relay.yaml --relay-set status_rate_hz=$status_hz ${EDGEFLY_CHECK_ARGS:-}
    ;;
  *) echo "closed_loop.sh: unknown mode '$mode'" >&2; exit 2 ;;
esac
