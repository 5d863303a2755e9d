#!/usr/bin/env bash
# Benchmark (not a ctest): the same closed loop (circle, EDGEFLY_COMPARE_RECORD_S = 20 s recorded)
# three ways in one session, printed side by side from each run's summary.json:
#   bare        processes on the host: bringup/launch/loopback.launch.yaml via edgefly-launch
#               (binaries from EDGEFLY_BARE_BIN, default build/bin); default DDS profile (SHM+UDP)
#   docker-shm  containers/compose.yaml, ipc: host + bringup/dds/profiles.xml (SHM + UDPv4)
#   docker-udp  containers/compose.yaml, ipc: private + bringup/dds/udp-only.xml (UDPv4 only)
# RTT = timing.rtt_ms (relay -> MPC -> relay); MPC CPU = us/sy % of one core: per process
# (/proc/<pid>/stat) for bare, the container's cgroup (cpu.stat) for docker; host% = the whole
# machine (200 = both cores busy), as a measure of the other load during the run. Noise between runs
# on this 2-core machine is ~2x (docs/dev); compare ratios within one session. Writes
# compare.json next to the runs. Needs the bare loop's metrics ports free (9101-9105).
#   test/system/docker/compare_bare.sh [--skip-bare]
# shellcheck source=test/system/docker/lib.sh
source "$(dirname "$0")/lib.sh"
skip_bare=0
[ "${1:-}" = "--skip-bare" ] && skip_bare=1
setup_project 26000 73
ensure_engine_and_image
dur=${EDGEFLY_COMPARE_RECORD_S:-20}
export EDGEFLY_TRAJECTORY=circle WITH_MPC_CGROUP=1
declare -a runs=()

bin=${EDGEFLY_BARE_BIN:-$REPO_ROOT/build/bin}
launch_file="$REPO_ROOT/bringup/launch/loopback.launch.yaml"
if [ "$skip_bare" = 1 ]; then
  log "bare run skipped (--skip-bare)"
elif [ ! -x "$bin/edgefly-launch" ] || [ ! -f "$launch_file" ]; then
  log "bare run skipped: $bin/edgefly-launch or $launch_file missing (build with scripts/build)"
else
  # The launch file's components listen on their config's default ports (9101-9105).
  for p in 9101 9102 9103 9104 9105; do
    if (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then fail "port $p is in use (another loop on this host?); the bare run needs 9101-9105"; fi
  done
  log "bare: edgefly-launch $launch_file (duration $dur s, discovery port 26911)"
  t0=$(date +%s)
  ( cd "$WORK" && timeout $((dur + 90)) "$bin/edgefly-launch" "$launch_file" --bin-dir "$bin" --color never \
      --var RUN_NAME=bare --var DURATION="$dur" --var TRAJECTORY=circle --var DS_PORT=26911 > "$WORK/bare.log" 2>&1 ) \
    || { tail -n 30 "$WORK/bare.log"; fail "the bare loop failed (log $WORK/bare.log)"; }
  log "bare run done in $(( $(date +%s) - t0 )) s"
  runs+=("bare=$WORK/runs/bare/summary.json")
fi

for mode in shm udp; do
  if [ "$mode" = shm ]; then export EDGEFLY_IPC=host EDGEFLY_DDS_PROFILE=profiles.xml
  else export EDGEFLY_IPC=private EDGEFLY_DDS_PROFILE=udp-only.xml; fi
  export EDGEFLY_RUN_NAME="docker-$mode"
  t0=$(date +%s)
  start_loop
  sleep_until_flight "$dur"
  stop_recorder
  DC_TIMEOUT=60 dc down --remove-orphans --timeout 5 >/dev/null 2>&1
  log "docker-$mode run done in $(( $(date +%s) - t0 )) s"
  runs+=("docker-$mode=$SUMMARY")
done

python3 "$REPO_ROOT/test/tools/verdicts.py" compare-bare "$WORK/compare.json" "${runs[@]}"
log "done"
