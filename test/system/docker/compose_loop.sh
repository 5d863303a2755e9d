#!/usr/bin/env bash
# system.docker.compose_loop: the closed loop under docker compose. Builds the image
# (containers/build-images; cached layers when the sources did not change), brings up the edge
# (discovery server, MPC) and the simulated robot (vehicle, relay, reference: a circle) with host
# networking, records EDGEFLY_LOOP_FLIGHT_S (default 20) s of flight, and checks the recorder's summary.json:
#   (test/tools/check_run.py, each with its sample count) commands accepted, RMS error after the
#   ramp <= 0.15 m, complete timing chain >= 0.99, relay final state NOMINAL; and (with the default
#   DDS Security on) that every component logged security on with simple discovery. Exit 0 / 1 / 3
#   (STALL: a failed timing check over a measured host stall).
# Removes every container it made (trap), also on failure. Env: see lib.sh; EDGEFLY_DDS_PROFILE
# (profiles.xml | udp-only.xml) and EDGEFLY_IPC (host | private) select the transport.
# shellcheck source=test/system/docker/lib.sh
source "$(dirname "$0")/lib.sh"
setup_project 24000 71
ensure_engine_and_image
export EDGEFLY_TRAJECTORY=circle EDGEFLY_RUN_NAME=loop
start_loop
sleep_until_flight "${EDGEFLY_LOOP_FLIGHT_S:-20}"
stop_recorder

log "transport: ipc $EDGEFLY_IPC, DDS profile $EDGEFLY_DDS_PROFILE"
echo "     rtt_ms median $(j timing.rtt_ms.median) p99 $(j timing.rtt_ms.p99) (n=$(j timing.rtt_ms.count)), solve_ms median $(j timing.solve_ms.median)"
echo "     states_visited $(j relay.states_visited), max_command_gap_ms $(j relay.max_command_gap_ms)"
verdict check_run.py "$EDGEFLY_RUNS_DIR/$EDGEFLY_RUN_NAME" --rms-max 0.15 --chain-min 0.99 --final-state NOMINAL
# The compose defaults (edgefly.env) fly with DDS Security on and simple discovery: say so, from the logs.
check_security_logs mpc state-publisher command-relay reference-generator recorder
# shellcheck disable=SC2046
restarted=$(docker inspect -f '{{.Name}} {{.RestartCount}}' $(docker ps -aq --filter "label=com.docker.compose.project=$PROJECT") | awk '$2 != 0')
[ -z "$restarted" ] || { echo "FAIL containers restarted during the run: $restarted"; CHECK_FAILED=1; }
finish "the loop did not close as required"
