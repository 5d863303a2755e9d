#!/usr/bin/env bash
# system.docker.compose_loop: the closed loop under docker compose. Builds the image
# (containers/build-images; cached layers when the sources did not change), brings up the edge
# (discovery server, MPC) and the simulated robot (vehicle, relay, reference: a circle) with host
# networking, records EDGEFLY_LOOP_RECORD_S (default 20) s, and checks the recorder's summary.json:
#   relay.accepted > 0, tracking.rms_error_after_ramp_m < 0.15, timing.complete_chain_fraction
#   >= 0.99, relay.final_state NOMINAL.
# Removes every container it made (trap), also on failure. Env: see lib.sh; EDGEFLY_DDS_PROFILE
# (profiles.xml | udp-only.xml) and EDGEFLY_IPC (host | private) select the transport.
# shellcheck source=test/system/docker/lib.sh
source "$(dirname "$0")/lib.sh"
setup_project 24000 71
ensure_engine_and_image
export EDGEFLY_TRAJECTORY=circle EDGEFLY_RUN_NAME=loop EDGEFLY_RECORD_S=${EDGEFLY_LOOP_RECORD_S:-20}
start_loop
wait_recorder $((EDGEFLY_RECORD_S + 60))

log "transport: ipc $EDGEFLY_IPC, DDS profile $EDGEFLY_DDS_PROFILE"
echo "     rtt_ms median $(j timing.rtt_ms.median) p99 $(j timing.rtt_ms.p99) (n=$(j timing.rtt_ms.count)), solve_ms median $(j timing.solve_ms.median)"
echo "     states_visited $(j relay.states_visited), max_command_gap_ms $(j relay.max_command_gap_ms)"
check relay.accepted "$(j relay.accepted)" '>' 0
check tracking.rms_error_after_ramp_m "$(j tracking.rms_error_after_ramp_m)" '<' 0.15
check timing.complete_chain_fraction "$(j timing.complete_chain_fraction)" '>=' 0.99
final=$(j relay.final_state)
if [ "$final" = NOMINAL ]; then echo "ok   relay.final_state = NOMINAL"; else echo "FAIL relay.final_state = $final (want NOMINAL)"; CHECK_FAILED=1; fi
for s in discovery mpc state-publisher command-relay reference-generator; do
  [ "$(docker inspect -f '{{.RestartCount}}' "$(cid_of "$s")")" = 0 ] || { echo "FAIL $s restarted during the run"; CHECK_FAILED=1; }
done
[ "$CHECK_FAILED" = 0 ] || fail "the loop did not close as required (numbers above)"
log "PASS"
