#!/usr/bin/env bash
# Integration test: the ablation modes of the tolerance sweep (scripts/bench-tolerance) are what they
# say. Four 10 s flights of the realistic profile (the paper's slower circle), the edge ones through edgefly-link-emulator at a
# constant 40 ms each way (a round trip of >= 80 ms = 8 plan steps):
#   edge-nocomp   delay.compensation=false, playback=on_arrival: every command's delay compensation
#                 is 0 (the MPC then solves from the measured state: the unit test
#                 MpcController.CompensationOffSolvesFromTheMeasuredStateWithPlansInFlight), and the
#                 relay's output is step 0 of the newest plan
#   timed-nocomp  compensation off, playback=timed (positive control of the playback check: the
#                 relay plays step ~RTT/dt, not step 0)
#   edge-comp     compensation on (positive control of the MPC check: the prediction is ~ the RTT)
#   onboard       loopback.launch.yaml: no link emulator runs, the round trip is that of loopback
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
cd "$root"
export PATH="$bin:$PATH"
export EDGEFLY_DDS_INTERFACES="${EDGEFLY_DDS_INTERFACES-127.0.0.1}"
run="it-ablation-$$"
cfg="runs/$run/profile"
mkdir -p "$cfg"
# The realistic profile with a constant 40 ms link: every command's plan step is then known.
for c in command_relay mpc recorder state_publisher; do
  cp "bringup/profiles/realistic/$c.yaml" "$cfg/"
done
# The paper's reference (the base 20 s circle): the uncompensated loop flies the realistic 5 s circle
# at 40 ms each way with saturated, fast-changing commands, and the relay's slew limit would then
# hide which step it plays. For the same reason the slew limits are lifted: the relay's output is
# the played plan step itself (the unit tests RelayPlayback.* check the playback with them too).
cp bringup/profiles/paper/reference_generator.yaml "$cfg/"
# The relay ticks at 250 Hz, not at the plans' 100 Hz: at 100 Hz its tick keeps one phase to the
# plans' arrival for the whole flight, and when that phase falls within a millisecond of an arrival
# (about a third of flights) almost no tick is more than 1 ms after the newest plan, so the check below
# had 3 to 27 ticks to judge (CI, stop 21). At 250 Hz the ticks take five phases 2 ms apart in every
# 20 ms, and at least three of them are 1-8 ms after an arrival, whatever the offset.
cat >> "$cfg/command_relay.yaml" <<'EOF'
rate_hz: 250
vehicle: {tilt_rate_rad_s: 1000.0, thrust_rate_mps3: 100000.0}
EOF
cat > "$cfg/link_emulator.yaml" <<'EOF'
uplink: {delay_ms: 40, jitter_ms: 0, distribution: constant, tail_pct: 0, burst_enter_pct: 0}
downlink: {delay_ms: 40, jitter_ms: 0, distribution: constant, tail_pct: 0, burst_enter_pct: 0}
outages: {per_min: 0}
EOF
fly() {  # fly NAME LAUNCH [--var ...]
  local name="$1" launch="$2"; shift 2
  timeout 60 edgefly-launch "bringup/launch/$launch.launch.yaml" --color never --var TRAJECTORY=circle \
    --var DURATION=10 --var RUN_NAME="$run/$name" --var PROFILE_CFG="$root/$cfg" "$@" > "runs/$run/$name.log" 2>&1 \
    || { echo "FAIL: flight $name: edgefly-launch failed (runs/$run/$name.log)"; tail -n 20 "runs/$run/$name.log"; exit 1; }
}
fly edge-nocomp wifi --var MPC_EXTRA=delay.compensation=false --var RELAY_EXTRA=playback=on_arrival
fly timed-nocomp wifi --var MPC_EXTRA=delay.compensation=false --var RELAY_EXTRA=playback=timed
fly edge-comp wifi --var MPC_EXTRA=delay.compensation=true --var RELAY_EXTRA=playback=timed
fly onboard loopback --var DS_PORT=11914
python3 test/tools/verdicts.py ablation "runs/$run"
