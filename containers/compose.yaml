# edgefly under docker compose, in the paper's layout (docs/deploy-docker.md):
#   edge:  discovery (Fast DDS discovery server, the ROS master's role) and mpc  - always
#   robot: state-publisher (the simulated vehicle), command-relay, reference-generator - profile
#          "sim"; leave it off and run the robot side on the real vehicle instead
#   recorder: profile "record", writes a run folder and exits after EDGEFLY_RECORD_S seconds
#   mpc-standby: profile "standby" (with EDGEFLY_HOT_STANDBY=true), a hot-standby MPC replica
#   mpc-fleet, fleet-sim: profile "fleet" (instead of sim), EDGEFLY_VEHICLES vehicles with their MPCs
# DDS Security is on by default (EDGEFLY_SECURITY_DIR, simple discovery): make the material first,
#   sudo scripts/make-pki pki --owner 10001:10001        (the folder EDGEFLY_PKI_DIR names)
# or turn it off for a local try: EDGEFLY_SECURITY_DIR=none EDGEFLY_DISCOVERY=auto (docs/security.md).
# Usage (from the repository root):
#   docker-compose --env-file containers/edgefly.env -f containers/compose.yaml --profile sim up -d
#   docker-compose --env-file containers/edgefly.env -f containers/compose.yaml --profile sim --profile record up recorder
# Host networking only (as the paper: DDS sees the real interfaces) and no Docker network is ever
# created. No `version:` key: Compose Specification, read by docker-compose 1.29 and docker compose v2.

x-edgefly: &edgefly
  image: ${EDGEFLY_IMAGE:?run with --env-file containers/edgefly.env}
  network_mode: host
  # Shared /dev/shm so Fast DDS's shared-memory transport works between containers; with
  # EDGEFLY_IPC=private use EDGEFLY_DDS_PROFILE=udp-only.xml, or data silently never arrives.
  ipc: ${EDGEFLY_IPC:?run with --env-file containers/edgefly.env}
  user: "10001:10001"
  read_only: true
  tmpfs: [/tmp]
  cap_drop: [ALL]
  security_opt: [no-new-privileges:true]
  init: false
  stop_grace_period: 5s
  environment:
    ROS_DISCOVERY_SERVER: ${ROS_DISCOVERY_SERVER:?run with --env-file containers/edgefly.env}
    FASTRTPS_DEFAULT_PROFILES_FILE: /etc/edgefly/dds/${EDGEFLY_DDS_PROFILE:?run with --env-file containers/edgefly.env}
    # /run/edgefly/pki = DDS Security on with the material mounted there; none = off.
    EDGEFLY_SECURITY_DIR: ${EDGEFLY_SECURITY_DIR:?run with --env-file containers/edgefly.env}
    # IPv4 addresses DDS may use (e.g. the robot link's); empty = every interface.
    EDGEFLY_DDS_INTERFACES: ${EDGEFLY_DDS_INTERFACES:-}
  volumes:
    - ${EDGEFLY_BRINGUP_DIR:?run with --env-file containers/edgefly.env}:/etc/edgefly:ro
    - ${EDGEFLY_PKI_DIR:?run with --env-file containers/edgefly.env}:/run/edgefly/pki:ro
  logging:
    driver: json-file
    options:
      max-size: "10m"
      max-file: "3"

