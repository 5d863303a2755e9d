# TEST (test/system/resilience): the loopback loop with ONE MPC that the launcher restarts when it
# dies (restart: on-failure), two redundant discovery servers, and the relay's failsafe as the only
# cover while the MPC is gone or hung. The suite SIGSTOPs, kill -9s and floods (edgefly-rogue) it.
run_dir: runs/${RUN_NAME}
vars:
  MPC_PORT: "9103"
  RECORDER_PORT: "9105"
  REFERENCE_PORT: "9102"
  RELAY_PORT: "9104"
  VEHICLE_PORT: "9101"
  DURATION: "40"
  TRAJECTORY: circle
  DS_PORT: "11811"
  DS_PORT_B: "11812"
  RESTART_DELAY_S: "0.2"
  MPC_MAX_RESTARTS: "3"
  MPC_SET: "max_odom_age_s=0.5"
  RELAY_SET: "validation.max_age_s=0.2"
  CFG: ${LAUNCH_DIR}/../uav1
env:
  ROS_DISCOVERY_SERVER: "127.0.0.1:${DS_PORT};127.0.0.1:${DS_PORT_B}"
processes:
  - name: discovery0
    command: [fastdds, discovery, -i, "0", -l, 127.0.0.1, -p, "${DS_PORT}"]
    ready: {log_contains: "Server is running"}
    ready_timeout_s: 15
  - name: discovery1
    command: [fastdds, discovery, -i, "1", -l, 127.0.0.1, -p, "${DS_PORT_B}"]
    ready: {log_contains: "Server is running"}
    ready_timeout_s: 15
  - name: vehicle
    command: [edgefly-state-publisher, --metrics-port, "${VEHICLE_PORT}", --config, "${CFG}/state_publisher.yaml"]
    after: [discovery0, discovery1]
    ready: {http: "http://127.0.0.1:${VEHICLE_PORT}/healthz"}
  - name: mpc
    # The default independent clocks: the rogue's future-stamped odometry is refused by the stamp-jump
    # check (max_odom_jump_s), which judges each clock against itself.
    command: [edgefly-mpc, --metrics-port, "${MPC_PORT}", --config, "${CFG}/mpc.yaml", --set, "${MPC_SET}"]
    after: [discovery0, discovery1]
    ready: {http: "http://127.0.0.1:${MPC_PORT}/healthz"}
    restart: on-failure
    max_restarts: ${MPC_MAX_RESTARTS}
    restart_delay_s: ${RESTART_DELAY_S}
  - name: relay
    command: [edgefly-command-relay, --metrics-port, "${RELAY_PORT}", --config, "${CFG}/command_relay.yaml", --set, "${RELAY_SET}"]
    after: [discovery0, discovery1]
    ready: {http: "http://127.0.0.1:${RELAY_PORT}/healthz"}
  - name: recorder
    command: [edgefly-recorder, --metrics-port, "${RECORDER_PORT}", --config, "${CFG}/recorder.yaml", --set, "output_dir=${RUN_DIR}", --duration, "${DURATION}"]
    after: [vehicle, mpc, relay]
    ready: {http: "http://127.0.0.1:${RECORDER_PORT}/healthz"}
    role: primary
  - name: reference
    command: [edgefly-reference-generator, --metrics-port, "${REFERENCE_PORT}", --config, "${CFG}/reference_generator.yaml", --set, "type=${TRAJECTORY}"]
    after: [recorder]
    ready: {http: "http://127.0.0.1:${REFERENCE_PORT}/healthz"}
