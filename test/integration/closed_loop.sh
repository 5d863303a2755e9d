#!/usr/bin/env bash
# Integration tests of the whole loop over real DDS between separate processes on loopback.
#   closed_loop.sh circle    MPC + robot side fly the circle; RMS error after the ramp-in <= 0.10 m,
#                            complete timing chain, relay NOMINAL throughout
#   closed_loop.sh failsafe  hover at 2 m, then the MPC hangs (SIGSTOP): the relay must go
#                            COAST -> FALLBACK -> LAND and land within 1 m horizontal drift
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
mode="${1:?usage: closed_loop.sh circle|failsafe}"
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
    ;;
  failsafe)
    # fallback 3 s, then LAND at 0.5 m/s from 2 m: ~4 s more; 10 s of hover before the fault.
    timeout 150 edgefly-launch bringup/launch/fault.launch.yaml --color never \
      --var TRAJECTORY=hover --var FAULT_AT=10 --var DURATION=24 --var RUN_NAME="$run" --var DS_PORT=11912
    python3 test/tools/check_run.py "runs/$run" --states-include NOMINAL,COAST,FALLBACK,LAND --landed --drift-max 1.0
    ;;
  *) echo "closed_loop.sh: unknown mode '$mode'" >&2; exit 2 ;;
esac