services:
  discovery:
    <<: *edgefly
    # Used only with EDGEFLY_DISCOVERY=auto (security off); idle with simple discovery.
    command: [fastdds, discovery, -i, "0", -l, "${EDGEFLY_DISCOVERY_LISTEN:?}", -p, "${EDGEFLY_DISCOVERY_PORT:?}"]
    volumes:
      - ${EDGEFLY_BRINGUP_DIR:?}:/etc/edgefly:ro
    restart: unless-stopped
    healthcheck:
      # No HTTP endpoint: healthy = its UDP port is bound.
      test: [CMD, edgefly-healthz, --udp, "${EDGEFLY_DISCOVERY_PORT:?}"]
      interval: 1s
      timeout: 2s
      retries: 3
      start_period: 10s

  mpc:
    <<: *edgefly
    # Primary replica. With EDGEFLY_HOT_STANDBY=true it writes with EXCLUSIVE ownership (strength 20)
    # and the relay follows the strongest live writer: add --profile standby for the second replica.
    command: [edgefly-mpc, --config, /etc/edgefly/uav1/mpc.yaml, --namespace, "${EDGEFLY_NAMESPACE:?}",
              --domain-id, "${EDGEFLY_DOMAIN_ID:?}", --metrics-port, "${EDGEFLY_MPC_PORT:?}", --set, metrics.bind=127.0.0.1, --set, "dds.discovery=${EDGEFLY_DISCOVERY:?}",
              --set, "exclusive_ownership=${EDGEFLY_HOT_STANDBY:?}", --set, ownership_strength=20]
    restart: unless-stopped
    depends_on:
      discovery: {condition: service_healthy}
    healthcheck:
      # 1 s: the restart test measures kill -> healthy with this resolution.
      test: [CMD, edgefly-healthz, "${EDGEFLY_MPC_PORT:?}"]
      interval: 1s
      timeout: 2s
      retries: 3
      start_period: 20s

  mpc-standby:
    <<: *edgefly
    # Hot-standby replica (profile standby, needs EDGEFLY_HOT_STANDBY=true so that the primary and the
    # relay use EXCLUSIVE ownership too; otherwise the relay's reader does not match this writer and
    # warns). Weaker (10): it is played only while the primary is dead or hung (docs/resilience.md).
    profiles: [standby]
    command: [edgefly-mpc, --config, /etc/edgefly/uav1/mpc.yaml, --namespace, "${EDGEFLY_NAMESPACE:?}",
              --domain-id, "${EDGEFLY_DOMAIN_ID:?}", --metrics-port, "${EDGEFLY_MPC_STANDBY_PORT:?}", --set, metrics.bind=127.0.0.1, --set, "dds.discovery=${EDGEFLY_DISCOVERY:?}",
              --set, exclusive_ownership=true, --set, ownership_strength=10, --set, controller_id=mpc-standby]
    restart: unless-stopped
    depends_on:
      discovery: {condition: service_healthy}
    healthcheck:
      test: [CMD, edgefly-healthz, "${EDGEFLY_MPC_STANDBY_PORT:?}"]
      interval: 1s
      timeout: 2s
      retries: 3
      start_period: 20s

  state-publisher:
    <<: *edgefly
    profiles: [sim]
    command: [edgefly-state-publisher, --config, /etc/edgefly/uav1/state_publisher.yaml, --namespace, "${EDGEFLY_NAMESPACE:?}",
              --domain-id, "${EDGEFLY_DOMAIN_ID:?}", --metrics-port, "${EDGEFLY_STATE_PUBLISHER_PORT:?}", --set, metrics.bind=127.0.0.1, --set, "dds.discovery=${EDGEFLY_DISCOVERY:?}"]
    restart: "no"
    depends_on:
      discovery: {condition: service_healthy}
    healthcheck:
      test: [CMD, edgefly-healthz, "${EDGEFLY_STATE_PUBLISHER_PORT:?}"]
      interval: 2s
      timeout: 2s
      retries: 3
      start_period: 20s

  command-relay:
    <<: *edgefly
    profiles: [sim]
    command: [edgefly-command-relay, --config, /etc/edgefly/uav1/command_relay.yaml, --namespace, "${EDGEFLY_NAMESPACE:?}",
              --domain-id, "${EDGEFLY_DOMAIN_ID:?}", --metrics-port, "${EDGEFLY_RELAY_PORT:?}", --set, metrics.bind=127.0.0.1, --set, "dds.discovery=${EDGEFLY_DISCOVERY:?}",
              --set, "exclusive_ownership=${EDGEFLY_HOT_STANDBY:?}"]
    restart: "no"
    depends_on:
      discovery: {condition: service_healthy}
    healthcheck:
      test: [CMD, edgefly-healthz, "${EDGEFLY_RELAY_PORT:?}"]
      interval: 2s
      timeout: 2s
      retries: 3
      start_period: 20s

  reference-generator:
    <<: *edgefly
    profiles: [sim]
    command: [edgefly-reference-generator, --config, /etc/edgefly/uav1/reference_generator.yaml, --namespace, "${EDGEFLY_NAMESPACE:?}",
              --domain-id, "${EDGEFLY_DOMAIN_ID:?}", --metrics-port, "${EDGEFLY_REFERENCE_PORT:?}", --set, metrics.bind=127.0.0.1, --set, "dds.discovery=${EDGEFLY_DISCOVERY:?}",
              --set, "type=${EDGEFLY_TRAJECTORY:?}"]
    restart: "no"
    depends_on:
      # start_mode odometry ramps in from the vehicle's pose: the vehicle must be up first.
      state-publisher: {condition: service_healthy}
      command-relay: {condition: service_healthy}
    healthcheck:
      test: [CMD, edgefly-healthz, "${EDGEFLY_REFERENCE_PORT:?}"]
      interval: 2s
      timeout: 2s
      retries: 3
      start_period: 20s

  recorder:
    <<: *edgefly
    profiles: [record]
    # --set values are YAML: cpu.cgroups is quoted so that an empty value stays a string (not null).
    command: [edgefly-recorder, --config, /etc/edgefly/uav1/recorder.yaml, --namespace, "${EDGEFLY_NAMESPACE:?}",
              --domain-id, "${EDGEFLY_DOMAIN_ID:?}", --metrics-port, "${EDGEFLY_RECORDER_PORT:?}", --set, metrics.bind=127.0.0.1, --set, "dds.discovery=${EDGEFLY_DISCOVERY:?}",
              --duration, "${EDGEFLY_RECORD_S:?}", --set, "output_dir=/var/lib/edgefly/runs/${EDGEFLY_RUN_NAME:?}",
              --set, "cpu.cgroups=\"${EDGEFLY_RECORDER_CPU_CGROUPS}\"", --set, "exclusive_ownership=${EDGEFLY_HOT_STANDBY:?}"]
    # Ends by itself after EDGEFLY_RECORD_S: never restarted.
    restart: "no"
    depends_on:
      discovery: {condition: service_healthy}
    volumes:
      - ${EDGEFLY_BRINGUP_DIR:?}:/etc/edgefly:ro
      - ${EDGEFLY_PKI_DIR:?}:/run/edgefly/pki:ro
      - ${EDGEFLY_RUNS_DIR:?}:/var/lib/edgefly/runs
      # The other containers' CPU (cgroup v2 cpu.stat), read-only.
      - /sys/fs/cgroup:/host/sys/fs/cgroup:ro
    healthcheck:
      test: [CMD, edgefly-healthz, "${EDGEFLY_RECORDER_PORT:?}"]
      interval: 1s
      timeout: 2s
      retries: 3
      start_period: 20s

  # ---- profile "fleet": N vehicles from one setting (EDGEFLY_VEHICLES; docs/fleet.md) ------------
  # The edge serves every vehicle's NMPC from one process (a pool of solver threads, earliest deadline
  # first); the robot side is the fleet simulator: N vehicles, their relays and references (phase-
  # shifted circles at separated altitudes, namespaces uav1..uavN). Name the service, so that the
  # single-vehicle mpc (no profile) stays down, as it would also serve uav1:
  #   EDGEFLY_VEHICLES=8 docker-compose --env-file containers/edgefly.env -f containers/compose.yaml --profile fleet up -d fleet-sim
  # (starts discovery, mpc-fleet, then fleet-sim). The simulator flies EDGEFLY_RECORD_S seconds, writes
  # EDGEFLY_RUNS_DIR/EDGEFLY_RUN_NAME/uavK/summary.json and exits; then `down` the rest.
  mpc-fleet:
    <<: *edgefly
    profiles: [fleet]
    # The shipped vehicle's MPC config (its identified model) first, the fleet's on top.
    command: [edgefly-mpc-fleet, --config, /opt/edgefly/share/edgefly/bringup/uav1/mpc.yaml,
              --config, /opt/edgefly/share/edgefly/fleet/mpc_fleet.yaml, --vehicles, "${EDGEFLY_VEHICLES:?}",
              --domain-id, "${EDGEFLY_DOMAIN_ID:?}", --metrics-port, "${EDGEFLY_FLEET_MPC_PORT:?}", --set, metrics.bind=127.0.0.1,
              --set, "dds.discovery=${EDGEFLY_DISCOVERY:?}", --set, "workers=${EDGEFLY_FLEET_WORKERS:?}"]
    restart: unless-stopped
    depends_on:
      discovery: {condition: service_healthy}
    healthcheck:
      test: [CMD, edgefly-healthz, "${EDGEFLY_FLEET_MPC_PORT:?}"]
      interval: 1s
      timeout: 2s
      retries: 3
      start_period: 20s

  fleet-sim:
    <<: *edgefly
    profiles: [fleet]
    command: [edgefly-fleet-sim, --config, /opt/edgefly/share/edgefly/fleet/fleet_sim.yaml, --vehicles, "${EDGEFLY_VEHICLES:?}",
              --domain-id, "${EDGEFLY_DOMAIN_ID:?}", --metrics-port, "${EDGEFLY_FLEET_SIM_PORT:?}", --set, metrics.bind=127.0.0.1,
              --set, "dds.discovery=${EDGEFLY_DISCOVERY:?}", --set, urdf=/etc/edgefly/urdf/firefly.urdf,
              --set, "type=${EDGEFLY_FLEET_TRAJECTORY:?}", --duration, "${EDGEFLY_RECORD_S:?}",
              --set, "output_dir=/var/lib/edgefly/runs/${EDGEFLY_RUN_NAME:?}"]
    # Ends by itself after EDGEFLY_RECORD_S (writes the summaries): never restarted.
    restart: "no"
    depends_on:
      mpc-fleet: {condition: service_healthy}
    volumes:
      - ${EDGEFLY_BRINGUP_DIR:?}:/etc/edgefly:ro
      - ${EDGEFLY_PKI_DIR:?}:/run/edgefly/pki:ro
      - ${EDGEFLY_RUNS_DIR:?}:/var/lib/edgefly/runs
    healthcheck:
      test: [CMD, edgefly-healthz, "${EDGEFLY_FLEET_SIM_PORT:?}"]
      interval: 2s
      timeout: 2s
      retries: 3
      start_period: 20s
