#!/usr/bin/env bash
# System test (issue: two hosts): robot and edge in two network namespaces joined by a veth pair
# (addresses only inside them), discovery through the server's address; flies the circle 25 s and
# asserts a complete timing chain, RTT p99 under 10 ms, RMS error <= 0.10 m, relay ends NOMINAL and never reaches FALLBACK/LAND (a brief COAST under machine load is allowed).
# Exit 0 pass, 1 FAIL, 3 STALL (check_run.py), 77 SKIP when network namespaces are not permitted here
# (ctest shows it as skipped; with CI=true scripts/run-tests fails on it).
# NETNS_RUN, NETNS_DURATION, NETNS_TRAJECTORY, NETNS_NO_CHECK=1 (fly only), NETNS_LAUNCH_VARS (more
# "--var K=V" for the launch file, word-split): test/system/clock_offset.sh flies it that way.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="${EDGEFLY_BIN:-$root/build/bin}"
# shellcheck source=test/tools/verdict.sh
source "$root/test/tools/verdict.sh"
if ! why=$(ip netns add "efprobe$$" 2>&1); then
  echo "netns_loop: SKIP: 'ip netns add' is not permitted here (needs root / CAP_SYS_ADMIN): $why"; exit 77
fi
ip netns del "efprobe$$"
robot="ef-robot-$$" edge="ef-edge-$$" run="${NETNS_RUN:-netns-loop-$$}"
duration="${NETNS_DURATION:-25}" trajectory="${NETNS_TRAJECTORY:-circle}"
cleanup() {
  ip netns pids "$robot" 2>/dev/null | xargs -r kill -9 2>/dev/null || true
  ip netns pids "$edge" 2>/dev/null | xargs -r kill -9 2>/dev/null || true
  ip netns del "$robot" 2>/dev/null || true
  ip netns del "$edge" 2>/dev/null || true
}
trap cleanup EXIT
ip netns add "$robot"; ip netns add "$edge"
ip link add "efr$$" type veth peer name "efe$$"
ip link set "efr$$" netns "$robot"; ip link set "efe$$" netns "$edge"
ip -n "$edge" addr add 10.213.7.1/24 dev "efe$$"; ip -n "$robot" addr add 10.213.7.2/24 dev "efr$$"
for ns in "$robot" "$edge"; do ip -n "$ns" link set lo up; done
ip -n "$edge" link set "efe$$" up; ip -n "$robot" link set "efr$$" up
# Multicast (SPDP fallback) needs a route on the veth.
ip -n "$edge" route add 224.0.0.0/4 dev "efe$$"; ip -n "$robot" route add 224.0.0.0/4 dev "efr$$"
cd "$root"
# shellcheck disable=SC2086 # NETNS_LAUNCH_VARS is a list of --var words
run_or_fail edgefly-launch env PATH="$bin:$PATH" timeout $(( duration + 90 )) edgefly-launch bringup/launch/netns.launch.yaml \
  --color never --var NS_ROBOT="$robot" --var NS_EDGE="$edge" --var RUN_NAME="$run" --var DURATION="$duration" \
  --var TRAJECTORY="$trajectory" ${NETNS_LAUNCH_VARS:-}
[ "${NETNS_NO_CHECK:-0}" = 1 ] && exit 0
rc=0
python3 "$root/test/tools/check_run.py" "runs/$run" --rms-max 0.10 --rtt-p99-max 10 --chain-min 0.99 \
  --final-state NOMINAL --states-exclude FALLBACK,LAND || rc=$?
exit "$rc"
