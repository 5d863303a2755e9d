#!/usr/bin/env bash
# system.docker.compose_fleet: a fleet under docker compose from one setting (issue: fleet). Profile
# "fleet" with EDGEFLY_VEHICLES=4: edgefly-mpc-fleet (the four NMPCs in one edge container) and
# edgefly-fleet-sim (four simulated vehicles with their relays and references in one robot-side
# container), with the compose defaults otherwise (DDS Security on, simple discovery). The simulator
# flies EDGEFLY_FLEET_FLIGHT_S (default 25) s and exits; then, for every vehicle uav1..uav4, its
# summary.json must show: the vehicle flew its MPC's plans throughout (final state NOMINAL, no
# FALLBACK or LAND, no gap between accepted commands over 200 ms; a COAST within it is allowed, as
# in system.fleet.four_vehicles), RMS error after the ramp-in <= 0.10 m, a complete timing chain,
# >= 1000 accepted commands, and four distinct altitudes. Removes every container it made (trap),
# also on failure.
# shellcheck source=test/system/docker/lib.sh
source "$(dirname "$0")/lib.sh"
setup_project 27000 74
ensure_engine_and_image
EXTRA_PROFILES=(--profile fleet)
export EDGEFLY_VEHICLES=4 EDGEFLY_FLEET_TRAJECTORY=circle EDGEFLY_RUN_NAME=fleet
export EDGEFLY_RECORD_S=${EDGEFLY_FLEET_FLIGHT_S:-25}
log "up: discovery mpc-fleet fleet-sim ($EDGEFLY_VEHICLES vehicles, project $PROJECT, domain $EDGEFLY_DOMAIN_ID, discovery $EDGEFLY_DISCOVERY, security dir $EDGEFLY_SECURITY_DIR, DDS interfaces '${EDGEFLY_DDS_INTERFACES:-all}')"
# Naming fleet-sim starts only it and its dependencies (discovery, mpc-fleet): not the single-vehicle mpc.
dc up -d fleet-sim > "$WORK/up.log" 2>&1 || { cat "$WORK/up.log"; fail "docker-compose up failed"; }
wait_healthy 90 mpc-fleet fleet-sim
sim=$(cid_of fleet-sim)
deadline=$(( $(date +%s) + EDGEFLY_RECORD_S + 60 ))
while [ "$(docker inspect -f '{{.State.Running}}' "$sim")" = true ]; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "fleet-sim still running $((EDGEFLY_RECORD_S + 60)) s after start"
  sleep 1
done
code=$(docker inspect -f '{{.State.ExitCode}}' "$sim")
[ "$code" = 0 ] || { docker logs --tail 30 "$sim"; fail "fleet-sim exited with $code"; }
log "fleet-sim done (exit 0)"
check_security_logs mpc-fleet fleet-sim
# Every vehicle's checks (check_run.py), then four distinct altitudes (check_fleet.py); 0 / 1 / 3.
verdict check_fleet.py "$EDGEFLY_RUNS_DIR/$EDGEFLY_RUN_NAME" --vehicles 4 --rms-max 0.10 --chain-min 0.99 \
  --final-state NOMINAL --states-exclude FALLBACK,LAND --gap-max-ms 200 --min-commands 1000
finish "the fleet did not fly as required"
