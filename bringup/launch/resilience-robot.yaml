# TEST (test/system/resilience): the robot side only (vehicle, relay with exclusive ownership,
# recorder, reference) and two discovery servers. The suite starts and stops the MPC replicas itself,
# which is how a zero-downtime upgrade is driven: start the new version beside the old one with a
# higher ownership strength, wait until the relay plays it, stop the old one.
run_dir: runs/${RUN_NAME}
vars:
  RECORDER_PORT: "9105"
  REFERENCE_PORT: "9102"
  RELAY_PORT: "9104"
  VEHICLE_PORT: "9101"
  DURATION: "30"
  TRAJECTORY: circle
  DS_PORT: "11811"
  DS_PORT_B: "11812"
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
  - name: relay
    command: [edgefly-command-relay, --metrics-port, "${RELAY_PORT}", --config, "${CFG}/command_relay.yaml", --set, exclusive_ownership=true]
    after: [discovery0, discovery1]
    ready: {http: "http://127.0.0.1:${RELAY_PORT}/healthz"}
  - name: recorder
    command: [edgefly-recorder, --metrics-port, "${RECORDER_PORT}", --config, "${CFG}/recorder.yaml", --set, "output_dir=${RUN_DIR}", --duration, "${DURATION}"]
    after: [vehicle, relay]
    ready: {http: "http://127.0.0.1:${RECORDER_PORT}/healthz"}
    role: primary
  - name: reference
    command: [edgefly-reference-generator, --metrics-port, "${REFERENCE_PORT}", --config, "${CFG}/reference_generator.yaml", --set, "type=${TRAJECTORY}"]
    after: [recorder]
    ready: {http: "http://127.0.0.1:${REFERENCE_PORT}/healthz"}
