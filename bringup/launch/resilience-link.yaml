# TEST (test/system/resilience): the loop through the emulated WiFi link (robot in domain
# ROBOT_DOMAIN, edge in EDGE_DOMAIN, simple discovery) with a scheduled outage of both directions
# (OUTAGE_START_S after the emulator starts, OUTAGE_S long; < 0 = none) and/or random loss and jitter.
run_dir: runs/${RUN_NAME}
vars:
  LINK_PORT: "9106"
  MPC_PORT: "9103"
  RECORDER_PORT: "9105"
  REFERENCE_PORT: "9102"
  RELAY_PORT: "9104"
  VEHICLE_PORT: "9101"
  DURATION: "30"
  TRAJECTORY: circle
  ROBOT_DOMAIN: "40"
  EDGE_DOMAIN: "41"
  OUTAGE_START_S: "-1"
  OUTAGE_S: "0"
  LOSS_PCT: "0"
  JITTER_MS: "3"
  DISTRIBUTION: lognormal
  RELAY_SET: "failsafe.coast_max_s=0.5"
  RELAY_SET2: "validation.max_age_s=0.2"
  RELAY_SET3: "validation.early_tolerance_s=0.02"
  CFG: ${LAUNCH_DIR}/../uav1
processes:
  - name: link
    command: [edgefly-link-emulator, --metrics-port, "${LINK_PORT}", --config, "${CFG}/link_emulator.yaml", --set, dds.discovery=simple,
              --set, "robot_domain_id=${ROBOT_DOMAIN}", --set, "edge_domain_id=${EDGE_DOMAIN}",
              --set, "uplink.outage_start_s=${OUTAGE_START_S}", --set, "uplink.outage_duration_s=${OUTAGE_S}",
              --set, "downlink.outage_start_s=${OUTAGE_START_S}", --set, "downlink.outage_duration_s=${OUTAGE_S}",
              --set, "uplink.loss_pct=${LOSS_PCT}", --set, "downlink.loss_pct=${LOSS_PCT}",
              --set, "uplink.jitter_ms=${JITTER_MS}", --set, "downlink.jitter_ms=${JITTER_MS}",
              --set, "uplink.distribution=${DISTRIBUTION}", --set, "downlink.distribution=${DISTRIBUTION}"]
    ready: {http: "http://127.0.0.1:${LINK_PORT}/healthz"}
  - name: vehicle
    command: [edgefly-state-publisher, --metrics-port, "${VEHICLE_PORT}", --config, "${CFG}/state_publisher.yaml", --set, dds.discovery=simple,
              --domain-id, "${ROBOT_DOMAIN}"]
    ready: {http: "http://127.0.0.1:${VEHICLE_PORT}/healthz"}
  - name: mpc
    command: [edgefly-mpc, --metrics-port, "${MPC_PORT}", --config, "${CFG}/mpc.yaml", --set, dds.discovery=simple, --domain-id, "${EDGE_DOMAIN}",
              --set, "delay.compensation=true"]
    ready: {http: "http://127.0.0.1:${MPC_PORT}/healthz"}
  - name: relay
    command: [edgefly-command-relay, --metrics-port, "${RELAY_PORT}", --config, "${CFG}/command_relay.yaml", --set, dds.discovery=simple,
              --domain-id, "${ROBOT_DOMAIN}", --set, "${RELAY_SET}", --set, "${RELAY_SET2}",
              --set, "${RELAY_SET3}"]
    ready: {http: "http://127.0.0.1:${RELAY_PORT}/healthz"}
  - name: recorder
    command: [edgefly-recorder, --metrics-port, "${RECORDER_PORT}", --config, "${CFG}/recorder.yaml", --set, dds.discovery=simple, --domain-id, "${ROBOT_DOMAIN}",
              --set, "output_dir=${RUN_DIR}", --duration, "${DURATION}"]
    after: [link, vehicle, mpc, relay]
    ready: {http: "http://127.0.0.1:${RECORDER_PORT}/healthz"}
    role: primary
  - name: reference
    command: [edgefly-reference-generator, --metrics-port, "${REFERENCE_PORT}", --config, "${CFG}/reference_generator.yaml", --set, dds.discovery=simple,
              --domain-id, "${ROBOT_DOMAIN}", --set, "type=${TRAJECTORY}"]
    after: [recorder]
    ready: {http: "http://127.0.0.1:${REFERENCE_PORT}/healthz"}
