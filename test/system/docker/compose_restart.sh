#!/usr/bin/env bash
# system.docker.compose_restart: the MPC container crashes mid-flight and Docker's restart policy
# (restart: unless-stopped) brings it back. Flies a circle under docker compose, SIGKILLs the MPC
# container's process EDGEFLY_RESTART_KILL_AT_S (default 12) s into the flight (after the 5 s ramp
# and the recorder's 6 s settle), records EDGEFLY_RESTART_AFTER_S (13) s more, and checks:
#   the relay bridged the outage (COAST or FALLBACK in relay.states_visited) and kept the vehicle
#   within 1 m of the reference from 0.5 s before the kill on; Docker restarted the container
#   (RestartCount 1); the loop came back (relay.final_state NOMINAL) within 5 s of the kill (first
#   NOMINAL after the kill in relay_status.csv). Prints the outage gap, kill -> container running,
#   kill -> healthy, kill -> NOMINAL, and every relay state change on the kill's clock.
# With EDGEFLY_RESTART_STANDBY=1 (ctest system.docker.compose_standby) the hot-standby replica runs
# beside it (--profile standby, EDGEFLY_HOT_STANDBY=true: EXCLUSIVE ownership everywhere) and the
# checks are the hot-standby ones instead, from the kill on (the fault's window starts 0.5 s before
# it): the relay never leaves NOMINAL/COAST, the standby is played (relay.active_controllers), the
# command gap stays <= 100 ms and the error <= 0.2 m. Before the kill no replica has died: a state
# the host's load caused there is printed, not judged.
# Why not `docker kill`: Docker records it as a manual stop and never restarts the container
# (any restart policy); a crash is the process dying on its own, here a SIGKILL from the host.
# Verdicts by test/tools/check_run.py: exit 0 pass, 1 FAIL, 3 STALL (a failed timing check over a
# measured host stall). Removes every container it made (trap), also on failure.
# shellcheck source=test/system/docker/lib.sh
source "$(dirname "$0")/lib.sh"
standby=${EDGEFLY_RESTART_STANDBY:-0}
# These bounds (outage error <= 1 m; standby gap <= 100 ms) are for the plain deployment: DDS
# Security off and the discovery server, unless the caller exports EDGEFLY_SECURITY_DIR. With the
# compose default (security on, simple discovery) the same crash measured a 1.97-2.64 s outage
# (max error 0.97-1.39 m) and standby gaps of 98-115 ms (58 ms without security): the handshake of
# the restarted or newly played participant costs that (docs/resilience.md). compose_loop and
# compose_fleet fly the secure default.
export EDGEFLY_SECURITY_DIR="${EDGEFLY_SECURITY_DIR:-none}"
[ "$EDGEFLY_SECURITY_DIR" != none ] || export EDGEFLY_DISCOVERY="${EDGEFLY_DISCOVERY:-auto}"
if [ "$standby" = 1 ]; then setup_project 25200 73; else setup_project 25000 72; fi
ensure_engine_and_image
export EDGEFLY_TRAJECTORY=circle EDGEFLY_RUN_NAME=restart
if [ "$standby" = 1 ]; then
  export EDGEFLY_HOT_STANDBY=true
  EXTRA_PROFILES=(--profile standby)
  EXTRA_EDGE_SERVICES=(mpc-standby)
  log "hot standby: mpc (strength 20) + mpc-standby (10), EXCLUSIVE ownership"
