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
# Removes every container it made (trap), also on failure.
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

# kill -> first non-NOMINAL and -> first NOMINAL after it, on the recorder's clock (t_s = stamp -
# t0; t0 from odometry.csv's t_s/stamp_ns pair; same host CLOCK_REALTIME as date +%s%N).
# Also prints (stderr) every state change of the recording, on the kill's clock, so a state that the
# checks below refuse can be placed (before the kill: start-up or host load; after: the failover).
read -r t_detect_ms t_nominal_ms seq before gap_ms err_m < <(python3 - "$EDGEFLY_RUNS_DIR/$EDGEFLY_RUN_NAME" "$kill_ns" <<'PY'
import csv, sys
run, kill_ns = sys.argv[1], int(sys.argv[2])
with open(run + "/odometry.csv") as f:
    r = csv.reader(f); next(r); row = next(r)
t0_ns = int(row[1]) - float(row[0]) * 1e9
kill_s = (kill_ns - t0_ns) / 1e9
detect = nominal = None
seq, before, changes, last = [], [], [], None
with open(run + "/relay_status.csv") as f:
    for row in csv.DictReader(f):
        t, st = float(row["t_s"]), row["state"]
        if st != last:
            changes.append("%s at %+.2f s" % (st, t - kill_s))
            last = st
        if t < kill_s:
            if not before or before[-1] != st:
                before.append(st)
            continue
        if not seq or seq[-1] != st:
            seq.append(st)
        if detect is None and st != "NOMINAL":
            detect = t
        elif detect is not None and nominal is None and st == "NOMINAL":
            nominal = t
f = lambda v: "never" if v is None else "%d" % round((v - kill_s) * 1000)
# The fault's window, from 0.5 s before the kill to the end: the largest gap between the relay's
# loop-timing rows (one per command it took) and the largest tracking error.
def rows(name):
    with open(run + "/" + name) as fh:
        return [r for r in csv.DictReader(fh) if float(r["t_s"]) >= kill_s - 0.5]
t = sorted(float(r["t_s"]) for r in rows("loop_timing.csv"))
gap = max((b - a) * 1e3 for a, b in zip(t, t[1:])) if len(t) > 1 else float("inf")
err = max((float(r["error_m"]) for r in rows("tracking.csv")), default=float("nan"))
print("     relay state changes (time from the kill): " + ", ".join(changes), file=sys.stderr)
print(f(detect), f(nominal), "->".join(seq) or "-", "->".join(before) or "-", "%.1f" % gap, "%.3f" % err)
PY
)
echo "     rtt_ms median $(j timing.rtt_ms.median), states_visited $(j relay.states_visited), relay states before the kill: $before, after: $seq"
echo "     kill -> relay left NOMINAL: $t_detect_ms ms; kill -> NOMINAL again: $t_nominal_ms ms; kill -> MPC healthy: $(ms "$t_healthy") ms"
echo "     from 0.5 s before the kill: largest command gap $gap_ms ms, max error $err_m m (whole run: relay.max_command_gap_ms $(j relay.max_command_gap_ms), tracking.max_error_after_ramp_m $(j tracking.max_error_after_ramp_m))"
visited=$(j relay.states_visited)
if [ "$standby" = 1 ]; then
  # The failover is judged from the kill on. Before it the run is the baseline: a FALLBACK there is
  # host load or start-up (no replica had died), reported, not the standby's doing.
  if grep -qE 'FALLBACK|LAND' <<<"$seq"; then
    echo "FAIL relay left NOMINAL/COAST with a standby running: after the kill $seq"; CHECK_FAILED=1
  else echo "ok   relay stayed NOMINAL/COAST after the kill: $seq"; fi
  if grep -qE 'FALLBACK|LAND' <<<"$before"; then
    echo "note the baseline before the kill was not clean: $before (no replica had died yet: host load or start-up; the state changes above say when)"
  fi
  if grep -q '"mpc-standby"' <<<"$(j relay.active_controllers)"; then
    echo "ok   the standby was played: relay.active_controllers $(j relay.active_controllers)"
  else echo "FAIL the standby was never played: relay.active_controllers $(j relay.active_controllers)"; CHECK_FAILED=1; fi
  check command_gap_around_kill_ms "$gap_ms" '<=' 100
  check max_error_around_kill_m "$err_m" '<=' 0.2
  check RestartCount "$(docker inspect -f '{{.RestartCount}}' "$mpc")" '>=' 1
  final=$(j relay.final_state)
  if [ "$final" = NOMINAL ]; then echo "ok   relay.final_state = NOMINAL"; else echo "FAIL relay.final_state = $final (want NOMINAL)"; CHECK_FAILED=1; fi
  [ "$CHECK_FAILED" = 0 ] || fail "hot-standby failover not as required (numbers above)"
  log "PASS"
  exit 0
fi
# Both: the summary's set, and the states right after the kill (load alone can cause COAST blips).
if grep -qE '"(COAST|FALLBACK)"' <<<"$visited" && grep -qE 'COAST|FALLBACK' <<<"$seq"; then
  echo "ok   relay bridged the outage with COAST/FALLBACK: $seq (states_visited $visited)"
else echo "FAIL relay did not go COAST/FALLBACK at the kill: after the kill $seq, states_visited $visited"; CHECK_FAILED=1; fi
check max_error_around_kill_m "$err_m" '<=' 1.0
check RestartCount "$(docker inspect -f '{{.RestartCount}}' "$mpc")" '>=' 1
if [ "$t_nominal_ms" = never ]; then echo "FAIL the relay never returned to NOMINAL after the kill"; CHECK_FAILED=1
else check recovery_kill_to_nominal_ms "$t_nominal_ms" '<=' 5000; fi
# kill -> healthy is reported, not asserted: it adds the health check's 1 s period and docker
# exec latency to the recovery the vehicle sees (kill -> NOMINAL, asserted above).
final=$(j relay.final_state)
if [ "$final" = NOMINAL ]; then echo "ok   relay.final_state = NOMINAL"; else echo "FAIL relay.final_state = $final (want NOMINAL)"; CHECK_FAILED=1; fi
[ "$CHECK_FAILED" = 0 ] || fail "recovery from the MPC crash not as required (numbers above)"
log "PASS"
