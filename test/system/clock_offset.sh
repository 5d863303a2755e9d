#!/usr/bin/env bash
# System test (issue 16: two hosts, two clocks): the two-namespace loop (netns_loop.sh) with the
# robot side (vehicle, relay, recorder, reference generator) on a second host's wall clock, applied
# from outside the unmodified executables by build/lib/libedgefly-clock-shim.so (CLOCK_REALTIME only,
# offset + drift from one anchor; its own boot id, so the relay sees another host), and the same
# flight unshifted, back to back, as the reference.
#   clock_offset.sh plus5          robot clock +5 s
#   clock_offset.sh minus1h_drift  robot clock -3600 s, 200 ppm fast
# Asserts on the shifted flight: NOMINAL throughout after its first NOMINAL, no odometry rejected as
# stale or future by the MPC, RTT median within 0.5 ms of the reference's, RMS error <= 0.05 m, and the
# relay's estimated clock offset within 1 ms of the applied one at every sample (drift included) once
# the relay's offset filter has its first window (timing.offset_window, 100 commands: the first 1 s;
# a start-up exchange can be 1-2 ms asymmetric, printed beside the verdict).
# plus5 also flies the negative half, the failure issue 16 measured: the MPC told the clocks are
# synchronized (timing.clocks=synchronized, its cross-clock checks on) rejects every odometry sample
# as 5 s in the future and the relay never leaves WAIT; the vehicle's odometry is recorded all along
# (the channel works). Each flight is short (CLOCK_DURATION, default 16 s; the negative one 8 s).
# Exit 0 pass, 1 FAIL, 3 STALL, 77 SKIP without network namespaces (needs root).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
lib="${EDGEFLY_LIB:-$(dirname "$bin")/lib}"
# shellcheck source=test/tools/verdict.sh
source "$root/test/tools/verdict.sh"
case="${1:-}"
case "$case" in
  plus5) offset_s=5; drift_ppm=0 ;;
  minus1h_drift) offset_s=-3600; drift_ppm=200 ;;
  *) echo "usage: clock_offset.sh plus5|minus1h_drift (got '$case')"; exit 1 ;;
esac
if ! why=$(ip netns add "efprobe$$" 2>&1); then
  echo "clock_offset: SKIP: 'ip netns add' is not permitted here (needs root / CAP_SYS_ADMIN): $why"; exit 77
fi
ip netns del "efprobe$$"
shim="$lib/libedgefly-clock-shim.so"
[ -f "$shim" ] || { echo "FAIL: $shim missing (build the edgefly-clock-shim target)"; exit 1; }
duration="${CLOCK_DURATION:-16}"
cd "$root"
ref="clock-ref-$case-$$" shifted="clock-$case-$$" negative="clock-$case-sync-$$"
anchor_ns=$(date +%s%N)  # one anchor for every robot-side process: one shifted clock
robot_clock="--var ROBOT_PRELOAD=$shim --var CLOCK_OFFSET_S=$offset_s --var CLOCK_DRIFT_PPM=$drift_ppm \
  --var CLOCK_ANCHOR_NS=$anchor_ns --var ROBOT_BOOT_ID=edgefly-clock-offset-robot-$$"
fly() {  # fly RUN DURATION [more --var words]
  local run=$1 dur=$2; shift 2
  echo "== clock_offset $case: flying $run ($dur s) $*"
  run_or_fail "netns flight $run" env NETNS_RUN="$run" NETNS_DURATION="$dur" NETNS_NO_CHECK=1 NETNS_LAUNCH_VARS="$*" \
    bash "$root/test/system/netns_loop.sh"
}
fly "$ref" "$duration"
fly "$shifted" "$duration" "$robot_clock"
rc=0
echo "== reference (unshifted): $ref"
r=0; python3 test/tools/check_run.py "runs/$ref" --rms-max 0.05 --chain-min 0.99 --nominal-after-start \
  --odom-rejected-max 0 --final-state NOMINAL || r=$?
rc=$(verdict_worst "$rc" "$r")
echo "== robot clock $offset_s s, $drift_ppm ppm (anchor $anchor_ns): $shifted"
r=0; python3 test/tools/check_run.py "runs/$shifted" --rms-max 0.05 --chain-min 0.99 --nominal-after-start \
  --odom-rejected-max 0 --final-state NOMINAL --rtt-median-ref "runs/$ref" --rtt-median-delta-max 0.5 \
  --clock-offset="$offset_s,$drift_ppm,$anchor_ns" --offset-error-max-ms 1 \
  --offset-settle-samples 100 || r=$?
rc=$(verdict_worst "$rc" "$r")
if [ "$case" = plus5 ]; then
  # shellcheck disable=SC2086 # a list of --var words
  fly "$negative" 8 $robot_clock --var MPC_CLOCKS=synchronized
  echo "== negative half: the same robot clock with the MPC told the clocks are synchronized: $negative"
  r=0; python3 test/tools/check_run.py "runs/$negative" --min-commands 0 --accepted-max 0 \
    --states-include WAIT --states-exclude NOMINAL,COAST,FALLBACK,LAND || r=$?
  rc=$(verdict_worst "$rc" "$r")
  n=$(grep -cE "odometry rejected: stamped (4\.9|5\.0)[0-9]* s ahead of the edge clock" "runs/$negative/logs/mpc.log" || true)
  if [ "$n" -ge 3 ]; then
    echo "  ok   MPC log: $n lines 'odometry rejected: stamped ~5 s ahead of the edge clock' (>= 3)"
  else
    echo "  FAIL MPC log: $n lines 'odometry rejected: stamped ~5 s ahead of the edge clock' (>= 3: the MPC refused the shifted stamps)"
    rc=$(verdict_worst "$rc" 1)
  fi
fi
echo "clock_offset $case: exit $rc"
exit "$rc"