fi
kill_at=${EDGEFLY_RESTART_KILL_AT_S:-12}
after=${EDGEFLY_RESTART_AFTER_S:-13}
start_loop
mpc=$(cid_of mpc)
[ "$(docker inspect -f '{{.HostConfig.RestartPolicy.Name}}' "$mpc")" = unless-stopped ] || fail "the MPC container's restart policy is not unless-stopped"
sleep_until_flight "$kill_at"
pid=$(docker inspect -f '{{.State.Pid}}' "$mpc")
[ "$(docker inspect -f '{{.State.Health.Status}}' "$mpc")" = healthy ] || fail "MPC not healthy before the kill"
kill_ns=$(date +%s%N)
kill -KILL "$pid"
log "killed the MPC container's process (pid $pid) with SIGKILL"
t_running="" t_healthy=""
deadline=$(( $(date +%s) + 30 ))
while [ -z "$t_healthy" ] && [ "$(date +%s)" -lt "$deadline" ]; do
  read -r restarts running health < <(docker inspect -f '{{.RestartCount}} {{.State.Running}} {{.State.Health.Status}}' "$mpc")
  now=$(date +%s%N)
  if [ "$restarts" -ge 1 ] && [ "$running" = true ]; then
    [ -n "$t_running" ] || t_running=$now
    [ "$health" = healthy ] && t_healthy=$now
  fi
  sleep 0.1
done
ms() { [ -n "$1" ] && echo $(( ($1 - kill_ns) / 1000000 )) || echo never; }
log "kill -> container running again: $(ms "$t_running") ms, -> healthy: $(ms "$t_healthy") ms"
[ -n "$t_healthy" ] || fail "the MPC container was not restarted and healthy within 30 s (RestartCount $(docker inspect -f '{{.RestartCount}}' "$mpc"))"
sleep_until_flight $((kill_at + after))
stop_recorder

# The verdicts, on the recorder's clock (test/tools/check_run.py; the kill's stamp is date +%s%N, the
# same host CLOCK_REALTIME as the recorder's): the fault's window starts 0.5 s before the kill (the
# largest command gap and the max error are taken from there on); the relay's state changes are
# printed on the kill's clock, so a refused state can be placed (before the kill: start-up or host
# load; after: the failover).
echo "     rtt_ms median $(j timing.rtt_ms.median), states_visited $(j relay.states_visited); kill -> MPC healthy: $(ms "$t_healthy") ms"
run_dir="$EDGEFLY_RUNS_DIR/$EDGEFLY_RUN_NAME"
from_ns=$((kill_ns - 500000000))
if [ "$standby" = 1 ]; then
  # The failover is judged from the kill's window on. Before it no replica had died: a FALLBACK there
  # is host load or start-up, printed above, not the standby's doing.
  verdict check_run.py "$run_dir" --fault-ns "$kill_ns" --from-ns "$from_ns" --states-exclude FALLBACK,LAND \
    --gap-max-ms 100 --max-error-max 0.2 --final-state NOMINAL
  if grep -q '"mpc-standby"' <<<"$(j relay.active_controllers)"; then
    echo "ok   the standby was played: relay.active_controllers $(j relay.active_controllers)"
  else echo "FAIL the standby was never played: relay.active_controllers $(j relay.active_controllers)"; CHECK_FAILED=1; fi
  check RestartCount "$(docker inspect -f '{{.RestartCount}}' "$mpc")" '>=' 1
  # The recorder reads mpc/command as the relay does (EXCLUSIVE, with a DEADLINE): its command.csv
  # follows the failover. Without the deadline it stayed on the killed primary and recorded no
  # command of the standby. The primary's rows are the positive control of the same reader.
  check "command.csv rows of the primary (mpc-a)" "$(grep -c ',mpc-a,' "$run_dir/command.csv" || true)" '>=' 100
  check "command.csv rows of the standby (mpc-standby)" "$(grep -c ',mpc-standby,' "$run_dir/command.csv" || true)" '>=' 20
  finish "hot-standby failover not as required"
fi
# The relay bridged the outage (COAST or FALLBACK after the kill), kept the vehicle within 1 m, and
# was NOMINAL again within 5 s of the kill. kill -> healthy is reported, not asserted: it adds the
# health check's 1 s period and docker exec latency to the recovery the vehicle sees.
verdict check_run.py "$run_dir" --fault-ns "$kill_ns" --from-ns "$from_ns" --states-include 'COAST|FALLBACK' \
  --max-error-max 1.0 --recovery-max-s 5.0 --final-state NOMINAL
check RestartCount "$(docker inspect -f '{{.RestartCount}}' "$mpc")" '>=' 1
finish "recovery from the MPC crash not as required"
